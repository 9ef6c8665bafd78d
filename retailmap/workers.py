"""Worker processes that stop with their parent: a process pool torn down at once on an error or a signal.

:func:`worker_pool` is a :class:`~concurrent.futures.ProcessPoolExecutor` (``spawn`` context) whose workers

- ignore SIGINT: Ctrl-C reaches the whole process group, and only the parent decides how to stop;
- die with their parent: on Linux the kernel sends them SIGKILL when the parent exits
  (``prctl(PR_SET_PDEATHSIG)``), so a SIGKILL of the main process leaves no orphan holding gigabytes;
  elsewhere a daemon thread watches the parent's pid.

When the ``with`` block ends by an exception (including ``KeyboardInterrupt`` and the CLI's ``Terminated``),
pending work is cancelled and the workers are terminated instead of waited for, so the parent exits within
a second rather than after the frames in flight.
"""

from __future__ import annotations

import contextlib
import ctypes
import logging
import multiprocessing
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures import process as _futures_process
from contextlib import contextmanager
from typing import Any

log = logging.getLogger(__name__)

_PR_SET_PDEATHSIG = 1


def _die_with_parent(parent_pid: int) -> None:
    """Arrange for this process to end when ``parent_pid`` does."""
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):  # no prctl: fall back to watching
            _watch_parent(parent_pid)
    else:
        _watch_parent(parent_pid)
    if os.getppid() != parent_pid:  # the parent died before the death signal was armed
        os._exit(1)


def _watch_parent(parent_pid: int) -> None:
    def watch() -> None:
        while os.getppid() == parent_pid:
            time.sleep(0.5)
        os._exit(1)

    threading.Thread(target=watch, name="parent-watch", daemon=True).start()


def _initializer(parent_pid: int, inner: Callable[..., None] | None, args: tuple[Any, ...]) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _die_with_parent(parent_pid)
    if inner is not None:
        inner(*args)


class _QuietSpawnProcess(multiprocessing.get_context("spawn").Process):  # type: ignore[misc]
    """A spawned process that ignores SIGINT from birth.

    The disposition is inherited through ``exec``, and Python installs its KeyboardInterrupt handler only where
    SIGINT is not ignored, so a Ctrl-C that reaches a worker still importing cannot print a traceback.
    """

    def start(self) -> None:
        if threading.current_thread() is not threading.main_thread():
            super().start()
            return
        previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
        try:
            super().start()
        finally:
            signal.signal(signal.SIGINT, previous)


class _QuietSpawnContext(type(multiprocessing.get_context("spawn"))):  # type: ignore[misc]
    Process = _QuietSpawnProcess


@contextmanager
def worker_pool(
    workers: int, initializer: Callable[..., None] | None = None, initargs: tuple[Any, ...] = ()
) -> Iterator[ProcessPoolExecutor]:
    """A spawn-context process pool whose workers die with the parent and are killed on any exception.

    Parameters
    ----------
    workers
        Number of worker processes.
    initializer, initargs
        Run once in each worker, after the signal set-up.

    Yields
    ------
    ProcessPoolExecutor
        Submit work to it inside the ``with`` block.
    """
    pool = ProcessPoolExecutor(
        max_workers=workers,
        # spawn, not fork: the parent holds OpenMP / OpenCV thread pools (faiss, SIFT) that a forked child
        # inherits locked, which deadlocks the worker's first library call
        mp_context=_QuietSpawnContext(),
        initializer=_initializer,
        initargs=(os.getpid(), initializer, initargs),
    )
    try:
        yield pool
    except BaseException:
        terminate_pool(pool)
        raise
    pool.shutdown(wait=True)


def terminate_pool(pool: ProcessPoolExecutor) -> None:
    """Cancel pending work and kill the pool's workers now (no waiting for the work in flight)."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in processes:
        with contextlib.suppress(OSError, ValueError, AttributeError):  # already gone
            proc.terminate()
    for proc in processes:
        try:
            proc.join(timeout=2.0)
            if proc.is_alive():
                proc.kill()  # busy in native code (a CP-SAT search) whose Python handler runs only afterwards
                proc.join(timeout=2.0)  # reaped, so no dead worker is left listed as a child
        except (OSError, ValueError, AttributeError, AssertionError):
            pass
    # let the pool's manager thread see the dead workers and close its pipes now, then keep the interpreter's
    # exit hook from waking it again: on a closed pipe that prints "Exception ignored ... Bad file descriptor"
    manager = getattr(pool, "_executor_manager_thread", None)
    if manager is not None:
        manager.join(timeout=5.0)
        wakeups = getattr(_futures_process, "_threads_wakeups", None)
        if not manager.is_alive() and wakeups is not None:
            wakeups.pop(manager, None)
    log.debug("terminated %d worker processes", len(processes))
