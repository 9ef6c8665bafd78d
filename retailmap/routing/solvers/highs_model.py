"""The HiGHS side of the exact solver: the degree-2 model of a sparse STSP, subtour cuts, silent runs."""

from __future__ import annotations

import contextlib
import ctypes
import os
import sys

import highspy
import numpy as np
from numpy.typing import NDArray

from ..transforms import StspEdges

__all__ = ["add_subtour_cuts", "degree_model", "new_highs", "run"]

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


def degree_model(edges: StspEdges) -> highspy.Highs:
    """Degree-2 model: ``min w x`` s.t. ``x(delta(v)) = 2``, ``0 <= x <= 1``.

    An edge at a node with exactly two finite edges is in every finite tour, so it is fixed to 1 (the
    middle node ``u_{n+i}`` of each 3-node chain).
    """
    h = new_highs()
    h.setOptionValue("threads", 1)
    n_nodes, m = edges.n_nodes, edges.n_edges
    degree = np.bincount(np.concatenate([edges.u, edges.v]), minlength=n_nodes)
    forced = (degree[edges.u] == 2) | (degree[edges.v] == 2)
    lp = highspy.HighsLp()
    lp.num_col_ = m
    lp.num_row_ = n_nodes
    lp.col_cost_ = edges.w.astype(np.float64)
    lp.col_lower_ = forced.astype(np.float64)
    lp.col_upper_ = np.ones(m)
    lp.row_lower_ = np.full(n_nodes, 2.0)
    lp.row_upper_ = np.full(n_nodes, 2.0)
    lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    lp.a_matrix_.start_ = np.arange(0, 2 * m + 1, 2, dtype=np.int32)
    lp.a_matrix_.index_ = np.stack([edges.u, edges.v], axis=1).reshape(-1).astype(np.int32)
    lp.a_matrix_.value_ = np.ones(2 * m)
    h.passModel(lp)
    return h


def add_subtour_cuts(h: highspy.Highs, e: StspEdges, masks: list[NDArray[np.bool_]]) -> int:
    """Add ``x(delta(S)) >= 2`` or the equivalent ``x(E(S)) <= |S| - 1``, whichever has fewer non-zeros.

    Returns
    -------
    int
        The number of rows added (sets with ``|S| < 2`` or ``|S| > N - 2`` are skipped).
    """
    starts, index, values, lower, upper = [0], [], [], [], []
    for s in masks:
        size = int(s.sum())
        if size < 2 or size > e.n_nodes - 2:
            continue
        su, sv = s[e.u], s[e.v]
        inside = np.flatnonzero(su & sv)
        cross = np.flatnonzero(su ^ sv)
        if inside.shape[0] <= cross.shape[0]:
            cols, lo, hi = inside, -highspy.kHighsInf, float(size - 1)
        else:
            cols, lo, hi = cross, 2.0, highspy.kHighsInf
        index.append(cols.astype(np.int32))
        values.append(np.ones(cols.shape[0]))
        starts.append(starts[-1] + cols.shape[0])
        lower.append(lo)
        upper.append(hi)
    if not lower:
        return 0
    nnz = starts[-1]
    h.addRows(
        len(lower),
        np.asarray(lower),
        np.asarray(upper),
        nnz,
        np.asarray(starts[:-1], dtype=np.int32),
        np.concatenate(index),
        np.concatenate(values),
    )
    return len(lower)


def run(h: highspy.Highs, seconds: float) -> tuple[bool, NDArray[np.float64] | None]:
    """Solve the current model within ``seconds``; return (finished to optimality, column values or None)."""
    h.setOptionValue("time_limit", max(seconds, 1e-3))
    h.run()
    status = h.getModelStatus()
    finished = status == highspy.HighsModelStatus.kOptimal
    sol = h.getSolution()
    x = np.asarray(sol.col_value, dtype=np.float64) if sol.value_valid else None
    return finished, x
