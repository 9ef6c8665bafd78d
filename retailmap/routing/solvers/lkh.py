"""The LKH solver: Helsgaun's Lin-Kernighan heuristic (LKH, through ``elkai``) on the ATSP.

LKH is given the ATSP itself (its own 2-node transform is smaller and, on store instances, faster and better
than the 3-node STSP); its tour is handed back encoded on the 3-node STSP like every solver's.

Fast and usually optimal on a few hundred ATSP vertices, but it proves nothing: the bound it reports is the
assignment-problem bound of the ATSP (:func:`assignment_bound`), cheap and valid, often a few percent low.
"""

from __future__ import annotations

import logging
import math
import subprocess
import sys
import time

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import linear_sum_assignment

from ...errors import SolverError
from ..transforms import atsp_tour_to_stsp, tour_cost
from .base import Clock, SolveResult, SolverKind, SolverParams, StspProblem
from .greedy import nearest_neighbour_tour

__all__ = ["assignment_bound", "lkh_tour", "solve"]

log = logging.getLogger(__name__)

# LKH keeps costs as C ints and multiplies them by PRECISION; keep that product far from INT_MAX so its
# internal sums of a few costs cannot overflow.
_LKH_COST_LIMIT = 2**31 // 8
_LKH_DEFAULT_PRECISION = 100
_SEED_RANGE = 2**31 - 1


def assignment_bound(costs: NDArray[np.int64]) -> int:
    """Compute the assignment-problem lower bound of an ATSP: the cheapest cover of the vertices by disjoint cycles.

    Notes
    -----
    Every ATSP tour is a permutation without fixed points, so the minimum-cost assignment with the diagonal
    forbidden (:func:`scipy.optimize.linear_sum_assignment`) costs at most the optimal tour.
    """
    n = costs.shape[0]
    if n < 2:
        return 0
    c = costs.astype(np.float64)
    np.fill_diagonal(c, np.inf)
    rows, cols = linear_sum_assignment(c)
    return int(costs[rows, cols].sum())


# The child process: LKH through elkai's extension module. elkai's public DistanceMatrix.solve_tsp takes
# only RUNS, with no SEED (reproducible tours) and no TIME_LIMIT, so the module's solve_problem is called.
_CHILD = (
    "import sys\n"
    "from elkai import _elkai\n"
    "params, problem = sys.stdin.read().split('\\0')\n"
    "print(' '.join(map(str, _elkai.solve_problem(params, problem))))\n"
)
# Share of the budget LKH's own TIME_LIMIT gets: its candidate-set ascent before the search is not covered
# by TIME_LIMIT, so the process is also killed at the full budget.
_SEARCH_SHARE = 0.5


