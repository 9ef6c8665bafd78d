"""The ATSP as a HiGHS model over a subset of its arcs: assignment rows, subtour cuts, pricing, fixing.

Used by :mod:`retailmap.routing.solvers.exact`. Columns are arcs ``i -> j`` (``x_ij``); rows are the
out-degree and in-degree equations and the subtour-elimination cuts found so far. The model starts on a
sparse core of cheap arcs; :meth:`ArcModel.price` computes the reduced cost of every arc of the full matrix
from the row duals and brings in the negative ones, so the LP value is a bound for the whole ATSP.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import highspy
import numpy as np
from numpy.typing import NDArray

from .highs_model import new_highs

__all__ = ["ArcModel", "Cut"]

_RC_TOL = 1e-7  # reduced costs above -_RC_TOL count as non-negative


@dataclass(frozen=True, slots=True, eq=False)
class Cut:
    """A subtour-elimination cut on the node set ``mask``.

    ``inside`` picks the form: ``x(A(S)) <= |S| - 1`` (arcs with both ends in ``S``) or, when ``False``,
    ``x(delta+(S)) >= 1`` (arcs leaving ``S``). Both are valid and equivalent under the degree equations.
    """

    mask: NDArray[np.bool_]
    inside: bool

    def coefficients(self, tails: NDArray[np.int64], heads: NDArray[np.int64]) -> NDArray[np.bool_]:
        """Which of the arcs ``tails -> heads`` have coefficient 1 in the cut's row."""
        if self.inside:
            return self.mask[tails] & self.mask[heads]
        return self.mask[tails] & ~self.mask[heads]


