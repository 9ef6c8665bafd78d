"""The command's own clock: a ``--time-limit`` counts from the start of the process, imports and reading included."""

from __future__ import annotations

import dataclasses
import os
import time
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..routing.solvers.base import SolverParams

__all__ = ["STARTED", "within"]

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


STARTED = time.monotonic() - _process_age_s()
"""``time.monotonic()`` at the process start (at this module's import where the OS does not tell)."""


def within(params: SolverParams) -> SolverParams:
    """``params`` with ``time_limit_s`` reduced by the time the command has already run."""
    left = params.time_limit_s - (time.monotonic() - STARTED)
    return dataclasses.replace(params, time_limit_s=max(left, _MIN_LEFT_S))
