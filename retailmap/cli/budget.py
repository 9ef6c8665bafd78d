"""The command's own clock: a ``--time-limit`` counts from the start of the command, imports and reading included."""

from __future__ import annotations

import dataclasses
import os
import time
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..routing.solvers.base import SolverParams

__all__ = ["STARTED", "begin", "loaded", "within"]

_MIN_LEFT_S = 0.05  # a solve always gets this long, even when loading used up the limit


def _process_age_s() -> float:
    """Seconds since this process started (Linux ``/proc``), or 0 where that cannot be read."""
    try:
        with open("/proc/self/stat", encoding="ascii") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        with open("/proc/uptime", encoding="ascii") as f:
            uptime = float(f.read().split()[0])
        return max(0.0, uptime - int(fields[19]) / os.sysconf("SC_CLK_TCK"))  # field 22: start time in ticks
    except (OSError, ValueError, IndexError):
        return 0.0


_IMPORTED = time.monotonic()
_PROCESS_START = _IMPORTED - _process_age_s()
_RIGHT_AFTER_IMPORT_S = 1.0  # main() called this soon after loading: the console-script case

STARTED = _PROCESS_START
"""``time.monotonic()`` where the running command's time limit counts from (see :func:`begin`)."""


def loaded() -> None:
    """Note that the command line finished loading (:mod:`retailmap.cli` calls it after its imports)."""
    global _IMPORTED
    _IMPORTED = time.monotonic()


def begin() -> None:
    """Start the command's clock; :func:`retailmap.cli.main` calls it first.

    Run as a program (``retailmap ...``, ``python -m retailmap``), ``main`` follows the import at once and
    the clock counts from the process start, interpreter and imports included. Called later in a
    long-running process (tests, a notebook), it counts from the call.
    """
    global STARTED
    now = time.monotonic()
    STARTED = _PROCESS_START if now - _IMPORTED < _RIGHT_AFTER_IMPORT_S else now


def within(params: SolverParams) -> SolverParams:
    """``params`` with ``time_limit_s`` reduced by the time the command has already run."""
    left = params.time_limit_s - (time.monotonic() - STARTED)
    return dataclasses.replace(params, time_limit_s=max(left, _MIN_LEFT_S))
