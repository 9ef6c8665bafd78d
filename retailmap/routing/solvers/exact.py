"""The exact solver: branch-and-cut style LP/MIP on the sparse STSP with HiGHS, proving optimality.

Only the finite edges of the 3-node STSP are variables (``M`` pairs never enter the model).
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field

import highspy
import numpy as np
from numpy.typing import NDArray

from ..transforms import StspEdges, tour_cost
from . import lkh
from .base import Clock, SolveResult, SolverKind, SolverParams, StspProblem
from .cuts import component_cuts, cycles_from_edges, min_cut, patch_cycles, tour_from_edges
from .highs_model import add_subtour_cuts, degree_model, run

__all__ = ["solve"]

log = logging.getLogger(__name__)

_INT_TOL = 1e-6  # LP value within this of 0/1 counts as integral
_BOUND_TOL = 1e-6  # objective slack before rounding a bound up to the next integer
# Integer costs: a tour better than the incumbent is at least 1 cheaper, so an absolute gap below 1 proves.
_MIP_ABS_GAP = 1.0 - 1e-3
_LKH_SHARE = 0.25
_MAX_UNION_SUBTOURS = 6  # 31 cuts at most per round  # of the remaining time, at most, for the LKH seed


@dataclass
class _Model:
    """The HiGHS model and what the cut loop knows so far (mutable working state, private)."""

    edges: StspEdges
    dense: NDArray[np.int64]
    highs: highspy.Highs
    best_tour: NDArray[np.int64] | None = None
    best_cost: int | None = None
    bound: int = 0
    n_cuts: int = field(default=0)

    def offer(self, tour: NDArray[np.int64], cost: int) -> None:
        if self.best_cost is None or cost < self.best_cost:
            self.best_tour, self.best_cost = tour, cost
            log.debug("exact: incumbent %d", cost)

    def raise_bound(self, objective: float) -> None:
        self.bound = max(self.bound, math.ceil(objective - _BOUND_TOL))

    @property
    def proven(self) -> bool:
        return self.best_cost is not None and self.bound >= self.best_cost


def _as_tour(model: _Model, x: NDArray[np.float64]) -> NDArray[np.int64] | None:
    e = model.edges
    on = x > 0.5
    return tour_from_edges(e.n_nodes, e.u[on], e.v[on])


def _patch(model: _Model, x: NDArray[np.float64]) -> None:
    """Offer the tour patched from an integral 2-matching with subtours."""
    e = model.edges
    on = x > 0.5
    cycles = cycles_from_edges(e.n_nodes, e.u[on], e.v[on])
    if cycles is None or len(cycles) < 2:
        return
    tour = patch_cycles(cycles, model.dense)
    cost = tour_cost(model.dense, tour)
    if cost < _forbidden(model):  # no forbidden M pair used
        model.offer(tour, cost)


def _forbidden(model: _Model) -> int:
    return int(model.dense.max())


def _lp_phase(model: _Model, params: SolverParams, deadline: float, clock: Clock) -> bool:
    """Cut loop on the LP relaxation; True when it already proved a tour optimal."""
    e = model.edges
    for _ in range(params.max_cut_rounds):
        finished, x = run(model.highs, deadline - clock())
        if not finished or x is None:
            return False
        model.raise_bound(model.highs.getInfo().objective_function_value)
        if model.proven:
            return True
        masks = component_cuts(e.n_nodes, e.u, e.v, x)
        if masks and bool(np.all((x < _INT_TOL) | (x > 1.0 - _INT_TOL))):
            _patch(model, x)
            if model.proven:
                return True
        if not masks:
            integral = bool(np.all((x < _INT_TOL) | (x > 1.0 - _INT_TOL)))
            if integral:
                tour = _as_tour(model, x)
                if tour is not None:
                    model.offer(tour, int(e.w[x > 0.5].sum()))
                    return model.proven
            cut = min_cut(e.n_nodes, e.u, e.v, x)
            if cut is None:
                log.debug("exact: no violated cut found in a fractional LP solution")
                return False
            masks = [cut]
        model.n_cuts += add_subtour_cuts(model.highs, model.edges, masks)
        if clock() >= deadline:
            return False
    return False


def _mip_phase(model: _Model, deadline: float, clock: Clock) -> None:
    """Integer solves, adding the subtours of each integer solution as cuts, until a tour is proven."""
    h, e = model.highs, model.edges
    # Presolve re-runs on every round and costs more than it saves on these small, dense-ish models.
    h.setOptionValue("presolve", "off")
    h.setOptionValue("mip_rel_gap", 0.0)
    h.setOptionValue("mip_abs_gap", _MIP_ABS_GAP)
    m = e.n_edges
    h.changeColsIntegrality(m, np.arange(m, dtype=np.int32), np.full(m, highspy.HighsVarType.kInteger))
    while clock() < deadline and not model.proven:
        if model.best_tour is not None:
            start = highspy.HighsSolution()
            start.col_value = _edge_vector(model, model.best_tour)
            start.value_valid = True
            h.setSolution(start)
        finished, x = run(model.highs, deadline - clock())
        info = h.getInfo()
        if not finished:
            dual = info.mip_dual_bound
            if math.isfinite(dual):
                model.raise_bound(dual)
            if x is not None and (tour := _as_tour(model, x)) is not None:
                model.offer(tour, _tour_cost_edges(model, tour))
            elif x is not None:
                _patch(model, x)
            return
        if x is None:
            return
        tour = _as_tour(model, x)
        if tour is not None:
            model.offer(tour, _tour_cost_edges(model, tour))
            model.raise_bound(info.objective_function_value)
            return
        # The integer optimum of the relaxation is a bound even when it has subtours.
        model.raise_bound(info.objective_function_value)
        _patch(model, x)
        masks = _with_unions(component_cuts(e.n_nodes, e.u, e.v, x))
        log.debug(
            "exact: MIP round: value %.0f, %d subtours, %d nodes",
            info.objective_function_value,
            len(masks),
            info.mip_node_count,
        )
        model.n_cuts += add_subtour_cuts(model.highs, model.edges, masks)


def _with_unions(masks: list[NDArray[np.bool_]]) -> list[NDArray[np.bool_]]:
    """Return the subtours and every union of them (up to complement), all valid cuts, when there are few.

    An integer solution with ``k`` subtours is cut off by any one of them, but the next solve tends to merge
    just some of them; cutting all ``2^(k-1) - 1`` unions at once removes those answers in one round.
    """
    k = len(masks)
    if k < 3 or k > _MAX_UNION_SUBTOURS:
        return masks
    out = []
    for bits in range(1, 2 ** (k - 1)):  # subsets without the last subtour: one per complement pair
        union = np.zeros_like(masks[0])
        for i in range(k - 1):
            if bits >> i & 1:
                union |= masks[i]
        out.append(union)
    return out


def _edge_vector(model: _Model, tour: NDArray[np.int64]) -> NDArray[np.float64]:
    e = model.edges
    a, b = tour, np.roll(tour, -1)
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    key = e.u * e.n_nodes + e.v
    order = np.argsort(key)
    pos = order[np.searchsorted(key, lo * e.n_nodes + hi, sorter=order)]
    x = np.zeros(e.n_edges)
    x[pos] = 1.0
    return x


def _tour_cost_edges(model: _Model, tour: NDArray[np.int64]) -> int:
    """Cost of an STSP tour over the model's edges."""
    return int(model.edges.w[_edge_vector(model, tour) > 0.5].sum())


