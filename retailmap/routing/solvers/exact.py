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
from dataclasses import dataclass
from typing import Any

import highspy
import numpy as np
from numpy.typing import NDArray

from ...errors import SolverError
from ..transforms import atsp_tour_to_stsp, stsp_to_atsp_tour, tour_cost
from . import greedy, lkh
from .arc_model import ArcModel
from .base import Clock, SolveResult, SolverKind, SolverParams, StspProblem
from .cuts import component_cuts, min_cut
from .highs_model import run
from .successors import cycles_of, patch, successors_of

__all__ = ["solve"]

log = logging.getLogger(__name__)

_CORE_ARCS = 10  # cheapest out- and in-arcs per vertex in the first LP
_INT_TOL = 1e-6
_BOUND_TOL = 1e-6  # objective slack before rounding a bound up to the next integer
_LKH_SHARE = 0.25  # of the time left after the LP, at most, for the LKH upper bound
_MAX_UNION_SUBTOURS = 6


@dataclass
class _Best:
    """Incumbent tour and proven bound (mutable working state, private)."""

    costs: NDArray[np.int64]
    tour: NDArray[np.int64] | None = None
    cost: int | None = None
    bound: int = 0

    def offer(self, tour: NDArray[np.int64]) -> None:
        cost = tour_cost(self.costs, tour)
        if self.cost is None or cost < self.cost:
            self.tour, self.cost = tour, cost
            log.debug("exact: incumbent %d", cost)

    def raise_bound(self, value: float) -> None:
        self.bound = max(self.bound, math.ceil(value - _BOUND_TOL))

    @property
    def proven(self) -> bool:
        return self.cost is not None and self.bound >= self.cost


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


def _offer_cover(best: _Best, model: ArcModel, x: NDArray[np.float64]) -> list[NDArray[np.int64]] | None:
    """If ``x`` is an integral cycle cover, offer it (patched into a tour) and return its cycles."""
    if not bool(np.all((x < _INT_TOL) | (x > 1.0 - _INT_TOL))):
        return None
    on = x > 0.5
    succ = successors_of(model.n, model.tails[on], model.heads[on])
    if succ is None:
        return None
    cycles = cycles_of(succ)
    best.offer(cycles[0] if len(cycles) == 1 else patch(best.costs, cycles))
    return cycles


def _lp_phase(model: ArcModel, best: _Best, params: SolverParams, deadline: float, clock: Clock) -> float | None:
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
        _offer_cover(best, model, x)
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


def _with_unions(masks: list[NDArray[np.bool_]]) -> list[NDArray[np.bool_]]:
    """The subtours and, when there are few, every union of them (up to complement): all are valid cuts."""
    k = len(masks)
    if k < 3 or k > _MAX_UNION_SUBTOURS:
        return masks
    out = []
    for bits in range(1, 2 ** (k - 1)):
        union = np.zeros_like(masks[0])
        for i in range(k - 1):
            if bits >> i & 1:
                union |= masks[i]
        out.append(union)
    return out


class _Harvest:
    """MIP solution callback: every integer solution HiGHS finds on its way is offered, its subtours kept as cuts."""

    def __init__(self, mip: ArcModel, best: _Best) -> None:
        self.mip, self.best = mip, best
        self.masks: list[NDArray[np.bool_]] = []

    def on_solution(self, event: Any) -> None:
        x = np.asarray(event.data_out.mip_solution, dtype=np.float64)
        cycles = _offer_cover(self.best, self.mip, x)
        if cycles is not None and len(cycles) > 1:
            self.masks.extend(np.isin(np.arange(self.mip.n), c) for c in cycles)


def _mip_phase(model: ArcModel, lp_value: float, best: _Best, deadline: float, clock: Clock) -> None:
    """Fix arcs by reduced cost against the incumbent, then solve the MIP on the rest, cutting its subtours.

    Notes
    -----
    With LP value ``z`` and reduced costs ``rc`` (all ``>= 0`` after pricing), every tour ``x`` costs at least
    ``z + rc . x``; a tour cheaper than the incumbent ``U`` costs at most ``U - 1`` (integer costs), so it uses
    no arc with ``rc > U - 1 - z``. The MIP over the remaining arcs, with the objective cut off at
    ``U - 1/2``, is infeasible exactly when ``U`` is optimal; an integer answer with subtours is a bound and
    gets its subtours (and their unions) as cuts.
    """
    if best.cost is None or best.tour is None:
        return
    rc = model.reduced_costs()
    keep = rc <= best.cost - 1 - lp_value + 1e-6
    tails, heads = np.nonzero(keep)
    log.info("exact: reduced-cost fixing keeps %d of %d arcs", tails.shape[0], model.n * (model.n - 1))
    mip = ArcModel.build(model.costs, tails.astype(np.int64), heads.astype(np.int64))
    mip.add_cuts([c.mask for c in model.cuts])
    h = mip.highs
    k = mip.tails.shape[0]
    h.changeColsBounds(k, np.arange(k, dtype=np.int32), np.zeros(k), np.ones(k))
    h.changeColsIntegrality(k, np.arange(k, dtype=np.int32), np.full(k, highspy.HighsVarType.kInteger))
    h.setOptionValue("mip_rel_gap", 0.0)
    h.setOptionValue("presolve", "off")
    h.setOptionValue("mip_abs_gap", 1.0 - 1e-3)
    harvest = _Harvest(mip, best)
    h.cbMipSolution += harvest.on_solution
    while clock() < deadline and not best.proven:
        h.setOptionValue("objective_bound", best.cost - 0.5)
        harvest.masks = []
        finished, x = run(h, deadline - clock(), mip=True)
        status = h.getModelStatus()
        if status == highspy.HighsModelStatus.kInfeasible:
            best.raise_bound(best.cost)  # no tour below the incumbent among the arcs left: it is optimal
            return
        info = h.getInfo()
        if not finished or x is None:
            if math.isfinite(info.mip_dual_bound):
                best.raise_bound(min(info.mip_dual_bound, best.cost))
            if x is not None:
                _offer_cover(best, mip, x)
            return
        best.raise_bound(min(info.objective_function_value, best.cost))
        cycles = _offer_cover(best, mip, x)
        if cycles is None:
            raise SolverError("exact: the MIP returned no integral cycle cover")
        if len(cycles) == 1:
            return
        masks = [np.isin(np.arange(mip.n), c) for c in cycles]
        log.debug(
            "exact: MIP round: value %.0f, %d subtours, %d more from other solutions",
            info.objective_function_value,
            len(cycles),
            len(harvest.masks),
        )
        mip.add_cuts(_with_unions(masks) + harvest.masks)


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
    4. Reduced-cost fixing and the MIP on the arcs left (:func:`_mip_phase`).

    Out of time the result holds the best tour found and the best proven bound (the LP value plus the
    most negative reduced cost of each vertex, or HiGHS's MIP dual bound, rounded up), never clamped to
    the cost.
    """
    start = clock()
    deadline = start + params.time_limit_s
    n = problem.n
    best = _Best(problem.atsp)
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
        _mip_phase(model, lp_value, best, deadline, clock)
    tour = first if best.tour is None else best.tour
    cost = tour_cost(problem.atsp, tour)
    log.info("exact: cost %d, bound %d, %d cuts, %.2f s", cost, best.bound, len(model.cuts), clock() - start)
    return SolveResult(
        atsp_tour_to_stsp(tour, n), cost, best.bound, best.bound >= cost, SolverKind.EXACT, clock() - start
    )
