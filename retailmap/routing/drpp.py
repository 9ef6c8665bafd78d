"""The Laporte DRPP -> ATSP transform and its decode (docs/design.md section 4).

Given ``R`` required arcs (shelf sides, or the required arcs of a Campos instance) with service costs
``c_k`` and a matrix ``connect[j, k]`` = cost of the cheapest way from the end of arc ``j`` to the start of
arc ``k``, the ATSP has one vertex per required arc (plus one depot vertex) and costs ``s_jk = connect[j, k]``.
The service costs are constant over all routes and are added once: route cost = ATSP tour cost +
``sum(c_k)``. The store planner passes free-space path lengths in integer millimetres as ``connect``;
:mod:`retailmap.routing.drpp_walk` builds it from a digraph's shortest paths.

Notes
-----
Any closed route that services every required arc once decomposes into the services, in some cyclic order
``k_1 .. k_R``, and the connections between them, each costing at least ``connect[k_t, k_{t+1}]``; the ATSP
tour in that order costs no more. Conversely an ATSP tour expands into a route of cost tour +
``sum(c_k)`` by inserting the connecting paths. So optimal tours and optimal routes correspond (Laporte 1997,
"Modeling and solving several classes of arc routing problems as traveling salesman problems").
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import CostMatrixError, TourError

__all__ = ["DrppAtsp", "drpp_to_atsp", "tour_to_arc_order"]


@dataclass(frozen=True, slots=True, eq=False)
class DrppAtsp:
    """The ATSP of a DRPP.

    Attributes
    ----------
    costs
        ``(V, V) int64`` ATSP costs, ``V = R + 1`` with a depot (vertex 0), else ``V = R``.
    arc_of_vertex
        ``(V,) int64`` the required arc (index into ``required_cost``) each vertex stands for; -1 for the depot.
    required_total
        ``sum(required_cost)``: add it to an ATSP tour cost to get the route cost.
    """

    costs: NDArray[np.int64]
    arc_of_vertex: NDArray[np.int64]
    required_total: int

    @property
    def has_depot(self) -> bool:
        """Whether vertex 0 is a depot rather than a required arc."""
        return bool(self.arc_of_vertex.shape[0] and self.arc_of_vertex[0] < 0)

    def route_cost(self, atsp_cost: int) -> int:
        """Total route cost (connections + services) of an ATSP tour of cost ``atsp_cost``."""
        return int(atsp_cost) + self.required_total


def _int_array(a: ArrayLike, shape: tuple[int, ...], what: str) -> NDArray[np.int64]:
    arr = np.asarray(a)
    if arr.shape != shape:
        raise CostMatrixError(f"{what} must have shape {shape}, got {arr.shape}")
    if not np.issubdtype(arr.dtype, np.integer):
        raise CostMatrixError(f"{what} must hold integers (e.g. millimetres), got dtype {arr.dtype}")
    out = arr.astype(np.int64)
    if out.size and out.min() < 0:
        raise CostMatrixError(f"{what} has a negative entry {int(out.min())}")
    return out


def drpp_to_atsp(
    required_cost: ArrayLike,
    connect: ArrayLike,
    *,
    from_depot: ArrayLike | None = None,
    to_depot: ArrayLike | None = None,
) -> DrppAtsp:
    """Laporte's transform: the ATSP whose tours are the service orders of the required arcs.

    Parameters
    ----------
    required_cost
        ``(R,) int`` service cost of each required arc (its length).
    connect
        ``(R, R) int`` cost from the end (head) of arc ``j`` to the start (tail) of arc ``k``; the diagonal is
        ignored.
    from_depot, to_depot
        ``(R,) int`` cost from the depot to the start of each arc and from the end of each arc back to the
        depot, both or neither. The depot becomes vertex 0 (a required arc of length 0 at the depot), so a
        tour read from vertex 0 starts and ends there. Without a depot the route is a closed circuit.

    Returns
    -------
    DrppAtsp
        ATSP costs ``s_jk = connect[j, k]`` (service costs not included: see ``required_total``).

    Raises
    ------
    CostMatrixError
        On wrong shapes, non-integer or negative entries.
    """
    c = _int_array(required_cost, np.shape(required_cost), "required_cost")
    if c.ndim != 1 or c.shape[0] == 0:
        raise CostMatrixError(f"required_cost must be a non-empty 1-D array, got shape {c.shape}")
    r = c.shape[0]
    s = _int_array(connect, (r, r), "connect").copy()
    np.fill_diagonal(s, 0)
    arcs = np.arange(r, dtype=np.int64)
    if (from_depot is None) != (to_depot is None):
        raise CostMatrixError("give both from_depot and to_depot, or neither")
    if from_depot is not None and to_depot is not None:
        full = np.zeros((r + 1, r + 1), dtype=np.int64)
        full[1:, 1:] = s
        full[0, 1:] = _int_array(from_depot, (r,), "from_depot")
        full[1:, 0] = _int_array(to_depot, (r,), "to_depot")
        s = full
        arcs = np.concatenate([[-1], arcs])
    s.setflags(write=False)
    arcs.setflags(write=False)
    return DrppAtsp(costs=s, arc_of_vertex=arcs, required_total=int(c.sum()))


def tour_to_arc_order(transform: DrppAtsp, tour: Sequence[int] | NDArray[np.int64]) -> NDArray[np.int64]:
    """Decode an ATSP tour into the service order of the required arcs, verifying it.

    Parameters
    ----------
    transform
        The :class:`DrppAtsp` the tour belongs to.
    tour
        ``(V,)`` ATSP tour. With a depot it is rotated to start at the depot.

    Returns
    -------
    (R,) int64
        Required-arc indices in service order (depot dropped).

    Raises
    ------
    TourError
        If the tour does not visit every vertex exactly once, i.e. does not service every required arc once.
    """
    t = np.asarray(tour, dtype=np.int64)
    v = transform.arc_of_vertex.shape[0]
    if t.shape != (v,) or np.any(np.sort(t) != np.arange(v)):
        raise TourError(f"ATSP tour must visit each of the {v} vertices once (every required arc once)")
    if transform.has_depot:
        t = np.roll(t, -int(np.flatnonzero(t == 0)[0]))[1:]
    order = transform.arc_of_vertex[t]
    return np.ascontiguousarray(order)
