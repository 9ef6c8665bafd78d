"""Two copies of the exact solver's integer phase side by side on two cores; the first proof ends both.

HiGHS's branch-and-bound runs on one thread (with ``threads = 2`` its second thread got 0.5 of 15 CPU s on the
``large`` preset, measured), so the second core runs a second copy in a worker process: by default
(``[routing] portfolio_second = "cpsat"``) OR-Tools' CP-SAT on a circuit model (:mod:`.circuit_cpsat`), which
cuts subtours inside one search and proves the store grids of 150-260 sides 2-4 times faster than a HiGHS copy,
else (``"highs"``, or OR-Tools not installed) the HiGHS rounds with presolve on (:class:`~.mip_rounds.MipConfig`).
The copies' running times differ by instance, so the pair finishes with the faster one. The worker dies
with its parent (:func:`retailmap.workers.worker_pool`) and is killed as soon as the parent is done.
"""

from __future__ import annotations

import logging
import multiprocessing
import os
import time
from concurrent.futures import Future, ProcessPoolExecutor
from concurrent.futures import TimeoutError as FutureTimeout

import numpy as np
from numpy.typing import NDArray

from ...workers import terminate_pool, worker_pool
from . import circuit_cpsat
from .base import Clock, SolverParams
from .mip_rounds import Best, MipConfig, mip_rounds

__all__ = ["available_cores", "describe_second_copy", "portfolio_rounds"]

log = logging.getLogger(__name__)

_GRACE_S = 0.5  # how long the parent waits past the deadline for the worker's last bound
_RETURN_S = 0.2  # the worker stops this long before the deadline, so its bound arrives within the grace


def available_cores() -> int:
    """Cores this process may run on (its CPU affinity where the OS tells it)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def describe_second_copy(second: str = "cpsat", below_n: int = SolverParams().cpsat_below_n) -> str:
    """What the worker runs for ``[routing] portfolio_second`` and ``cpsat_below_n`` here (for reports)."""
    highs = "HiGHS MIP rounds with presolve on"
    if second == "cpsat" and circuit_cpsat.available():
        from importlib.metadata import version

        cpsat = f"CP-SAT circuit search (OR-Tools {version('ortools')})"
        return cpsat if below_n == 0 else f"{cpsat} below {below_n} ATSP vertices, {highs} from {below_n} on"
    missing = " (OR-Tools not installed)" if second == "cpsat" else ""
    return f"{highs}{missing}"


def _job(
    costs: NDArray[np.int64],
    lp_value: float,
    rc: NDArray[np.float64],
    cut_masks: list[NDArray[np.bool_]],
    tour: NDArray[np.int64],
    until: float,
    config: MipConfig,
) -> tuple[int, NDArray[np.int64] | None]:
    """The worker's copy of the rounds: its bound and best tour (returned early only when it proved).

    ``until`` is the parent's deadline on ``time.monotonic`` (one clock for every process of the machine), so
    the worker's start-up counts against it.
    """
    best = Best(costs)
    best.offer(tour)
    mip_rounds(costs, lp_value, rc, cut_masks, best, until - _RETURN_S, config=config)
    return best.bound, best.tour


def _cpsat_job(
    costs: NDArray[np.int64],
    lp_value: float,
    rc: NDArray[np.float64],
    cut_masks: list[NDArray[np.bool_]],
    tour: NDArray[np.int64],
    until: float,
    config: MipConfig,
) -> tuple[int, NDArray[np.int64] | None]:
    """The worker's copy as one CP-SAT search, the LP's cuts given as rows."""
    del config
    seconds = until - _RETURN_S - time.monotonic()
    return circuit_cpsat.circuit_search(costs, lp_value, rc, tour, seconds, cut_masks=cut_masks)


def _merge(best: Best, future: Future[tuple[int, NDArray[np.int64] | None]], timeout: float) -> None:
    """Take the worker's tour and bound into ``best`` if it answered within ``timeout`` seconds."""
    try:
        bound, tour = future.result(timeout=timeout)
    except FutureTimeout:
        return
    except Exception as exc:  # a worker that broke costs the proof its second copy, not the answer
        log.warning("exact: the second MIP copy failed (%s); kept this process's result", exc)
        return
    if tour is not None:
        best.offer(tour)
    best.raise_bound(min(bound, best.cost if best.cost is not None else bound))


def _proven_elsewhere(future: Future[tuple[int, NDArray[np.int64] | None]], best: Best) -> bool:
    if not future.done() or future.exception() is not None:
        return False
    bound, tour = future.result()
    return tour is not None and bound >= int(best.costs[tour, np.roll(tour, -1)].sum())


def portfolio_rounds(
    costs: NDArray[np.int64],
    lp_value: float,
    rc: NDArray[np.float64],
    cut_masks: list[NDArray[np.bool_]],
    best: Best,
    deadline: float,
    clock: Clock = time.monotonic,
    second: str = "cpsat",
) -> None:
    """Run :func:`~.mip_rounds.mip_rounds` here (presolve off) and a second copy in a worker; stop at the first proof.

    ``second`` is ``"cpsat"`` (:func:`.circuit_cpsat.circuit_search`; the HiGHS copy when OR-Tools is missing)
    or ``"highs"`` (the rounds with presolve on).

    Falls back to this process alone when no worker can be started (e.g. inside a daemonic process).
    The answer is as valid as either copy's: both bounds are bounds of the same ATSP, both tours are tours,
    so the larger bound and the cheaper tour are kept.
    """
    if best.tour is None or multiprocessing.current_process().daemon:
        mip_rounds(costs, lp_value, rc, cut_masks, best, deadline, clock)
        return
    with worker_pool(1) as pool:
        future = _submit(pool, costs, lp_value, rc, cut_masks, best.tour, time.monotonic() + deadline - clock(), second)
        if future is None:
            mip_rounds(costs, lp_value, rc, cut_masks, best, deadline, clock)
            return
        mip_rounds(costs, lp_value, rc, cut_masks, best, deadline, clock, stop=lambda: _proven_elsewhere(future, best))
        _merge(best, future, 0.0 if best.proven else max(0.0, deadline - clock()) + _GRACE_S)
        log.debug("exact: MIP portfolio done, %s", "worker first" if future.done() else "this process first")
        terminate_pool(pool)


def _submit(
    pool: ProcessPoolExecutor,
    costs: NDArray[np.int64],
    lp_value: float,
    rc: NDArray[np.float64],
    cut_masks: list[NDArray[np.bool_]],
    tour: NDArray[np.int64],
    until: float,
    second: str,
) -> Future[tuple[int, NDArray[np.int64] | None]] | None:
    job = _job
    if second == "cpsat":
        if circuit_cpsat.available():
            job = _cpsat_job
        else:
            log.info("exact: OR-Tools not installed; the second copy is the HiGHS rounds with presolve on")
    log.debug("exact: second copy %s", "CP-SAT" if job is _cpsat_job else "HiGHS presolve on")
    try:
        return pool.submit(job, costs, lp_value, rc, cut_masks, tour, until, MipConfig(presolve=True))
    except (OSError, RuntimeError) as exc:  # pragma: no cover - no process could be started
        log.warning("exact: no worker for the second MIP copy (%s); one copy only", exc)
        return None
