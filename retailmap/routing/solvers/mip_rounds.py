"""The exact solver's integer phase: reduced-cost fixing and rounds of a HiGHS MIP that cut their own subtours.

Used by :mod:`retailmap.routing.solvers.exact`. The rounds take plain arrays (costs, the LP value, the reduced
costs, the LP's cut node sets), not the LP model, so a worker process can run them too: the exact solver runs
two differently configured copies side by side (:mod:`.mip_portfolio`) and stops at the first proof.
"""

from __future__ import annotations

import contextlib
import logging
import math
import signal
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

import highspy
import numpy as np
from numpy.typing import NDArray

from ...errors import SolverError
from ..transforms import tour_cost
from .arc_model import ArcModel
from .base import Clock
from .highs_model import run
from .successors import cycles_of, patch, successors_of

__all__ = ["Best", "MipConfig", "mip_rounds", "offer_cover"]

log = logging.getLogger(__name__)

_INT_TOL = 1e-6
_BOUND_TOL = 1e-6  # objective slack before rounding a bound up to the next integer
_MAX_UNION_SUBTOURS = 6
# HiGHS's primal heuristics and strong branching, both cut down (HiGHS defaults: 0.05 and 8; measured in
# docs/design.md section 4: a round's covers come from its LP dives, and its sub-MIPs and strong branching
# took most of its time).
_HEURISTIC_EFFORT = 0.0
_PSCOST_MIN_RELIABLE = 0


@dataclass
class Best:
    """Incumbent tour and proven bound (mutable working state)."""

    costs: NDArray[np.int64]
    tour: NDArray[np.int64] | None = None
    cost: int | None = None
    bound: int = 0

    def offer(self, tour: NDArray[np.int64]) -> None:
        """Keep ``tour`` if it is cheaper than the incumbent."""
        cost = tour_cost(self.costs, tour)
        if self.cost is None or cost < self.cost:
            self.tour, self.cost = tour, cost
            log.debug("exact: incumbent %d", cost)

    def raise_bound(self, value: float) -> None:
        """Raise the proven bound to ``ceil(value)`` (costs are integers)."""
        self.bound = max(self.bound, math.ceil(value - _BOUND_TOL))

    @property
    def proven(self) -> bool:
        """Whether the bound has reached the incumbent's cost."""
        return self.cost is not None and self.bound >= self.cost


@dataclass(frozen=True, slots=True)
class MipConfig:
    """How one copy of the MIP rounds runs: HiGHS presolve, random seed, heuristic effort, strong branching.

    Measured one run each (docs/design.md section 4): presolve on proves p43 in 3.4 CPU s instead of 8.0,
    but P80-10-1.0 in 9.3 instead of 5.1, so the two copies of the portfolio differ in it.
    ``heuristic_effort`` (HiGHS ``mip_heuristic_effort``) and ``pscost_min_reliable``
    (``mip_pscost_minreliable``: strong-branch a variable until its pseudo-costs rest on this many
    branchings) are cut to 0: on the 300-side grid the rounds reach the same values with about 40 % less
    CPU, on the shared instances the time is unchanged.
    """

    presolve: bool = False
    random_seed: int = 0
    heuristic_effort: float = _HEURISTIC_EFFORT
    pscost_min_reliable: int = _PSCOST_MIN_RELIABLE


def offer_cover(
    best: Best, n: int, tails: NDArray[np.int64], heads: NDArray[np.int64], x: NDArray[np.float64]
) -> list[NDArray[np.int64]] | None:
    """If ``x`` on the arcs ``tails -> heads`` is an integral cycle cover, offer it (patched); return its cycles."""
    if not bool(np.all((x < _INT_TOL) | (x > 1.0 - _INT_TOL))):
        return None
    on = x > 0.5
    succ = successors_of(n, tails[on], heads[on])
    if succ is None:
        return None
    cycles = cycles_of(succ)
    best.offer(cycles[0] if len(cycles) == 1 else patch(best.costs, cycles))
    return cycles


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
    """MIP callbacks: integer solutions offered and their subtours kept as cuts; a stop; signals carried out.

    HiGHS swallows an exception raised while one of its callbacks runs Python code and goes on (or returns as
    if interrupted), so a ``KeyboardInterrupt`` or the CLI's SIGTERM exception must not be raised there:
    :func:`_signals_held` records SIGINT / SIGTERM instead, the interrupt callback stops the solve, and the
    signal is raised again once HiGHS has returned.
    """

    def __init__(self, mip: ArcModel, best: Best, stop: Callable[[], bool] | None) -> None:
        self.mip, self.best, self.stop = mip, best, stop
        self.masks: list[NDArray[np.bool_]] = []
        self.signals: list[int] = []

    def on_solution(self, event: Any) -> None:
        x = np.asarray(event.data_out.mip_solution, dtype=np.float64)
        cycles = offer_cover(self.best, self.mip.n, self.mip.tails, self.mip.heads, x)
        if cycles is not None and len(cycles) > 1:
            self.masks.extend(np.isin(np.arange(self.mip.n), c) for c in cycles)

    def on_interrupt(self, event: Any) -> None:
        if self.signals or (self.stop is not None and self.stop()):
            event.interrupt()


