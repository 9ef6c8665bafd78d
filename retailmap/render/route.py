"""The route image: the map, its shelves, the numbered sides in route order and the connecting paths."""

from __future__ import annotations

from collections.abc import Sequence

import cv2
import numpy as np

from ..maps import OccupancyGrid
from ..routing.route import Route
from ..shelves.records import Shelf
from .canvas import FONT, Canvas, Colour, Image, choose_scale
from .shelves import SHELF_BGR, WALL_SHELF_BGR

SEGMENT_BGR: Colour = (40, 160, 40)
CONNECT_BGR: Colour = (200, 90, 200)
START_BGR: Colour = (0, 0, 220)


def _side_labels(canvas: Canvas, shelves: Sequence[Shelf], route: Route, thick: int) -> None:
    """Number the sides in driving order.

    A long arrow carries its number on its middle; a short one (an end face, the ends of twin gondolas edge to
    edge) has it beside the arrow, away from its shelf, and no number may cover the arrow.
    """
    scale = 0.7
    font = canvas.text_scale * scale
    (tw, th), base = cv2.getTextSize("00", FONT, font, max(1, round(2 * font)))
    m_per_px = canvas.grid.resolution / canvas.scale
    centre = {s.id: np.asarray(s.polygon, dtype=np.float64).mean(axis=0) for s in shelves}
    items, prefer, clear = [], [], []
    for n, seg in enumerate(route.segments, start=1):
        mid = 0.5 * (seg.start + seg.end)
        a, b = canvas.px(seg.start)[0].astype(float), canvas.px(seg.end)[0].astype(float)
        length_px = float(np.hypot(*(b - a)))
        out: tuple[float, float] | None = None
        at = mid
        c = centre.get(seg.shelf_id)
        if c is not None and seg.length > 0:
            d = (seg.end - seg.start) / seg.length
            normal = np.array([-d[1], d[0]])
            normal = normal if float(normal @ (mid - c)) >= 0 else -normal  # away from the shelf, map frame
            step = canvas.px(mid + 10 * m_per_px * normal)[0] - canvas.px(mid)[0]
            out = (float(step[0]), float(step[1]))
            if length_px < 2 * tw + 4 * thick:  # short: the number beside the arrow, which stays visible
                at = mid + (0.5 * (th + base) + 2 * thick + 4) * m_per_px * normal
                pad = thick + 2
                x0, y0 = np.minimum(a, b) - pad
                x1, y1 = np.maximum(a, b) + pad + 1
                clear.append((int(x0), int(y0), int(x1), int(y1)))
        items.append((at, str(n), SEGMENT_BGR))
        prefer.append(out)
    canvas.labels(items, scale=scale, prefer=prefer, taken=clear)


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
    _side_labels(canvas, shelves, route, thick)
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
