"""The store page's department map as SVG: one band per department span, hoverable and clickable.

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

    half_m = 0.5 * stroke / scale * grid.resolution  # the band's half width in metres

    def band(side: Mapping[str, Any], s0: float, s1: float, width: float = 1.0) -> str:
        """``points`` of the quad covering ``s0..s1`` metres along the side's face, centred on the face line."""
        a = np.asarray(side["face_start"], dtype=np.float64)
        b = np.asarray(side["face_end"], dtype=np.float64)
        u = (b - a) / (float(np.linalg.norm(b - a)) or 1e-9)
        n = np.array([-u[1], u[0]]) * half_m * width
        p, q = a + u * s0, a + u * s1
        xy = grid.frame.world_to_pixel(np.array([p - n, q - n, q + n, p + n]), scale)
        return " ".join(f"{x:.1f},{y:.1f}" for x, y in xy)

    sides = {int(s["side_id"]): s for s in departments.get("sides", [])}
    for side in sides.values():
        length = float(np.linalg.norm(np.subtract(side["face_end"], side["face_start"])))
        parts.append(f'<polygon class="side" points="{band(side, 0.0, length, 0.5)}" fill="{NO_DEPARTMENT}"/>')
        for span in side.get("departments", []):
            dep = str(span["department_id"])
            name = str(span.get("department_name", dep))
            metres = float(span["length_m"])
            parts.append(
                f'<polygon class="span" points="{band(side, float(span["start_m"]), float(span["end_m"]))}" '
                f'fill="{escape(colours.get(dep, NO_DEPARTMENT))}" stroke="#000" stroke-opacity="0.35" '
                f'data-department="{escape(dep)}" data-name="{escape(name)}" data-metres="{metres:.2f}" '
                f'data-side="{int(side["side_id"])}" data-start="{float(span["start_m"]):.2f}" '
                f'data-end="{float(span["end_m"]):.2f}" tabindex="0">'
                f"<title>{escape(name)}: {metres:.2f} m (side {int(side['side_id'])})</title></polygon>"
            )
    for gap in not_filmed:
        gap_side = sides.get(int(gap["side_id"]))
        if gap_side is None:
            continue
        parts.append(
            f'<polygon class="not-filmed" points="{band(gap_side, float(gap["start_m"]), float(gap["end_m"]))}" '
            f'fill="{NOT_FILMED}" stroke="#555" stroke-dasharray="4 3">'
            f"<title>not filmed (side {int(gap_side['side_id'])})</title></polygon>"
        )
    parts.append("</svg>")
    return "\n".join(parts)
