"""The store page's department map as SVG: one stroke per department span, hoverable and clickable.

The map itself is a background PNG (the occupancy grid at ``scale`` pixels per cell, drawn by
:class:`retailmap.render.canvas.Canvas`); spans are drawn on top in the same pixel coordinates, converted from
map metres by :meth:`retailmap.geometry.GridFrame.world_to_pixel`, so a rotated map lines up too. Each span
carries ``data-`` attributes (department, metres, side, interval) that the page's script reads on hover and click,
and a ``<title>`` so the browser's own tooltip works without script.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from html import escape
from typing import Any

import numpy as np

from ..maps import OccupancyGrid

#: Colour of a side stretch with no department (filmed, nothing recognized) and of one never filmed.
NO_DEPARTMENT = "#9e9e9e"
NOT_FILMED = "#ffffff"


def _fmt(v: float) -> str:
    return f"{v:.1f}"


def department_map_svg(
    grid: OccupancyGrid,
    departments: Mapping[str, Any],
    colours: Mapping[str, str],
    background_href: str,
    *,
    scale: int = 4,
    not_filmed: Sequence[Mapping[str, Any]] = (),
) -> str:
    """SVG markup of a ``departments.json`` document drawn over the map.

    Parameters
    ----------
    grid
        The store map (for the pixel placement).
    departments
        A ``departments.json`` document: ``sides`` with ``face_start``, ``face_end`` and ``departments`` spans.
    colours
        ``department_id -> "#rrggbb"``.
    background_href
        URL of the map PNG drawn at ``scale`` pixels per cell.
    not_filmed
        ``[{"side_id", "start_m", "end_m"}]`` stretches drawn as "not filmed" (dashed outline).

    Returns
    -------
    str
        An ``<svg>`` element whose ``viewBox`` is the image's pixel size.
    """
    h, w = grid.data.shape[0] * scale, grid.data.shape[1] * scale
    stroke = max(3.0, 0.25 / grid.resolution * scale)  # a 25 cm band, at least 3 px
    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {w} {h}" class="deptmap" role="img" '
        f'aria-label="department map">',
        f'<image href="{escape(background_href)}" x="0" y="0" width="{w}" height="{h}"/>',
    ]

    def px(point: Sequence[float]) -> tuple[float, float]:
        xy = grid.frame.world_to_pixel(np.asarray([point], dtype=np.float64), scale)[0]
        return float(xy[0]), float(xy[1])

    for side in departments.get("sides", []):
        a = np.asarray(side["face_start"], dtype=np.float64)
        b = np.asarray(side["face_end"], dtype=np.float64)
        length = float(np.linalg.norm(b - a)) or 1e-9
        u = (b - a) / length

        def seg(s0: float, s1: float, a: Any = a, u: Any = u) -> tuple[tuple[float, float], tuple[float, float]]:
            return px(a + u * s0), px(a + u * s1)

        (x0, y0), (x1, y1) = seg(0.0, length)
        parts.append(
            f'<line class="side" x1="{_fmt(x0)}" y1="{_fmt(y0)}" x2="{_fmt(x1)}" y2="{_fmt(y1)}" '
            f'stroke="{NO_DEPARTMENT}" stroke-width="{_fmt(stroke / 2)}"/>'
        )
        for span in side.get("departments", []):
            dep = str(span["department_id"])
            name = str(span.get("department_name", dep))
            (x0, y0), (x1, y1) = seg(float(span["start_m"]), float(span["end_m"]))
            metres = float(span["length_m"])
            parts.append(
                f'<line class="span" x1="{_fmt(x0)}" y1="{_fmt(y0)}" x2="{_fmt(x1)}" y2="{_fmt(y1)}" '
                f'stroke="{escape(colours.get(dep, NO_DEPARTMENT))}" stroke-width="{_fmt(stroke)}" '
                f'data-department="{escape(dep)}" data-name="{escape(name)}" data-metres="{metres:.2f}" '
                f'data-side="{int(side["side_id"])}" data-start="{float(span["start_m"]):.2f}" '
                f'data-end="{float(span["end_m"]):.2f}" tabindex="0">'
                f"<title>{escape(name)}: {metres:.2f} m (side {int(side['side_id'])})</title></line>"
            )
    for gap in not_filmed:
        side = next((s for s in departments.get("sides", []) if s["side_id"] == gap["side_id"]), None)
        if side is None:
            continue
        a = np.asarray(side["face_start"], dtype=np.float64)
        b = np.asarray(side["face_end"], dtype=np.float64)
        u = (b - a) / (float(np.linalg.norm(b - a)) or 1e-9)
        (x0, y0), (x1, y1) = px(a + u * float(gap["start_m"])), px(a + u * float(gap["end_m"]))
        parts.append(
            f'<line class="not-filmed" x1="{_fmt(x0)}" y1="{_fmt(y0)}" x2="{_fmt(x1)}" y2="{_fmt(y1)}" '
            f'stroke="{NOT_FILMED}" stroke-dasharray="4 3" stroke-width="{_fmt(stroke)}">'
            f"<title>not filmed (side {int(side['side_id'])})</title></line>"
        )
    parts.append("</svg>")
    return "\n".join(parts)
