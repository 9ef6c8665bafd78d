"""The route image: the map, its shelves, the numbered sides in route order and the connecting paths."""

from __future__ import annotations

from collections.abc import Sequence

import cv2
import numpy as np

from ..maps import OccupancyGrid
from ..routing.route import Route
from ..shelves.records import Shelf
from .canvas import Canvas, Colour, Image, choose_scale
from .shelves import SHELF_BGR, WALL_SHELF_BGR

SEGMENT_BGR: Colour = (40, 160, 40)
CONNECT_BGR: Colour = (200, 90, 200)
START_BGR: Colour = (0, 0, 220)


def render_route(grid: OccupancyGrid, shelves: Sequence[Shelf], route: Route, *, scale: int | None = None) -> Image:
    """Draw a planned route over the map.

    Shelf sides are green arrows numbered in driving order (numbers that would overprint move aside on a
    leader line), connecting stretches magenta, the start a red disc, the legend beside the map; the title
    gives the length, how it compares with the greedy baseline and whether it is proven optimal.

    Returns
    -------
    numpy.ndarray
        ``(H, W, 3) uint8`` BGR image.
    """
    canvas = Canvas(grid, scale or choose_scale(grid))
    for s in shelves:
        canvas.polygon(s.polygon, WALL_SHELF_BGR if s.against_wall else SHELF_BGR, fill_alpha=0.25, thickness=1)
    thick = max(2, canvas.scale // 2)
    canvas.polyline(route.path, CONNECT_BGR, thickness=max(1, thick - 1))
    for seg in route.segments:
        canvas.arrow(seg.start, seg.end, SEGMENT_BGR, thickness=thick)
    canvas.labels(
        [(0.5 * (seg.start + seg.end), str(n), SEGMENT_BGR) for n, seg in enumerate(route.segments, start=1)],
        scale=0.7,
    )
    centre = canvas.px(np.array([route.start.x, route.start.y]))[0]
    cv2.circle(canvas.image, (int(centre[0]), int(centre[1])), 4 * thick, START_BGR, -1, cv2.LINE_AA)
    proof = (
        "proven optimal"
        if route.optimal
        else (f"bound {route.lower_bound_m:.1f} m" if route.lower_bound_m is not None else "no bound")
    )
    canvas.legend(
        [
            (f"{len(route.segments)} shelf sides, numbered in driving order", SEGMENT_BGR),
            ("connecting drive", CONNECT_BGR),
            ("start / dock", START_BGR),
        ],
        corner="outside",
    )
    canvas.title(
        f"{grid.name}: route {route.cost_m:.1f} m ({proof}, {route.solver}); greedy {route.greedy_cost_m:.1f} m"
        f" (-{route.improvement_over_greedy_pct:.1f} %)"
    )
    return canvas.image
