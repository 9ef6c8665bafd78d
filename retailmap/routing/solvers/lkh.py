"""The LKH solver: Helsgaun's Lin-Kernighan heuristic (LKH, through ``elkai``) on the 3-node STSP.

Fast and usually optimal on a few hundred ATSP vertices, but it proves nothing: the bound it reports is the
assignment-problem bound of the ATSP (:func:`assignment_bound`), cheap and valid, often a few percent low.
"""

from __future__ import annotations

import logging
import math
import time

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import linear_sum_assignment

from ...errors import SolverError
from ..transforms import atsp_to_stsp, tour_cost
from .base import Clock, SolveResult, SolverKind, SolverParams, StspProblem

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


def lkh_tour(
    stsp: NDArray[np.int64], *, runs: int, seed: int, time_limit_s: float, max_trials: int | None = None
) -> NDArray[np.int64]:
    """Run LKH on a symmetric integer matrix and return its tour, ``(m,) int64`` node indices.

    Parameters
    ----------
    stsp
        ``(m, m) int64`` symmetric non-negative costs, ``m >= 3``, entries small enough for LKH's C ints
        (see :func:`solve`, which scales them).
    runs, seed, time_limit_s, max_trials
        LKH's ``RUNS``, ``SEED``, ``TIME_LIMIT`` (seconds) and ``MAX_TRIALS``.

    Raises
    ------
    SolverError
        If LKH returns something that is not a permutation of the nodes.
    """
    from elkai import _elkai  # LKH itself; elkai's DistanceMatrix wrapper offers no SEED or TIME_LIMIT

    m = stsp.shape[0]
    top = int(stsp.max()) if m else 0
    precision = max(1, min(_LKH_DEFAULT_PRECISION, _LKH_COST_LIMIT // max(top, 1)))
    params = [f"RUNS = {runs}", f"SEED = {seed}", f"PRECISION = {precision}", "PROBLEM_FILE = :stdin:"]
    params.append(f"TIME_LIMIT = {max(time_limit_s, 0.01):.3f}")
    if max_trials is not None:
        params.append(f"MAX_TRIALS = {max_trials}")
    # elkai's LKH reads explicit weights only as FULL_MATRIX.
    rows = (" ".join(map(str, row)) for row in stsp.tolist())
    problem = (
        f"TYPE : TSP\nDIMENSION : {m}\nEDGE_WEIGHT_TYPE : EXPLICIT\nEDGE_WEIGHT_FORMAT : FULL_MATRIX\n"
        "EDGE_WEIGHT_SECTION\n" + "\n".join(rows) + "\nEOF\n"
    )
    try:
        raw = _elkai.solve_problem("\n".join(params) + "\n", problem)
    except (TypeError, ValueError, RuntimeError) as exc:
        raise SolverError(f"LKH failed: {exc}") from None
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
    The forbidden pairs cost ``M`` (:func:`~retailmap.routing.transforms.big_m`). When ``M`` is too large
    for LKH's integers (costs in millimetres on a very large store) the ATSP costs are divided by a common
    factor before the transform; the tour is still scored with the true costs.
    """
    start = clock()
    seed = int(rng.integers(1, _SEED_RANGE))
    factor = math.ceil(problem.big_m / _LKH_COST_LIMIT)
    dense = problem.dense if factor <= 1 else atsp_to_stsp(problem.atsp // factor)
    if factor > 1:
        log.info("LKH: costs divided by %d to fit LKH's integers", factor)
    tour = lkh_tour(
        dense,
        runs=params.lkh_runs,
        seed=seed,
        time_limit_s=params.time_limit_s,
        max_trials=params.lkh_max_trials,
    )
    cost = tour_cost(problem.dense, tour)
    if incumbent is not None and incumbent.cost < cost:
        tour, cost = incumbent.tour, incumbent.cost
    bound = assignment_bound(problem.atsp)
    optimal = bound >= cost
    return SolveResult(tour, cost, bound, optimal, SolverKind.LKH, clock() - start)