@contextlib.contextmanager
def _signals_held(harvest: _Harvest) -> Iterator[None]:
    """While HiGHS runs, record SIGINT / SIGTERM in ``harvest.signals``; afterwards deliver them as usual."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    held = {}
    for sig in (signal.SIGINT, signal.SIGTERM):
        previous = signal.getsignal(sig)
        if previous not in (signal.SIG_IGN, None):
            held[sig] = signal.signal(sig, lambda signum, _frame: harvest.signals.append(signum))
    try:
        yield
    finally:
        for sig, previous in held.items():
            signal.signal(sig, previous)
        for signum in dict.fromkeys(harvest.signals):
            harvest.signals.clear()
            signal.raise_signal(signum)  # the handler it was meant for runs now, outside HiGHS


def _build_mip(
    costs: NDArray[np.int64], keep: NDArray[np.bool_], cut_masks: list[NDArray[np.bool_]], config: MipConfig
) -> ArcModel:
    tails, heads = np.nonzero(keep)
    mip = ArcModel.build(costs, tails.astype(np.int64), heads.astype(np.int64))
    mip.add_cuts(cut_masks)
    h = mip.highs
    k = mip.tails.shape[0]
    h.changeColsBounds(k, np.arange(k, dtype=np.int32), np.zeros(k), np.ones(k))
    h.changeColsIntegrality(k, np.arange(k, dtype=np.int32), np.full(k, highspy.HighsVarType.kInteger))
    h.setOptionValue("mip_rel_gap", 0.0)
    h.setOptionValue("presolve", "on" if config.presolve else "off")
    h.setOptionValue("random_seed", config.random_seed)
    h.setOptionValue("mip_abs_gap", 1.0 - 1e-3)
    h.setOptionValue("mip_heuristic_effort", config.heuristic_effort)
    h.setOptionValue("mip_pscost_minreliable", config.pscost_min_reliable)
    return mip


def mip_rounds(
    costs: NDArray[np.int64],
    lp_value: float,
    rc: NDArray[np.float64],
    cut_masks: list[NDArray[np.bool_]],
    best: Best,
    deadline: float,
    clock: Clock = time.monotonic,
    config: MipConfig = MipConfig(),
    stop: Callable[[], bool] | None = None,
) -> None:
    """Fix arcs by reduced cost against the incumbent, then solve the MIP on the rest, cutting its subtours.

    Parameters
    ----------
    costs
        ``(n, n) int64`` the ATSP.
    lp_value, rc
        The converged LP's value and the ``(n, n)`` reduced costs of every arc (diagonal ``inf``).
    cut_masks
        The LP's subtour cuts (node sets), given to the MIP from the start.
    best
        Incumbent and bound, updated in place.
    deadline, clock
        Stop at ``clock() >= deadline`` with the best bound reached.
    config
        HiGHS presolve and random seed of this copy.
    stop
        Polled by HiGHS while it branches: ``True`` interrupts the rounds (another copy has proven the tour).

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
    keep = rc <= best.cost - 1 - lp_value + 1e-6
    log.info("exact: reduced-cost fixing keeps %d of %d arcs", int(keep.sum()), keep.shape[0] * (keep.shape[0] - 1))
    mip = _build_mip(costs, keep, cut_masks, config)
    h = mip.highs
    harvest = _Harvest(mip, best, stop)
    h.cbMipSolution += harvest.on_solution
    h.cbMipInterrupt += harvest.on_interrupt
    while clock() < deadline and not best.proven and not (stop is not None and stop()):
        h.setOptionValue("objective_bound", best.cost - 0.5)
        harvest.masks = []
        with _signals_held(harvest):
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
                offer_cover(best, mip.n, mip.tails, mip.heads, x)
            return
        best.raise_bound(min(info.objective_function_value, best.cost))
        cycles = offer_cover(best, mip.n, mip.tails, mip.heads, x)
        if cycles is None:
            raise SolverError("exact: the MIP returned no integral cycle cover")
        if len(cycles) == 1:
            return
        masks = [np.isin(np.arange(mip.n), c) for c in cycles]
        log.debug(
            "exact: MIP round (presolve %s): value %.0f, %d subtours, %d more from other solutions",
            "on" if config.presolve else "off",
            info.objective_function_value,
            len(cycles),
            len(harvest.masks),
        )
        mip.add_cuts(_with_unions(masks) + harvest.masks)