def lkh_tour(
    matrix: NDArray[np.int64],
    *,
    runs: int,
    seed: int,
    time_limit_s: float,
    max_trials: int | None = None,
    asymmetric: bool = False,
) -> NDArray[np.int64]:
    """Run LKH on an integer cost matrix and return its tour, ``(m,) int64`` node indices.

    Parameters
    ----------
    matrix
        ``(m, m) int64`` non-negative costs, ``m >= 3``, entries small enough for LKH's C ints (see
        :func:`solve`, which scales them); symmetric unless ``asymmetric``.
    asymmetric
        Solve it as an ATSP (``TYPE : ATSP``: LKH's own 2-node transform, smaller than the 3-node one).
    runs, seed, max_trials
        LKH's ``RUNS``, ``SEED`` and ``MAX_TRIALS``.
    time_limit_s
        Hard wall-time limit of the whole call, setup included: LKH runs in a child process that is killed
        when it is reached (LKH's own ``TIME_LIMIT``, half of it, covers only its search).

    Raises
    ------
    SolverError
        If LKH does not finish in time, fails, or returns something that is not a permutation of the nodes.
    """
    m = matrix.shape[0]
    top = int(matrix.max()) if m else 0
    precision = max(1, min(_LKH_DEFAULT_PRECISION, _LKH_COST_LIMIT // max(top, 1)))
    params = [f"RUNS = {runs}", f"SEED = {seed}", f"PRECISION = {precision}", "PROBLEM_FILE = :stdin:"]
    params.append(f"TIME_LIMIT = {max(_SEARCH_SHARE * time_limit_s, 0.01):.3f}")
    if max_trials is not None:
        params.append(f"MAX_TRIALS = {max_trials}")
    # elkai's LKH reads explicit weights only as FULL_MATRIX.
    rows = (" ".join(map(str, row)) for row in matrix.tolist())
    problem = (
        f"TYPE : {'ATSP' if asymmetric else 'TSP'}\nDIMENSION : {m}\n"
        "EDGE_WEIGHT_TYPE : EXPLICIT\nEDGE_WEIGHT_FORMAT : FULL_MATRIX\n"
        "EDGE_WEIGHT_SECTION\n" + "\n".join(rows) + "\nEOF\n"
    )
    try:
        done = subprocess.run(
            [sys.executable, "-c", _CHILD],
            input="\n".join(params) + "\n\0" + problem,
            capture_output=True,
            text=True,
            timeout=max(time_limit_s, 0.01),
            check=False,
        )
    except subprocess.TimeoutExpired:
        raise SolverError(f"LKH did not finish within {time_limit_s:.1f} s (setup included)") from None
    if done.returncode != 0:
        last = (done.stderr.strip().splitlines() or ["no message"])[-1]
        raise SolverError(f"LKH failed (exit {done.returncode}): {last}")
    try:
        raw = [int(w) for w in done.stdout.split()]
    except ValueError:
        raise SolverError("LKH printed something that is not a tour") from None
    tour = np.asarray(raw, dtype=np.int64) - 1
    if tour.shape != (m,) or np.any(np.sort(tour) != np.arange(m)):
        raise SolverError(f"LKH returned {len(raw)} nodes, not a permutation of {m}")
    return tour


def solve(
    problem: StspProblem,
    params: SolverParams,
    *,
    rng: np.random.Generator,
    clock: Clock = time.monotonic,
    incumbent: SolveResult | None = None,
) -> SolveResult:
    """Solve the STSP of ``problem`` with LKH (see :class:`~retailmap.routing.solvers.base.Solver`).

    Notes
    -----
    When the tour-cost bound ``M`` (:func:`~retailmap.routing.transforms.big_m`) is too large for LKH's
    integers (costs in millimetres on a very large store) the ATSP costs are divided by a common factor
    first; the tour is still scored with the true costs. LKH runs in a child process killed at the time
    limit; without its tour the result is the incumbent or the nearest-neighbour tour, with a warning.
    """
    start = clock()
    seed = int(rng.integers(1, _SEED_RANGE))
    factor = math.ceil(problem.big_m / _LKH_COST_LIMIT)
    atsp = problem.atsp if factor <= 1 else problem.atsp // factor
    if factor > 1:
        log.info("LKH: costs divided by %d to fit LKH's integers", factor)
    warnings: tuple[str, ...] = ()
    try:
        order = lkh_tour(
            atsp,
            runs=params.lkh_runs,
            seed=seed,
            time_limit_s=params.time_limit_s - (clock() - start),
            max_trials=params.lkh_max_trials,
            asymmetric=True,
        )
    except SolverError as exc:
        # Out of time (or LKH broke): the incumbent, else the nearest-neighbour tour, and say so.
        log.warning("%s; using %s", exc, "the incumbent" if incumbent is not None else "the nearest-neighbour tour")
        warnings = (f"{exc}: tour is {'the incumbent' if incumbent is not None else 'nearest-neighbour'}",)
        order = nearest_neighbour_tour(problem.atsp)
    tour = atsp_tour_to_stsp(order, problem.n)
    cost = tour_cost(problem.dense, tour)
    if incumbent is not None and incumbent.cost < cost:
        tour, cost = incumbent.tour, incumbent.cost
    bound = assignment_bound(problem.atsp)
    optimal = bound >= cost
    return SolveResult(tour, cost, bound, optimal, SolverKind.LKH, clock() - start, warnings)
