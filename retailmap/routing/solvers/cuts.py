"""Subtour-elimination cut separation for the symmetric TSP on a sparse edge list.

Used by :mod:`retailmap.routing.solvers.exact`. A cut is a node set ``S`` (``2 <= |S| <= N - 2``) whose
subtour-elimination constraint ``x(delta(S)) >= 2`` the current solution violates.
"""

from __future__ import annotations

import networkx as nx
import numpy as np
from numpy.typing import NDArray
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

__all__ = ["component_cuts", "min_cut", "tour_from_edges"]

_EPS = 1e-6


def _components(n_nodes: int, u: NDArray[np.int64], v: NDArray[np.int64]) -> tuple[int, NDArray[np.int32]]:
    graph = coo_matrix((np.ones(u.shape[0]), (u, v)), shape=(n_nodes, n_nodes))
    count, labels = connected_components(graph, directed=False)
    return int(count), labels


def component_cuts(
    n_nodes: int, u: NDArray[np.int64], v: NDArray[np.int64], x: NDArray[np.float64]
) -> list[NDArray[np.bool_]]:
    """One cut per connected component of the support graph ``{e : x_e > 0}``, if it has more than one.

    Returns
    -------
    list of (N,) bool
        Node masks; empty when the support graph is connected.
    """
    keep = x > _EPS
    count, labels = _components(n_nodes, u[keep], v[keep])
    if count <= 1:
        return []
    return [labels == c for c in range(count)]


def min_cut(
    n_nodes: int, u: NDArray[np.int64], v: NDArray[np.int64], x: NDArray[np.float64]
) -> NDArray[np.bool_] | None:
    """Find the global minimum cut of the support graph if it is below 2 (a violated subtour constraint).

    Notes
    -----
    Edges at ``x_e = 1`` are contracted first (in a tour-like solution they form paths; a cut through one
    rarely separates better), then Stoer-Wagner runs on the much smaller contracted graph. The contraction
    makes this a heuristic: a ``None`` does not prove that no subtour constraint is violated, which the exact
    solver does not need (its integer phase checks connectivity directly).
    """
    keep = x > _EPS
    uu, vv, xx = u[keep], v[keep], x[keep]
    ones = xx >= 1.0 - _EPS
    _, group = _components(n_nodes, uu[ones], vv[ones])
    gu, gv = group[uu], group[vv]
    cross = gu != gv
    graph: nx.Graph = nx.Graph()
    graph.add_nodes_from(np.unique(group).tolist())
    for a, b, w in zip(gu[cross].tolist(), gv[cross].tolist(), xx[cross].tolist(), strict=True):
        if graph.has_edge(a, b):
            graph[a][b]["weight"] += w
        else:
            graph.add_edge(a, b, weight=w)
    if graph.number_of_nodes() < 2 or not nx.is_connected(graph):
        return None
    value, (side, _) = nx.stoer_wagner(graph)
    if value >= 2.0 - _EPS:
        return None
    return np.isin(group, np.asarray(side))


def tour_from_edges(n_nodes: int, u: NDArray[np.int64], v: NDArray[np.int64]) -> NDArray[np.int64] | None:
    """Return the node order of a Hamiltonian cycle given as its ``n_nodes`` edges, or ``None`` if they are not one."""
    if u.shape[0] != n_nodes:
        return None
    adj: list[list[int]] = [[] for _ in range(n_nodes)]
    for a, b in zip(u.tolist(), v.tolist(), strict=True):
        adj[a].append(b)
        adj[b].append(a)
    if any(len(nb) != 2 for nb in adj):
        return None
    order = [0]
    prev, cur = -1, 0
    for _ in range(n_nodes - 1):
        nxt = adj[cur][0] if adj[cur][0] != prev else adj[cur][1]
        prev, cur = cur, nxt
        if cur == 0:
            return None
        order.append(cur)
    return np.asarray(order, dtype=np.int64) if 0 in adj[cur] else None


def cycles_from_edges(n_nodes: int, u: NDArray[np.int64], v: NDArray[np.int64]) -> list[list[int]] | None:
    """Split a 2-regular edge set (a perfect 2-matching) into cycles (node sequences); ``None`` if not 2-regular."""
    if u.shape[0] != n_nodes:
        return None
    adj: list[list[int]] = [[] for _ in range(n_nodes)]
    for a, b in zip(u.tolist(), v.tolist(), strict=True):
        adj[a].append(b)
        adj[b].append(a)
    if any(len(nb) != 2 or nb[0] == nb[1] for nb in adj):
        return None
    seen = np.zeros(n_nodes, dtype=bool)
    cycles = []
    for s in range(n_nodes):
        if seen[s]:
            continue
        cycle = [s]
        seen[s] = True
        prev, cur = s, adj[s][0]
        while cur != s:
            cycle.append(cur)
            seen[cur] = True
            prev, cur = cur, adj[cur][0] if adj[cur][0] != prev else adj[cur][1]
        cycles.append(cycle)
    return cycles


def patch_cycles(cycles: list[list[int]], dense: NDArray[np.int64]) -> NDArray[np.int64]:
    """Merge disjoint cycles into one tour by cheapest 2-edge exchanges (Karp's patching, symmetric form).

    Notes
    -----
    Merging cycle ``A`` with edge ``(a1, a2)`` and cycle ``B`` with edge ``(b1, b2)`` drops both edges and
    adds ``(a1, b1), (a2, b2)`` or ``(a1, b2), (a2, b1)``. The largest cycle absorbs, one at a time, the
    cycle with the cheapest such exchange. On the 3-node STSP forbidden pairs cost ``M`` and are avoided
    whenever a finite exchange exists (the ATSP patching ``i -> j, k -> l`` to ``i -> l, k -> j``).
    """
    rest = [np.asarray(c, dtype=np.int64) for c in cycles]
    rest.sort(key=len)
    tour = rest.pop()
    while rest:
        a1, a2 = tour, np.roll(tour, -1)
        base_a = dense[a1, a2]
        best: tuple[int, int, int, int, bool] | None = None  # (delta, cycle, i, j, crossed)
        for k, b in enumerate(rest):
            b1, b2 = b, np.roll(b, -1)
            base = base_a[:, None] + dense[b1, b2][None, :]
            straight = dense[np.ix_(a1, b1)] + dense[np.ix_(a2, b2)] - base
            crossed = dense[np.ix_(a1, b2)] + dense[np.ix_(a2, b1)] - base
            for cross, delta in ((False, straight), (True, crossed)):
                flat = int(np.argmin(delta))
                bi, bj = divmod(flat, delta.shape[1])
                if best is None or int(delta[bi, bj]) < best[0]:
                    best = (int(delta[bi, bj]), k, bi, bj, cross)
        assert best is not None
        _, k, i, j, cross = best
        b = rest.pop(k)
        path_a = np.roll(tour, -(i + 1))  # a2 ... a1
        path_b = np.roll(b, -(j + 1))  # b2 ... b1
        # straight: a1 -> b1 ... b2 -> a2; crossed: a1 -> b2 ... b1 -> a2
        tour = np.concatenate([path_a, path_b if cross else path_b[::-1]])
    return tour
