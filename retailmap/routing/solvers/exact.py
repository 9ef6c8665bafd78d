"""The exact solver: the ATSP as an assignment LP with subtour cuts and pricing, then a reduced MIP (HiGHS).

The solver works on the ATSP itself (one column per arc), not on the 3-node STSP: the assignment LP has
``2n`` rows instead of ``3n`` and no degenerate chain edges, and reduced-cost fixing against the LKH tour
leaves a MIP of a few arcs per vertex. Its tour is handed back encoded on the STSP like every solver's.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import time

import numpy as np
from numpy.typing import NDArray

from ..transforms import atsp_tour_to_stsp, stsp_to_atsp_tour, tour_cost
from . import greedy, lkh
from .arc_model import ArcModel
from .base import Clock, SolveResult, SolverKind, SolverParams, StspProblem
from .cuts import component_cuts, min_cut
from .highs_model import run
from .mip_portfolio import available_cores, portfolio_rounds
from .mip_rounds import Best, mip_rounds, offer_cover

__all__ = ["solve"]

log = logging.getLogger(__name__)

_CORE_ARCS = 10  # cheapest out- and in-arcs per vertex in the first LP
_BOUND_TOL = 1e-6  # objective slack before rounding a bound up to the next integer
_LKH_SHARE = 0.25  # of the time left after the LP, at most, for the LKH upper bound


def _core(costs: NDArray[np.int64], tour: NDArray[np.int64]) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """The first LP's arcs: each vertex's cheapest out- and in-arcs and the arcs of a known tour."""
    n = costs.shape[0]
    c = costs.astype(np.float64)
    np.fill_diagonal(c, np.inf)
    k = min(_CORE_ARCS, n - 1)
    keep = np.zeros((n, n), dtype=bool)
    rows = np.arange(n)[:, None]
    keep[rows, np.argpartition(c, k - 1, axis=1)[:, :k]] = True
    keep[np.argpartition(c, k - 1, axis=0)[:k, :], rows.T] = True
    keep[tour, np.roll(tour, -1)] = True
    np.fill_diagonal(keep, False)
    tails, heads = np.nonzero(keep)
    return tails.astype(np.int64), heads.astype(np.int64)


def _separate(model: ArcModel, x: NDArray[np.float64]) -> list[NDArray[np.bool_]]:
    """Violated subtour cuts of an LP solution: components of its support, else a global minimum cut < 1."""
    masks = component_cuts(model.n, model.tails, model.heads, x)
    if masks:
        return masks
    # x(delta+(S)) = x(delta-(S)) under the degree rows, so x(delta+(S)) < 1 iff the symmetric cut is < 2.
    cut = min_cut(model.n, model.tails, model.heads, x)
    return [] if cut is None else [cut]


def _lp_phase(model: ArcModel, best: Best, params: SolverParams, deadline: float, clock: Clock) -> float | None:
    """Cut and price until no cut is violated and no arc prices out; return the LP value (a bound) or None.

    At most ``params.max_cut_rounds`` rounds add cuts; pricing goes on until it converges (or time runs out),
    so the value returned is always a bound for the whole matrix.
    """
    cut_rounds = 0
    while True:
        finished, x = run(model.highs, deadline - clock())
        if not finished or x is None:
            log.debug("exact: LP stopped with status %s", model.highs.getModelStatus())
            return None
        value = float(model.highs.getInfo().objective_function_value)
        if best.cost is not None and math.ceil(value - _BOUND_TOL) >= best.cost:
            best.raise_bound(value + _lagrangian_slack(model))
        if best.proven:
            return value
        if clock() >= deadline:
            best.raise_bound(value + _lagrangian_slack(model))  # valid without converged pricing
            return None
        masks = _separate(model, x) if cut_rounds < params.max_cut_rounds else []
        offer_cover(best, model.n, model.tails, model.heads, x)
        if masks:
            model.add_cuts(masks)
            cut_rounds += 1
        elif clock() >= deadline:
            best.raise_bound(value + _lagrangian_slack(model))
            return None
        elif model.price(max(model.n, 100)) == 0:
            return value  # converged (and optimal, when x is a tour: then its cost equals the bound)


def _lagrangian_slack(model: ArcModel) -> float:
    """``sum_i min(0, min_j rc_ij)``: added to the LP value it bounds every tour even before pricing is done."""
    rc = model.reduced_costs()
    return float(np.minimum(rc.min(axis=1), 0.0).sum())


def solve(
    problem: StspProblem,
    params: SolverParams,
    *,
    rng: np.random.Generator,
    clock: Clock = time.monotonic,
    incumbent: SolveResult | None = None,
) -> SolveResult:
    """Solve the ATSP of ``problem`` to proven optimality, or return the best tour and bound in time.

    Notes
    -----
    Model: ``x_ij >= 0`` per arc, ``x(delta+(i)) = x(delta-(i)) = 1``, and subtour-elimination cuts
    ``x(delta+(S)) >= 1`` (or ``x(A(S)) <= |S| - 1``) added as they are found: the ATSP Held-Karp LP.

    1. A nearest-neighbour tour; the LP on each vertex's cheapest arcs plus that tour's.
    2. LP loop: add one cut per connected component of the support, or the Stoer-Wagner minimum cut when it
       is below 1 (:mod:`~retailmap.routing.solvers.cuts`); with no cut left, price every arc of the matrix
       and add those of negative reduced cost. Converged, the LP value is a bound on every tour.
    3. Upper bound: the incumbent given, else LKH (``params.seed_exact_with_lkh``), on at most a quarter of
       the time left.
    4. Reduced-cost fixing and the MIP on the arcs left (:func:`~.mip_rounds.mip_rounds`); from
       ``params.portfolio_min_n`` vertices on, with two cores, a second copy (CP-SAT's circuit search, or HiGHS
       with presolve on: ``params.portfolio_second``, HiGHS from ``params.cpsat_below_n`` vertices on) runs
       in a worker process and the first proof ends both
       (:mod:`.mip_portfolio`).

    Out of time the result holds the best tour found and the best proven bound (the LP value plus the
    most negative reduced cost of each vertex, or HiGHS's MIP dual bound, rounded up), never clamped to
    the cost.
    """
    start = clock()
    deadline = start + params.time_limit_s
    n = problem.n
    best = Best(problem.atsp)
    first = greedy.nearest_neighbour_tour(problem.atsp)
    best.offer(first)
    if incumbent is not None:
        best.offer(stsp_to_atsp_tour(incumbent.tour, n))
    tails, heads = _core(problem.atsp, first)
    model = ArcModel.build(problem.atsp, tails, heads)
    lp_value = _lp_phase(model, best, params, deadline, clock)
    if lp_value is not None:
        best.raise_bound(lp_value)
    log.debug("exact: LP bound %d with %d cuts, %d arcs", best.bound, len(model.cuts), model.tails.shape[0])
    if not best.proven and incumbent is None and params.seed_exact_with_lkh and clock() < deadline:
        budget = _LKH_SHARE * (deadline - clock())
        seeded = lkh.solve(problem, dataclasses.replace(params, time_limit_s=max(budget, 1e-3)), rng=rng, clock=clock)
        best.offer(stsp_to_atsp_tour(seeded.tour, n))
    if lp_value is not None and not best.proven and clock() < deadline:
        parallel = 0 < params.portfolio_min_n <= n and available_cores() >= 2
        args = (problem.atsp, lp_value, model.reduced_costs(), [c.mask for c in model.cuts], best, deadline, clock)
        if parallel:
            portfolio_rounds(*args, second=params.second_copy(n))
        else:
            mip_rounds(*args)
    tour = first if best.tour is None else best.tour
    cost = tour_cost(problem.atsp, tour)
    log.info("exact: cost %d, bound %d, %d cuts, %.2f s", cost, best.bound, len(model.cuts), clock() - start)
    return SolveResult(
        atsp_tour_to_stsp(tour, n), cost, best.bound, best.bound >= cost, SolverKind.EXACT, clock() - start
    )
