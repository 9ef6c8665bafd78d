"""The exact solver's second MIP copy as a CP-SAT circuit model (OR-Tools, optional): one search, subtours cut inside.

The HiGHS rounds (:mod:`.mip_rounds`) restart a MIP each time its cycle cover has subtours, because highspy
cannot add rows inside its branch-and-bound. CP-SAT's ``AddCircuit`` constraint forbids subtours itself and
separates subtour cuts for its LP relaxation at every node of one search, which is what the rounds lack.
Measured in CPU s of one core (docs/design.md section 4): the ``large`` preset proven in 14 against 28-34 for a
HiGHS copy, the 6 x 9 grid (228 sides) in 43 against 169, 7 x 9 in 59 against 55; on 8 x 9 and 10 x 12 its bound
rises slower than the rounds', which is why it runs beside them (:mod:`.mip_portfolio`), not instead.

OR-Tools is an optional dependency (``pip install 'retailmap[cpsat]'``); without it the portfolio's second copy
is the HiGHS rounds with presolve on (:func:`available`).
"""

from __future__ import annotations

import importlib.util
import logging
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..transforms import tour_cost

__all__ = ["CpSatConfig", "available", "circuit_search"]

log = logging.getLogger(__name__)

_FIX_TOL = 1e-6  # reduced-cost slack, as in the HiGHS rounds


def available() -> bool:
    """Whether OR-Tools' CP-SAT can be imported (the optional ``cpsat`` extra is installed)."""
    try:
        return importlib.util.find_spec("ortools.sat.python.cp_model") is not None
    except ModuleNotFoundError:
        return False


@dataclass(frozen=True, slots=True)
class CpSatConfig:
    """How CP-SAT searches: one worker thread (the portfolio's second core), full linearization, a fixed seed.

    ``linearization_level`` 2 puts the circuit's LP relaxation with its subtour cuts into the search (level 1,
    CP-SAT's default, gives the LP no circuit cuts). One worker runs CP-SAT's default LP-based search; with
    two workers it replaces the second by large-neighbourhood search, and the bound stalls (8 x 9 grid: 295134
    after 60 CPU s against 296512 with one); ``optimize_with_lb_tree_search`` proved the ``large`` preset in
    none of 60 CPU s. ``lp_cuts`` gives the model the Held-Karp LP's subtour cuts as rows from the start: the
    6 x 9 grid proved in 26-33 CPU s with them against 39-43 without (seeds 0-2), the ``large`` preset alike
    (13.6 / 14.3); the 7 x 9 grid in none of 70-80 s with them, against 54-59 s without on two seeds of three,
    where the portfolio's HiGHS copy proves it in 41 (docs/design.md section 4).
    """

    workers: int = 1
    linearization_level: int = 2
    random_seed: int = 0
    lp_cuts: bool = True


def circuit_search(
    costs: NDArray[np.int64],
    lp_value: float,
    rc: NDArray[np.float64],
    tour: NDArray[np.int64],
    seconds: float,
    config: CpSatConfig = CpSatConfig(),
    cut_masks: list[NDArray[np.bool_]] | None = None,
) -> tuple[int, NDArray[np.int64]]:
    """Search the ATSP's arcs left after reduced-cost fixing for a cheaper tour; return a bound and the best tour.

    Parameters
    ----------
    costs
        ``(n, n) int64`` the ATSP.
    lp_value, rc
        The converged Held-Karp LP's value and the ``(n, n)`` reduced costs of every arc (diagonal ``inf``).
    tour
        The incumbent: the search's hint and the cost ``U`` the arcs are fixed against.
    seconds
        Wall-time limit of the search.
    config
        CP-SAT's settings.
    cut_masks
        The LP's subtour cuts (node sets ``S``: ``x(delta+(S)) >= 1``), added as rows when ``config.lp_cuts``.

    Returns
    -------
    tuple
        ``(bound, tour)``: a lower bound on every tour of ``costs`` (``bound`` = the cost of ``tour`` when it is
        proven optimal) and the cheapest tour found (``tour`` itself when none is cheaper).

    Notes
    -----
    Every tour costs at least ``z + rc . x`` (``z`` the LP value), so one cheaper than ``U`` uses no arc with
    ``rc > U - 1 - z``. CP-SAT minimizes ``sum c_ij x_ij`` over Booleans ``x_ij`` on the arcs kept plus the
    incumbent's, under ``AddCircuit`` (the ``x = 1`` arcs form one Hamiltonian circuit) and
    ``sum c_ij x_ij >= ceil(z)``. Its objective bound ``B`` holds for the tours on the kept arcs; a tour that
    uses a fixed arc costs ``>= U``; so ``min(B, U)`` bounds every tour.
    """
    from ortools.sat.python import cp_model  # optional dependency, imported only where used

    n = costs.shape[0]
    upper = tour_cost(costs, tour)
    succ = np.roll(tour, -1)
    keep = rc <= upper - 1 - lp_value + _FIX_TOL
    keep[tour, succ] = True
    np.fill_diagonal(keep, False)
    tails, heads = np.nonzero(keep)
    weights = costs[tails, heads]
    on_tour = np.zeros((n, n), dtype=bool)
    on_tour[tour, succ] = True

    model = cp_model.CpModel()
    x = [model.new_bool_var(f"x{i}_{j}") for i, j in zip(tails.tolist(), heads.tolist(), strict=True)]
    model.add_circuit(list(zip(tails.tolist(), heads.tolist(), x, strict=True)))
    objective = cp_model.LinearExpr.weighted_sum(x, weights.tolist())
    model.minimize(objective)
    model.add(objective >= math.ceil(lp_value - _FIX_TOL))  # the LP's bound, known
    for mask in cut_masks if config.lp_cuts and cut_masks is not None else []:
        leaving = np.flatnonzero(mask[tails] & ~mask[heads])
        model.add(cp_model.LinearExpr.sum([x[k] for k in leaving.tolist()]) >= 1)
    for var, hint in zip(x, on_tour[tails, heads].tolist(), strict=True):
        model.add_hint(var, hint)

    solver = cp_model.CpSolver()
    p = solver.parameters
    p.num_workers = config.workers
    p.linearization_level = config.linearization_level
    p.random_seed = config.random_seed
    p.max_time_in_seconds = max(seconds, 1e-3)
    p.catch_sigint_signal = False  # the worker ignores SIGINT; its parent handles Ctrl-C and kills it
    status = solver.solve(model)
    log.debug(
        "exact: CP-SAT on %d arcs: %s, objective bound %.0f, %.1f s",
        tails.shape[0],
        solver.status_name(status),
        solver.best_objective_bound,
        solver.wall_time,
    )
    best = tour
    if status in (cp_model.OPTIMAL, cp_model.FEASIBLE):
        chosen = np.array([solver.boolean_value(v) for v in x], dtype=bool)
        nxt = np.full(n, -1, dtype=np.int64)
        nxt[tails[chosen]] = heads[chosen]
        found = np.empty(n, dtype=np.int64)
        found[0] = 0
        for k in range(1, n):
            found[k] = nxt[found[k - 1]]
        if np.unique(found).size == n and tour_cost(costs, found) < upper:
            best = found
    if status == cp_model.OPTIMAL:
        return tour_cost(costs, best), best
    if status == cp_model.INFEASIBLE:  # cannot happen with the hint's arcs kept, but would prove the incumbent
        return upper, best
    floor = math.ceil(lp_value - _FIX_TOL)  # valid however early the search stopped
    bound = solver.best_objective_bound
    return (min(max(math.ceil(bound - _FIX_TOL), floor), upper) if math.isfinite(bound) else floor), best
