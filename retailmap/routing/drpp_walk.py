"""DRPP on a digraph (Campos instances): shortest connections, and expanding a service order into a walk.

Deadheading (driving without servicing) may use any arc, required or not, and takes the cheapest of
parallel copies; servicing a required arc costs that arc's own cost.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import shortest_path

from ..errors import RoutingError, TourError
from .campos import DrppInstance
from .drpp import DrppAtsp, drpp_to_atsp

__all__ = ["ClosedWalk", "GraphPaths", "campos_to_atsp", "expand_walk", "graph_paths", "verify_walk"]


@dataclass(frozen=True, slots=True, eq=False)
class GraphPaths:
    """All-pairs shortest deadhead paths of a DRPP digraph.

    Attributes
    ----------
    dist
        ``(V, V) int64`` shortest-path costs (``-1`` where unreachable).
    pred
        ``(V, V) int32`` predecessor of ``w`` on the shortest path from ``v`` (scipy convention, -9999 none).
    cheapest_arc
        ``(V, V) int64`` index of the cheapest arc ``v -> w`` (-1 if none).
    """

    dist: NDArray[np.int64]
    pred: NDArray[np.int32]
    cheapest_arc: NDArray[np.int64]


@dataclass(frozen=True, slots=True, eq=False)
class ClosedWalk:
    """A closed walk through a DRPP digraph.

    Attributes
    ----------
    arcs
        ``(L,) int64`` arc indices in driving order; ``heads[arcs[t]] == tails[arcs[t + 1]]``, cyclically.
    serviced
        ``(L,) bool`` which traversals service their (required) arc.
    cost
        Sum of the arcs' costs.
    """

    arcs: NDArray[np.int64]
    serviced: NDArray[np.bool_]
    cost: int


def graph_paths(instance: DrppInstance) -> GraphPaths:
    """Shortest deadhead paths over the whole digraph (scipy Dijkstra on the cheapest parallel copies).

    Notes
    -----
    scipy drops zero weights from sparse graphs, so every arc weighs ``cost + eps`` with
    ``eps = 1 / (2 |V|)``: a simple path has fewer than ``|V|`` arcs, so its ``eps`` terms add up to less than
    1/2 and, costs being integers, ``floor`` of the shifted distance is the exact shortest cost.
    """
    n = instance.n_vertices
    cheapest = np.full((n, n), -1, dtype=np.int64)
    order = np.lexsort((-instance.costs, instance.heads, instance.tails))  # cheapest copy written last
    cheapest[instance.tails[order], instance.heads[order]] = order
    t, h = np.nonzero(cheapest >= 0)
    eps = 1.0 / (2.0 * n)
    w = instance.costs[cheapest[t, h]].astype(np.float64) + eps
    graph = csr_matrix((w, (t, h)), shape=(n, n))
    shifted, pred = shortest_path(graph, method="D", directed=True, return_predecessors=True)
    reachable = np.isfinite(shifted)
    dist = np.where(reachable, np.floor(np.where(reachable, shifted, 0.0)), -1).astype(np.int64)
    return GraphPaths(dist=dist, pred=pred.astype(np.int32), cheapest_arc=cheapest)


def _path_arcs(cheapest: NDArray[np.int64], pred: NDArray[np.int32], v: int, x: int) -> list[int]:
    arcs: list[int] = []
    cur = x
    while cur != v:
        p = int(pred[v, cur])
        if p < 0:
            raise RoutingError(f"vertex {x + 1} is unreachable from vertex {v + 1}")
        arcs.append(int(cheapest[p, cur]))
        cur = p
    return arcs[::-1]


def campos_to_atsp(instance: DrppInstance, *, depot: int | None = None) -> tuple[DrppAtsp, GraphPaths]:
    """Laporte's ATSP of a Campos instance, connections = shortest deadhead paths.

    Parameters
    ----------
    instance
        The DRPP.
    depot
        Optional 0-based depot vertex (the route then starts and ends there); ``None`` = closed circuit.

    Raises
    ------
    RoutingError
        If a required arc cannot be reached from another (or from / back to the depot).
    """
    paths = graph_paths(instance)
    req = instance.required_arcs
    tails, heads = instance.tails[req], instance.heads[req]
    connect = paths.dist[np.ix_(heads, tails)]
    from_depot = to_depot = None
    if depot is not None:
        if not 0 <= depot < instance.n_vertices:
            raise RoutingError(f"{instance.name}: depot vertex {depot + 1} out of range 1..{instance.n_vertices}")
        from_depot, to_depot = paths.dist[depot, tails], paths.dist[heads, depot]
    for what, arr in (("connections", connect), ("from depot", from_depot), ("to depot", to_depot)):
        if arr is not None and np.any(arr < 0):
            raise RoutingError(f"{instance.name}: required arcs not mutually reachable ({what})")
    return drpp_to_atsp(instance.costs[req], connect, from_depot=from_depot, to_depot=to_depot), paths


def expand_walk(
    instance: DrppInstance, paths: GraphPaths, order: NDArray[np.int64], *, depot: int | None = None
) -> ClosedWalk:
    """Expand a service order of the required arcs into the closed walk it stands for, and verify it.

    Parameters
    ----------
    instance, paths
        The DRPP and its :func:`graph_paths`.
    order
        ``(R,)`` positions into ``instance.required_arcs`` in service order (from
        :func:`~retailmap.routing.drpp.tour_to_arc_order`).
    depot
        The depot vertex used for the transform, or ``None``.

    Raises
    ------
    TourError
        If the walk does not service every required arc exactly once (see :func:`verify_walk`).
    """
    req = instance.required_arcs[np.asarray(order, dtype=np.int64)]
    arcs: list[int] = []
    serviced: list[bool] = []
    at = depot if depot is not None else int(instance.tails[req[0]])
    for a in req.tolist():
        hop = _path_arcs(paths.cheapest_arc, paths.pred, at, int(instance.tails[a]))
        arcs += [*hop, a]
        serviced += [False] * len(hop) + [True]
        at = int(instance.heads[a])
    home = depot if depot is not None else int(instance.tails[req[0]])
    hop = _path_arcs(paths.cheapest_arc, paths.pred, at, home)
    arcs += hop
    serviced += [False] * len(hop)
    a_arr = np.asarray(arcs, dtype=np.int64)
    walk = ClosedWalk(arcs=a_arr, serviced=np.asarray(serviced, dtype=bool), cost=int(instance.costs[a_arr].sum()))
    verify_walk(instance, walk)
    return walk


def verify_walk(instance: DrppInstance, walk: ClosedWalk) -> None:
    """Check that a walk is closed, connected, and services every required arc once in its direction.

    Raises
    ------
    TourError
        Naming the first violation.
    """
    a = walk.arcs
    if a.shape[0] == 0:
        raise TourError(f"{instance.name}: empty walk")
    if np.any(instance.heads[a] != instance.tails[np.roll(a, -1)]):
        t = int(np.flatnonzero(instance.heads[a] != instance.tails[np.roll(a, -1)])[0])
        raise TourError(f"{instance.name}: walk is not connected/closed after step {t}")
    done = a[walk.serviced]
    if np.any(~instance.required[done]):
        raise TourError(f"{instance.name}: walk services a non-required arc")
    counts = np.bincount(done, minlength=instance.n_arcs)[instance.required]
    if np.any(counts != 1):
        raise TourError(
            f"{instance.name}: {int(np.sum(counts == 0))} required arcs unserviced, "
            f"{int(np.sum(counts > 1))} serviced twice"
        )
    if walk.cost != int(instance.costs[a].sum()):
        raise TourError(f"{instance.name}: walk cost {walk.cost} != sum of its arcs")
