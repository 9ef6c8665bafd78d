"""Tracing a route in side order: the drivable connections, the filming lines, the waypoints and the path.

Used by the planner (:func:`.plan.plan_route`, on the static map) and by the re-tracing around newly seen
obstacles (:func:`.retrace.retrace_route`), so both write the same kind of route.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from ..geometry import FloatArray, Pose2D
from ..maps import OccupancyGrid
from ..shelves.records import ShelfSide
from .costs import FreeSpaceGraph
from .route import RouteSegment, discretize

if TYPE_CHECKING:
    from .plan import PlanParams


def connection(graph: FreeSpaceGraph, a: FloatArray, na: int, b: FloatArray, nb: int) -> FloatArray:
    """Drivable polyline from exact point ``a`` to exact point ``b`` through their graph nodes."""
    if graph.line_free(a, b):
        return np.array([a, b])
    pts = np.vstack([a, graph.path(na, nb), b])
    return graph.string_pull(pts)


def assemble_route(
    grid: OccupancyGrid,
    graph: FreeSpaceGraph,
    sides: list[ShelfSide],
    starts: npt.NDArray[np.int64],
    ends: npt.NDArray[np.int64],
    depot: int,
    start: Pose2D,
    order: npt.NDArray[np.int64],
    pp: PlanParams,
) -> tuple[tuple[RouteSegment, ...], FloatArray, FloatArray]:
    """Segments in order, waypoints ``(N, 3)`` and the whole path ``(M, 2)`` from the start back to it."""
    here, here_node = np.array([start.x, start.y]), depot
    segments, way, path = [], [], [here[None, :]]
    for k in order:
        s = sides[int(k)]
        conn = connection(graph, here, here_node, s.start, int(starts[k]))
        way.append(discretize(conn, pp.connection_spacing_m)[:-1])
        path.append(conn[1:])
        line = np.array([s.start, s.end])
        if graph.line_free(s.start, s.end):
            way.append(discretize(line, pp.waypoint_spacing_m, yaw=s.heading))
            path.append(s.end[None, :])
        else:  # an obstacle (seen after planning) stands on the filming line: film from the nearest detour
            detour = connection(graph, s.start, int(starts[k]), s.end, int(ends[k]))
            way.append(discretize(detour, pp.waypoint_spacing_m))
            path.append(detour[1:])
        segments.append(RouteSegment(s.id, s.shelf_id, s.start, s.end))
        here, here_node = s.end, int(ends[k])
    home = np.array([start.x, start.y])
    conn = connection(graph, here, here_node, home, depot)
    back = discretize(conn, pp.connection_spacing_m)
    if len(back):
        back[-1, 2] = start.yaw
    way.append(back)
    path.append(conn[1:])
    waypoints = np.vstack([w for w in way if len(w)])
    keep = np.concatenate([[True], np.hypot(*np.diff(waypoints[:, :2], axis=0).T) > 1e-6])
    return tuple(segments), waypoints[keep], np.vstack(path)
