"""Subtour-elimination cut separation on the support graph of an LP solution (arcs or edges, weights ``x``).

Used by :mod:`retailmap.routing.solvers.exact`. A cut is a node set ``S`` (``2 <= |S| <= N - 2``) whose
subtour-elimination constraint the current solution violates: ``x(delta(S)) >= 2`` on the symmetric support
graph, which for an ATSP solution with in-degree = out-degree = 1 is ``x(delta+(S)) >= 1``.
"""

from __future__ import annotations

import networkx as nx
import numpy as np
from numpy.typing import NDArray
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

__all__ = ["component_cuts", "min_cut"]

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
