"""The default solver: the exact solver on the whole budget; unproven, its best tour (LKH's included) and bound."""

from __future__ import annotations

import dataclasses
import logging
import time

import numpy as np

from . import exact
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
    """Run :mod:`exact` on all of ``params.time_limit_s``; label the answer ``LKH`` when it is not proven.

    Returns
    -------
    SolveResult
        ``solver`` is ``EXACT`` when the tour is proven optimal, otherwise ``LKH``: the exact solver seeds
        itself with an LKH tour and keeps the best tour it meets, so an unproven answer is at least as good
        as LKH's, and ``lower_bound`` is the best bound the proof reached (never clamped to the cost).

    Notes
    -----
    The proof gets the whole budget because LKH is already inside it (a quarter of the time left after the
    LP at most); falling back to a second LKH run would only spend time the proof could use.
    """
    result = exact.solve(problem, params, rng=rng, clock=clock, incumbent=incumbent)
    if result.optimal:
        return result
    log.info(
        "auto: unproven within %.1f s (gap %.4f); returning the best tour found", params.time_limit_s, result.gap or 0.0
    )
    return dataclasses.replace(result, solver=SolverKind.LKH)
