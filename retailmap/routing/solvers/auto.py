"""The default solver: exact when it can finish within the time limit, otherwise LKH with the exact bound."""

from __future__ import annotations

import dataclasses
import logging
import time

import numpy as np

from . import exact, lkh
from .base import Clock, SolveResult, SolverKind, SolverParams, StspProblem

__all__ = ["solve"]

log = logging.getLogger(__name__)


def solve(
    problem: StspProblem,
    params: SolverParams,
    *,
    rng: np.random.Generator,
    clock: Clock = time.monotonic,
    incumbent: SolveResult | None = None,
) -> SolveResult:
    """Run :mod:`exact` on ``params.auto_exact_share`` of the time limit, then LKH on the rest if unproven.

    Returns
    -------
    SolveResult
        ``solver`` is ``EXACT`` when the exact solver proved its tour, otherwise ``LKH``; the tour is the best
        of both, ``lower_bound`` the exact solver's bound.
    """
    start = clock()
    exact_params = dataclasses.replace(params, time_limit_s=params.time_limit_s * params.auto_exact_share)
    first = exact.solve(problem, exact_params, rng=rng, clock=clock, incumbent=incumbent)
    if first.optimal:
        return dataclasses.replace(first, seconds=clock() - start)
    remaining = params.time_limit_s - (clock() - start)
    log.info("auto: exact unproven (gap %.4f), LKH for the remaining %.1f s", first.gap or 0.0, remaining)
    best = first
    if remaining > 0:
        second = lkh.solve(
            problem, dataclasses.replace(params, time_limit_s=remaining), rng=rng, clock=clock, incumbent=first
        )
        if second.cost < best.cost:
            best = second
    bound = first.lower_bound
    optimal = bound is not None and bound >= best.cost
    return SolveResult(best.tour, best.cost, bound, optimal, SolverKind.LKH, clock() - start)
