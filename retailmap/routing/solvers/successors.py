"""ATSP tours and cycle covers as successor arrays: cycles of an assignment, Karp's patching into one tour."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["cycles_of", "patch", "successors_of", "tour_of"]


def successors_of(n: int, tails: NDArray[np.int64], heads: NDArray[np.int64]) -> NDArray[np.int64] | None:
    """Successor array ``succ[i] = j`` of ``n`` arcs forming a cycle cover, or ``None`` if they are not one."""
    if tails.shape[0] != n:
        return None
    succ = np.full(n, -1, dtype=np.int64)
    succ[tails] = heads
    if np.any(succ < 0) or np.any(np.sort(heads) != np.arange(n)) or np.any(succ == np.arange(n)):
        return None
    return succ


def cycles_of(succ: NDArray[np.int64]) -> list[NDArray[np.int64]]:
    """The cycles of a permutation, each as its vertex sequence."""
    n = succ.shape[0]
    seen = np.zeros(n, dtype=bool)
    out = []
    for s in range(n):
        if seen[s]:
            continue
        cycle = [s]
        seen[s] = True
        cur = int(succ[s])
        while cur != s:
            cycle.append(cur)
            seen[cur] = True
            cur = int(succ[cur])
        out.append(np.asarray(cycle, dtype=np.int64))
    return out


def tour_of(succ: NDArray[np.int64]) -> NDArray[np.int64] | None:
    """The tour from vertex 0 of a one-cycle successor array, or ``None`` if it has subtours."""
    cycles = cycles_of(succ)
    return cycles[0] if len(cycles) == 1 else None


def patch(costs: NDArray[np.int64], cycles: list[NDArray[np.int64]]) -> NDArray[np.int64]:
    """Merge disjoint cycles into one tour from vertex 0 by cheapest arc exchanges (Karp's patching).

    Notes
    -----
    Merging cycle ``A`` (arc ``a -> a'``) with cycle ``B`` (arc ``b -> b'``) replaces both arcs by
    ``a -> b'`` and ``b -> a'`` at cost ``c(a, b') + c(b, a') - c(a, a') - c(b, b')``. The largest cycle
    absorbs, one at a time, the cycle with the cheapest exchange.
    """
    rest = sorted((np.asarray(c, dtype=np.int64) for c in cycles), key=len)
    tour = rest.pop()
    while rest:
        a, a2 = tour, np.roll(tour, -1)
        best: tuple[int, int, int, int] | None = None  # (delta, cycle, position in tour, position in cycle)
        for k, b in enumerate(rest):
            b2 = np.roll(b, -1)
            delta = costs[np.ix_(a, b2)] + costs[np.ix_(b, a2)].T - costs[a, a2][:, None] - costs[b, b2][None, :]
            flat = int(np.argmin(delta))
            i, j = divmod(flat, delta.shape[1])
            if best is None or int(delta[i, j]) < best[0]:
                best = (int(delta[i, j]), k, i, j)
        if best is None:  # pragma: no cover - rest is non-empty
            break
        _, k, i, j = best
        b = rest.pop(k)
        # a_0 .. a_i -> b_{j+1} .. b_j -> a_{i+1} ..
        tour = np.concatenate([tour[: i + 1], np.roll(b, -(j + 1)), tour[i + 1 :]])
    return np.roll(tour, -int(np.flatnonzero(tour == 0)[0]))
