"""Re-tracing a planned route around obstacles seen after planning (a box in an aisle), keeping its side order."""

from __future__ import annotations

import dataclasses
import logging

import numpy as np
import numpy.typing as npt

from ..maps import OccupancyGrid
from ..shelves import ShelfParams
from ..shelves.masks import inflated_free_mask
from ..shelves.records import ShelfSide
from .costs import FreeSpaceGraph, PathParams
from .plan import PlanParams, PlanResult
from .route import Route
from .trace import assemble_route

log = logging.getLogger(__name__)


def retrace_route(
    result: PlanResult,
    grid: OccupancyGrid,
    blocked: npt.NDArray[np.bool_],
    *,
    shelf_params: ShelfParams | None = None,
    path_params: PathParams | None = None,
    plan_params: PlanParams | None = None,
) -> Route:
    """Re-trace a planned route's connecting paths around newly seen obstacles, keeping its side order.

    What a navigation stack does when its costmap gains an obstacle (a box in an aisle): the order of the sides
    stays, the drives between them go around the obstacle. Sides themselves are kept as straight filming lines;
    an obstacle on one is left to the robot's local controller.

    Parameters
    ----------
    result
        The plan made on the static map.
    grid
        The static map.
    blocked
        ``(H, W)`` bool cells newly known to be occupied.
    shelf_params, path_params, plan_params
        As for :func:`plan_route` (the robot radius comes from ``shelf_params``).

    Returns
    -------
    Route
        The same route with new ``waypoints`` and ``path`` (``cost_m`` is still the static plan's).
    """
    sp = shelf_params or ShelfParams()
    pp = plan_params or PlanParams()
    costmap = OccupancyGrid(
        np.where(blocked, np.int8(100), grid.data).astype(np.int8),
        grid.frame,
        grid.occupied_thresh,
        grid.free_thresh,
        grid.name,
    )
    free = inflated_free_mask(costmap, sp.robot_radius_m, result.extraction.shelves)
    graph = FreeSpaceGraph(free, grid.frame, path_params)
    by_id = {s.id: s for s in result.sides.sides}
    sides = [by_id[seg.side_id] for seg in result.route.segments]
    starts = graph.snap(np.array([s.start for s in sides]).reshape(-1, 2), pp.snap_m)
    ends = graph.snap(np.array([s.end for s in sides]).reshape(-1, 2), pp.snap_m)
    if (starts < 0).any() or (ends < 0).any():
        # the obstacle covers a side end: film from the nearest drivable cell within COVERED_SNAP_M instead
        sides, starts, ends = move_covered_ends(graph, sides, starts, ends)
    st = result.route.start
    depot = int(graph.snap(np.array([[st.x, st.y]]), pp.snap_m)[0])
    if depot < 0 or (starts < 0).any() or (ends < 0).any():
        log.warning("an obstacle covers a side end or the start; keeping the static route's paths")
        return result.route
    try:
        segments, waypoints, path = assemble_route(
            grid, graph, sides, starts, ends, depot, st, np.arange(len(sides)), pp
        )
    except ValueError:  # the obstacle closes a passage: nothing better than the static paths
        log.warning("an obstacle closes a passage of the route; keeping the static route's paths")
        return result.route
    return dataclasses.replace(result.route, segments=segments, waypoints=waypoints, path=path)


#: How far a side end covered by a newly seen obstacle may move to the nearest drivable cell (m).
COVERED_SNAP_M = 1.0


def move_covered_ends(
    graph: FreeSpaceGraph, sides: list[ShelfSide], starts: npt.NDArray[np.int64], ends: npt.NDArray[np.int64]
) -> tuple[list[ShelfSide], npt.NDArray[np.int64], npt.NDArray[np.int64]]:
    """Move side ends that no longer snap onto the graph to their nearest node within :data:`COVERED_SNAP_M`."""
    out, starts, ends = list(sides), starts.copy(), ends.copy()
    for k, s in enumerate(sides):
        moved = {}
        for name, nodes in (("start", starts), ("end", ends)):
            if nodes[k] < 0:
                node = int(graph.snap(getattr(s, name)[None, :], COVERED_SNAP_M)[0])
                nodes[k] = node
                if node >= 0:
                    moved[name] = graph.node_position(np.array([node]))[0]
        if moved:
            log.info("side %d: an obstacle covers its %s; filming from the nearest free cell", s.id, "/".join(moved))
            out[k] = dataclasses.replace(s, **moved)
    return out, starts, ends
