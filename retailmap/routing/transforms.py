"""ATSP <-> STSP by the 3-node transform (Karp 1972; Jonker & Volgenant 1983), docs/design.md section 4.

Every ATSP vertex ``i`` (of ``n``) becomes three STSP nodes ``u_i = i``, ``u_{n+i} = n + i`` and
``u_{2n+i} = 2n + i`` joined by the 0-cost chain ``u_i - u_{n+i} - u_{2n+i}``; the ATSP arc ``i -> j`` becomes the
edge ``u_{2n+i} - u_j`` with cost ``s_ij``; every other pair costs a large finite ``M``.

Notes
-----
``u_{n+i}`` has only its two chain edges below ``M``, so a tour without ``M`` edges passes every triple as
``u_i, u_{n+i}, u_{2n+i}`` (or its reverse) and leaves ``u_{2n+i}`` to some ``u_j``: read in the direction of the
chains it is the ATSP tour ``i -> j -> ...`` with the same cost. Conversely every ATSP tour ``t`` encodes as
``t_0, n + t_0, 2n + t_0, t_1, ...``. With ``M = 1 + sum_i max_{j != i} s_ij`` (costs >= 0) every ATSP tour
costs less than ``M``, so any STSP tour using an ``M`` edge is worse than every M-free one and an optimal STSP
tour decodes to an optimal ATSP tour.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import CostMatrixError, TourError

__all__ = [
    "COST_SUM_LIMIT",
    "StspEdges",
    "atsp_to_stsp",
    "atsp_tour_to_stsp",
    "big_m",
    "check_costs",
    "stsp_edges",
    "stsp_to_atsp_tour",
    "tour_cost",
]


COST_SUM_LIMIT = 2**53
"""Bound on ``sum_i max_j s_ij`` (every tour's cost, and ``M - 1``): exact in int64 sums and in float64."""


@dataclass(frozen=True, slots=True, eq=False)
class StspEdges:
    """The finite edges of the 3-node STSP (everything but the ``M`` pairs), for the exact solver.

    Attributes
    ----------
    n_nodes
        ``3n``.
    u, v
        ``(E,) int64`` edge ends, ``u < v``; the first ``2n`` edges are the chains
        ``(i, n+i)`` then ``(n+i, 2n+i)``, then ``(j, 2n+i)`` for every ATSP arc ``i -> j`` in row-major order.
    w
        ``(E,) int64`` edge costs.
    """

    n_nodes: int
    u: NDArray[np.int64]
    v: NDArray[np.int64]
    w: NDArray[np.int64]

    @property
    def n_edges(self) -> int:
        """Number of finite edges, ``2n + n(n-1)``."""
        return int(self.u.shape[0])


def check_costs(costs: ArrayLike) -> NDArray[np.int64]:
    """Validate an ATSP cost matrix and return it as ``(n, n) int64`` with a zero diagonal.

    Raises
    ------
    CostMatrixError
        If it is not a non-empty square matrix of integers, an off-diagonal cost is negative, or the sum over
        rows of each row's largest cost (a bound on every tour, and ``M - 1``) reaches ``2^53``: beyond that
        int64 sums of the transform and the float64 LP would no longer be exact.
    """
    a = np.asarray(costs)
    if a.ndim != 2 or a.shape[0] != a.shape[1] or a.shape[0] == 0:
        raise CostMatrixError(f"cost matrix must be square and non-empty, got shape {a.shape}")
    integral_floats = np.issubdtype(a.dtype, np.floating) and np.all(np.isfinite(a)) and np.all(a == np.round(a))
    if not np.issubdtype(a.dtype, np.integer) and not integral_floats:
        raise CostMatrixError(f"cost matrix must hold integers (e.g. millimetres), got dtype {a.dtype}")
    if integral_floats and a.size and float(np.abs(a).max()) >= 2.0**63:
        raise CostMatrixError("cost matrix holds a value that does not fit a 64-bit integer")
    out = a.astype(np.int64, copy=True)
    np.fill_diagonal(out, 0)
    if out.min() < 0:
        i, j = np.unravel_index(int(np.argmin(out)), out.shape)
        raise CostMatrixError(f"negative cost {int(out[i, j])} at ({i}, {j})")
    worst = sum(int(v) for v in out.max(axis=1).tolist())  # Python ints: no overflow while checking
    if worst >= COST_SUM_LIMIT:
        raise CostMatrixError(
            f"costs too large: the rows' largest costs sum to {worst}, which must stay below 2^53 = "
            f"{COST_SUM_LIMIT} so that tour costs and the forbidden-pair cost M are exact (scale the costs down)"
        )
    return out


def big_m(costs: NDArray[np.int64]) -> int:
    """Return the cost ``M`` of the forbidden STSP pairs: ``1 + sum_i max_{j != i} s_ij`` (> every ATSP tour)."""
    return 1 + int(costs.max(axis=1).sum())


def tour_cost(costs: NDArray[np.int64], tour: Sequence[int] | NDArray[np.int64]) -> int:
    """Cost of the closed tour ``tour[0] -> tour[1] -> ... -> tour[0]`` under ``costs``."""
    t = np.asarray(tour, dtype=np.int64)
    return int(costs[t, np.roll(t, -1)].sum())


def atsp_to_stsp(costs: ArrayLike) -> NDArray[np.int64]:
    """Build the ``(3n, 3n) int64`` symmetric cost matrix of the 3-node transform (diagonal 0, forbidden pairs ``M``).

    Parameters
    ----------
    costs
        ``(n, n)`` non-negative integer ATSP costs (diagonal ignored).
    """
    s = check_costs(costs)
    n = s.shape[0]
    c = np.full((3 * n, 3 * n), big_m(s), dtype=np.int64)
    idx = np.arange(n)
    c[idx, n + idx] = c[n + idx, idx] = 0
    c[n + idx, 2 * n + idx] = c[2 * n + idx, n + idx] = 0
    out_block = s.copy()
    np.fill_diagonal(out_block, big_m(s))
    c[2 * n :, :n] = out_block  # row 2n+i, column j: s_ij
    c[:n, 2 * n :] = out_block.T
    np.fill_diagonal(c, 0)
    return c


def stsp_edges(costs: ArrayLike) -> StspEdges:
    """List the finite edges of :func:`atsp_to_stsp` (``2n`` chains and ``n(n-1)`` arc edges), without ``M``."""
    s = check_costs(costs)
    n = s.shape[0]
    idx = np.arange(n, dtype=np.int64)
    ii, jj = np.nonzero(~np.eye(n, dtype=bool))
    u = np.concatenate([idx, n + idx, jj.astype(np.int64)])
    v = np.concatenate([n + idx, 2 * n + idx, 2 * n + ii.astype(np.int64)])
    w = np.concatenate([np.zeros(2 * n, dtype=np.int64), s[ii, jj]])
    return StspEdges(n_nodes=3 * n, u=u, v=v, w=w)


def atsp_tour_to_stsp(tour: Sequence[int] | NDArray[np.int64], n: int) -> NDArray[np.int64]:
    """Encode an ATSP tour as the ``(3n,)`` STSP tour ``t_0, n+t_0, 2n+t_0, t_1, ...`` of the same cost."""
    t = _check_permutation(np.asarray(tour, dtype=np.int64), n, "ATSP tour")
    return np.stack([t, n + t, 2 * n + t], axis=1).reshape(-1)


def stsp_to_atsp_tour(stsp_tour: Sequence[int] | NDArray[np.int64], n: int) -> NDArray[np.int64]:
    """Decode and verify an STSP tour of the 3-node transform into the ``(n,)`` ATSP tour it stands for.

    The tour may start anywhere and run in either direction; the result starts at ATSP vertex 0 and follows
    the chains' direction, so ``stsp_to_atsp_tour(atsp_tour_to_stsp(t, n), n) == t`` for ``t[0] == 0``.

    Raises
    ------
    TourError
        If it is not a permutation of ``0 .. 3n-1`` or a triple is not visited as the unbroken chain
        ``u_i, u_{n+i}, u_{2n+i}`` (which is the case exactly when the tour uses an ``M`` pair).
    """
    t = _check_permutation(np.asarray(stsp_tour, dtype=np.int64), 3 * n, "STSP tour")
    if n == 1:
        return np.zeros(1, dtype=np.int64)
    # Orient: the chain runs i -> n+i -> 2n+i, so the node after u_0 must be u_n.
    pos = int(np.flatnonzero(t == 0)[0])
    if t[(pos + 1) % (3 * n)] != n:
        t = t[::-1]
        pos = 3 * n - 1 - pos
    t = np.roll(t, -pos).reshape(n, 3)
    heads = t[:, 0]
    if np.any(heads >= n) or np.any(t[:, 1] != heads + n) or np.any(t[:, 2] != heads + 2 * n):
        bad = int(np.flatnonzero((heads >= n) | (t[:, 1] != heads + n) | (t[:, 2] != heads + 2 * n))[0])
        raise TourError(f"STSP tour breaks the chain structure at position {3 * bad} (uses a forbidden M edge)")
    return heads.copy()


def _check_permutation(t: NDArray[np.int64], size: int, what: str) -> NDArray[np.int64]:
    if t.ndim != 1 or t.shape[0] != size:
        raise TourError(f"{what} must have {size} entries, got shape {t.shape}")
    if np.any(np.sort(t) != np.arange(size)):
        raise TourError(f"{what} is not a permutation of 0..{size - 1}")
    return t
