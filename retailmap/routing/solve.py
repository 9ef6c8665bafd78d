"""Solve an ATSP through the 3-node STSP: ATSP -> STSP -> solver -> decode -> verify."""

from __future__ import annotations

import dataclasses
import itertools
import logging
import time

import numpy as np
from numpy.typing import ArrayLike

from ..errors import ConfigError, TourError
from .solvers import SOLVERS
from .solvers.base import Clock, SolveResult, SolverKind, SolverParams, make_problem
from .transforms import check_costs, stsp_to_atsp_tour, tour_cost

__all__ = ["parse_solver", "solve_atsp"]

log = logging.getLogger(__name__)

_MIN_SOLVER_S = 0.05  # a solver always gets this long, even when the transform used up the limit
_ENUMERATE_UP_TO = 3  # below the STSP solvers' minimum size: every tour is enumerated instead


def parse_solver(name: str | SolverKind) -> SolverKind:
    """Return the :class:`SolverKind` named ``name`` (``"auto"``, ``"exact"``, ``"lkh"``, ``"greedy"``).

    Raises
    ------
    ConfigError
        On an unknown name.
    """
    if isinstance(name, SolverKind):
        return name
    try:
        return SolverKind(str(name).strip().lower())
    except ValueError:
        known = ", ".join(k.value for k in SolverKind)
        raise ConfigError(f"unknown solver {name!r} (known: {known})") from None


def solve_atsp(
    costs: ArrayLike,
    *,
    solver: str | SolverKind = SolverKind.AUTO,
    params: SolverParams | None = None,
    rng: np.random.Generator | int | None = None,
    clock: Clock = time.monotonic,
) -> SolveResult:
    """Solve an ATSP and return a verified tour starting at vertex 0 (the depot).

    Parameters
    ----------
    costs
        ``(n, n)`` non-negative integer costs (e.g. millimetres); the diagonal is ignored.
    solver
        ``auto``, ``exact``, ``lkh`` or ``greedy`` (see :mod:`retailmap.routing.solvers`).
    params
        Solver settings; defaults to :class:`SolverParams` (). ``params.time_limit_s`` bounds the whole call,
        building the transform included (change it with :func:`dataclasses.replace`).
    rng
        Seed or generator for LKH; the same seed gives the same tour.
    clock
        Monotonic clock in seconds (injected by tests).

    Returns
    -------
    SolveResult
        ``tour`` is the ``(n,)`` ATSP tour from vertex 0, ``cost`` its cost recomputed from ``costs``,
        ``lower_bound`` / ``optimal`` as the solver proved them.

    Raises
    ------
    CostMatrixError
        On a bad matrix.
    TourError
        If the solver's tour fails verification (never expected).

    Notes
    -----
    The solver gets the 3-node STSP (:mod:`retailmap.routing.transforms`); its STSP tour is decoded with
    :func:`~retailmap.routing.transforms.stsp_to_atsp_tour`, which checks the chain structure, and its STSP
    cost must equal the decoded ATSP tour's cost. Instances with ``n <= 3`` have at most two tours and are
    enumerated.
    """
    start = clock()
    kind = parse_solver(solver)
    p = params if params is not None else SolverParams()
    gen = np.random.default_rng(rng)
    s = check_costs(costs)
    n = s.shape[0]
    if n <= _ENUMERATE_UP_TO:
        tours = [np.asarray((0, *perm), dtype=np.int64) for perm in itertools.permutations(range(1, n))]
        best = min(tours, key=lambda t: tour_cost(s, t))
        c = tour_cost(s, best)
        return SolveResult(best, c, c, True, kind if kind is not SolverKind.AUTO else SolverKind.EXACT, clock() - start)
    problem = make_problem(s)
    left = p.time_limit_s - (clock() - start)  # the transform's time counts against the limit
    raw = SOLVERS[kind](problem, dataclasses.replace(p, time_limit_s=max(left, _MIN_SOLVER_S)), rng=gen, clock=clock)
    tour = stsp_to_atsp_tour(raw.tour, n)
    tour = np.roll(tour, -int(np.flatnonzero(tour == 0)[0]))
    cost = tour_cost(s, tour)
    if cost != raw.cost:
        raise TourError(f"{raw.solver.value}: STSP tour cost {raw.cost} != decoded ATSP tour cost {cost}")
    bound = raw.lower_bound
    if bound is not None and bound > cost:
        raise TourError(f"{raw.solver.value}: lower bound {bound} above the cost {cost} of a tour")
    optimal = raw.optimal and bound == cost
    log.info("%s: n=%d cost=%d bound=%s optimal=%s", raw.solver.value, n, cost, bound, optimal)
    return SolveResult(tour, cost, bound, optimal, raw.solver, clock() - start, raw.warnings)
