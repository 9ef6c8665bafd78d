"""The HiGHS plumbing of the exact solver: silent instances and time-limited runs."""

from __future__ import annotations

import contextlib
import ctypes
import os
import sys

import highspy
import numpy as np
from numpy.typing import NDArray

__all__ = ["new_highs", "run"]

_banner_done = False


def new_highs() -> highspy.Highs:
    """Create a silent HiGHS instance.

    HiGHS writes its version banner to the C-level stdout when the first instance of a process is built, before
    any option can turn output off; it would corrupt the CLI's JSON on stdout, so the first construction runs
    with file descriptor 1 pointed at ``os.devnull``.
    """
    global _banner_done
    if _banner_done:
        h = highspy.Highs()  # type: ignore[no-untyped-call]
    else:
        _banner_done = True
        sys.stdout.flush()
        saved = os.dup(1)
        try:
            with open(os.devnull, "w") as null:
                os.dup2(null.fileno(), 1)
                h = highspy.Highs()  # type: ignore[no-untyped-call]
                _flush_c_stdout()
        finally:
            os.dup2(saved, 1)
            os.close(saved)
    h.setOptionValue("output_flag", False)
    return h


def _flush_c_stdout() -> None:
    # No C library handle (e.g. Windows): then there is nothing buffered to drop.
    with contextlib.suppress(OSError, AttributeError, TypeError):
        ctypes.CDLL(None).fflush(None)


def run(h: highspy.Highs, seconds: float, *, mip: bool = False) -> tuple[bool, NDArray[np.float64] | None]:
    """Solve the current model within ``seconds``; return (finished to optimality, column values or None).

    HiGHS counts ``time_limit`` differently for the two kinds of solve: an LP re-solve compares it with the
    instance's run time summed over all its solves, so the limit is set to that sum plus ``seconds``
    (otherwise the hundredth re-solve of a cut loop stops at once); a MIP solve compares it with its own run
    time (measured with HiGHS 1.16), so ``mip=True`` sets ``seconds`` itself (the sum would let the k-th
    MIP round overrun the deadline by the time of the rounds before it).
    """
    budget = max(seconds, 1e-3)
    h.setOptionValue("time_limit", budget if mip else h.getRunTime() + budget)
    h.run()
    status = h.getModelStatus()
    finished = status == highspy.HighsModelStatus.kOptimal
    sol = h.getSolution()
    x = np.asarray(sol.col_value, dtype=np.float64) if sol.value_valid else None
    return finished, x