@dataclass
class ArcModel:
    """A HiGHS model of the ATSP over the arcs ``tails[k] -> heads[k]`` (mutable working state).

    Attributes
    ----------
    costs
        ``(n, n) int64`` the full ATSP matrix.
    tails, heads
        ``(K,) int64`` the model's arcs, in column order.
    cuts
        Every subtour cut added, in row order after the ``2n`` degree rows.
    """

    costs: NDArray[np.int64]
    tails: NDArray[np.int64]
    heads: NDArray[np.int64]
    highs: highspy.Highs
    cuts: list[Cut] = field(default_factory=list)

    @classmethod
    def build(cls, costs: NDArray[np.int64], tails: NDArray[np.int64], heads: NDArray[np.int64]) -> ArcModel:
        """Assignment LP ``min c x``, ``x(delta+(i)) = x(delta-(i)) = 1``, ``x >= 0`` over the given arcs."""
        n = costs.shape[0]
        h = new_highs()
        h.setOptionValue("threads", 1)
        lp = highspy.HighsLp()
        k = tails.shape[0]
        lp.num_col_ = k
        lp.num_row_ = 2 * n
        lp.col_cost_ = costs[tails, heads].astype(np.float64)
        lp.col_lower_ = np.zeros(k)
        lp.col_upper_ = np.full(k, highspy.kHighsInf)  # x <= 1 follows from the degree rows
        lp.row_lower_ = np.ones(2 * n)
        lp.row_upper_ = np.ones(2 * n)
        lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
        lp.a_matrix_.start_ = np.arange(0, 2 * k + 1, 2, dtype=np.int32)
        lp.a_matrix_.index_ = np.stack([tails, n + heads], axis=1).reshape(-1).astype(np.int32)
        lp.a_matrix_.value_ = np.ones(2 * k)
        h.passModel(lp)
        return cls(costs, tails.copy(), heads.copy(), h)

    @property
    def n(self) -> int:
        """Number of ATSP vertices."""
        return int(self.costs.shape[0])

    def add_cuts(self, masks: list[NDArray[np.bool_]]) -> int:
        """Add the subtour cut of each node set (``2 <= |S| <= n - 2``) in its form with fewer non-zeros."""
        starts, index, lower, upper = [0], [], [], []
        for s in masks:
            size = int(s.sum())
            if size < 2 or size > self.n - 2:
                continue
            inside_cols = np.flatnonzero(s[self.tails] & s[self.heads])
            cross_cols = np.flatnonzero(s[self.tails] & ~s[self.heads])
            inside = inside_cols.shape[0] <= cross_cols.shape[0]
            cols = inside_cols if inside else cross_cols
            self.cuts.append(Cut(s.copy(), inside))
            index.append(cols.astype(np.int32))
            starts.append(starts[-1] + cols.shape[0])
            lower.append(-highspy.kHighsInf if inside else 1.0)
            upper.append(float(size - 1) if inside else highspy.kHighsInf)
        if not lower:
            return 0
        idx = np.concatenate(index)
        self.highs.addRows(
            len(lower),
            np.asarray(lower),
            np.asarray(upper),
            idx.shape[0],
            np.asarray(starts[:-1], dtype=np.int32),
            idx,
            np.ones(idx.shape[0]),
        )
        return len(lower)

    def add_arcs(self, tails: NDArray[np.int64], heads: NDArray[np.int64], upper: float = highspy.kHighsInf) -> None:
        """Add arc columns with their coefficients in the degree rows and in every cut."""
        if tails.shape[0] == 0:
            return
        n = self.n
        rows: list[list[int]] = [[int(t), n + int(h)] for t, h in zip(tails.tolist(), heads.tolist(), strict=True)]
        for r, cut in enumerate(self.cuts):
            for col in np.flatnonzero(cut.coefficients(tails, heads)).tolist():
                rows[col].append(2 * n + r)
        starts = np.cumsum([0] + [len(r) for r in rows[:-1]]).astype(np.int32)
        index = np.asarray([i for r in rows for i in r], dtype=np.int32)
        k = tails.shape[0]
        self.highs.addCols(
            k,
            self.costs[tails, heads].astype(np.float64),
            np.zeros(k),
            np.full(k, upper),
            index.shape[0],
            starts,
            index,
            np.ones(index.shape[0]),
        )
        self.tails = np.concatenate([self.tails, tails])
        self.heads = np.concatenate([self.heads, heads])

    def reduced_costs(self) -> NDArray[np.float64]:
        """``(n, n)`` reduced cost of every arc of the full matrix under the current row duals (diagonal inf).

        Notes
        -----
        ``rc_ij = c_ij - u_i - v_j - sum_S y_S a_S(i, j)`` with ``u``, ``v`` the duals of the out- and in-degree
        rows and ``a_S(i, j)`` the arc's coefficient in cut ``S``: ``1[i in S][j in S]`` for the inside form,
        ``1[i in S][j not in S]`` for the leaving form. Summed over the cuts as two matrix products.
        """
        n = self.n
        duals = np.asarray(self.highs.getSolution().row_dual, dtype=np.float64)
        rc = self.costs.astype(np.float64) - duals[:n, None] - duals[None, n : 2 * n]
        y = duals[2 * n :]
        if self.cuts:
            masks = np.stack([c.mask for c in self.cuts]).astype(np.float64)
            inside = np.asarray([c.inside for c in self.cuts])
            if inside.any():
                m = masks[inside]
                rc -= (m.T * y[inside]) @ m
            if (~inside).any():
                m = masks[~inside]
                rc -= (m.T * y[~inside]) @ (1.0 - m)
        np.fill_diagonal(rc, np.inf)
        return rc

    def price(self, most: int) -> int:
        """Add up to ``most`` arcs of negative reduced cost (most negative first); return how many were added."""
        rc = self.reduced_costs()
        rc[self.tails, self.heads] = np.inf
        flat = np.flatnonzero(rc.reshape(-1) < -_RC_TOL)
        if flat.shape[0] == 0:
            return 0
        if flat.shape[0] > most:
            flat = flat[np.argsort(rc.reshape(-1)[flat])[:most]]
        tails, heads = np.divmod(flat.astype(np.int64), self.n)
        self.add_arcs(tails, heads)
        return int(flat.shape[0])

    def values(self) -> NDArray[np.float64]:
        """Column values of the last solve."""
        return np.asarray(self.highs.getSolution().col_value, dtype=np.float64)