def solve(
    problem: StspProblem,
    params: SolverParams,
    *,
    rng: np.random.Generator,
    clock: Clock = time.monotonic,
    incumbent: SolveResult | None = None,
) -> SolveResult:
    """Solve the STSP of ``problem`` to proven optimality, or return the best tour and bound in time.

    Notes
    -----
    Model: a variable ``x_e in {0, 1}`` per finite edge, ``x(delta(v)) = 2`` at every node, and
    subtour-elimination constraints ``x(delta(S)) >= 2`` added as they are found. On the 3-node STSP the
    degree LP is the ATSP assignment problem and the subtour constraints are the ATSP ones, so the LP
    bound is the ATSP Held-Karp bound.

    1. LP phase: solve the LP, add one cut per connected component of the support graph, or, when it is
       connected, the Stoer-Wagner minimum cut if it is below 2 (:mod:`~retailmap.routing.solvers.cuts`);
       repeat. A connected integral solution is an optimal tour.
    2. Upper bound: the incumbent given, else an LKH tour (``params.seed_exact_with_lkh``).
    3. MIP phase: solve with integrality; an integer optimum with subtours gets their cuts and is solved
       again; a single cycle is optimal. Costs are integers, so a bound ``>= cost`` of a tour proves it.

    Out of time the result holds the best tour found (the incumbent, LKH's or an integer solution) and the
    best bound (LP value or HiGHS's MIP dual bound, rounded up).
    """
    start = clock()
    deadline = start + params.time_limit_s
    model = _Model(edges=problem.edges, dense=problem.dense, highs=degree_model(problem.edges))
    if incumbent is not None:
        model.offer(incumbent.tour, incumbent.cost)
    proven = _lp_phase(model, params, deadline, clock)
    log.debug("exact: LP phase bound %d after %d cuts, proven=%s", model.bound, model.n_cuts, proven)
    if not proven and model.best_tour is None and params.seed_exact_with_lkh:
        budget = _LKH_SHARE * max(deadline - clock(), 0.0)
        seed_params = SolverParams(time_limit_s=max(budget, 1e-3), lkh_runs=params.lkh_runs)
        seeded = lkh.solve(problem, seed_params, rng=rng, clock=clock)
        model.offer(seeded.tour, seeded.cost)
    if not proven and not model.proven:
        _mip_phase(model, deadline, clock)
    if model.best_tour is None:
        # No tour at all in time: fall back to LKH so the caller always gets a tour.
        rest = SolverParams(time_limit_s=max(deadline - clock(), 1e-3), lkh_runs=params.lkh_runs)
        fallback = lkh.solve(problem, rest, rng=rng, clock=clock)
        model.offer(fallback.tour, fallback.cost)
    assert model.best_tour is not None and model.best_cost is not None
    cost = tour_cost(problem.dense, model.best_tour)
    bound = min(model.bound, cost)
    log.info("exact: cost %d, bound %d, %d cuts, %.2f s", cost, bound, model.n_cuts, clock() - start)
    return SolveResult(model.best_tour, cost, bound, bound >= cost, SolverKind.EXACT, clock() - start)
