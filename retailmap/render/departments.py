"""Department-labelled map images: the department map and the virtual map (docs/design.md section 9).

Both draw the store map with its shelves and, along every filmed shelf face, a band just in front of the face
(on the aisle side) so the colours never hide the shelf outline.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TypeAlias

import cv2
import numpy as np

from ..catalog import Catalog
from ..geometry import FloatArray
from ..mapping.departments import department_totals
from ..mapping.projection import face_normal
from ..mapping.records import DepartmentSpan, SoftObject
from ..maps import OccupancyGrid
from ..shelves.records import Shelf, ShelfSide
from .canvas import Canvas, Image, choose_scale

SHELF_FILL = (200, 200, 200)
UNLABELLED = (150, 150, 150)
#: Stretches no usable frame saw: dark, hatched, with their own legend entry (never a department, never blank).
NOT_FILMED = (60, 60, 60)

#: ``side id -> ((start_m, end_m), ...)`` stretches along each face not filmed.
Stretches: TypeAlias = Mapping[int, Sequence[tuple[float, float]]]


def _band(side: ShelfSide, s0: float, s1: float, near_m: float, far_m: float) -> FloatArray:
    """Quad ``(4, 2)`` in front of the face from ``s0`` to ``s1`` metres along it, ``near_m``..``far_m`` out."""
    u = (side.face_end - side.face_start) / max(side.face_length, 1e-12)
    n = face_normal(side)
    a, b = side.face_start + u * s0, side.face_start + u * s1
    return np.array([a + n * near_m, b + n * near_m, b + n * far_m, a + n * far_m])


def _not_filmed(canvas: Canvas, sides: Sequence[ShelfSide], stretches: Stretches, near: float, far: float) -> float:
    """Draw the unfilmed stretches hatched; return their total length (m)."""
    by_id = {s.id: s for s in sides}
    total = 0.0
    for side_id, parts in stretches.items():
        side = by_id.get(side_id)
        if side is None:
            continue
        for s0, s1 in parts:
            s0, s1 = max(s0, 0.0), min(s1, side.face_length)
            if s1 <= s0:
                continue
            total += s1 - s0
            quad = _band(side, s0, s1, near, far)
            canvas.polygon(quad, (255, 255, 255), fill_alpha=1.0, thickness=0)
            step = 0.15
            for k in range(int((s1 - s0) / step) + 1):
                a = min(s0 + k * step, s1)
                b = min(a + step, s1)
                line = _band(side, a, b, near, far)
                cv2.line(canvas.image, tuple(canvas.px(line[0:1])[0]), tuple(canvas.px(line[2:3])[0]), NOT_FILMED, 1)
            cv2.polylines(canvas.image, [canvas.px(quad).reshape(-1, 1, 2)], True, NOT_FILMED, 1, cv2.LINE_AA)
    return total


def _base(grid: OccupancyGrid, shelves: Sequence[Shelf], scale: int | None) -> Canvas:
    canvas = Canvas(grid, scale or choose_scale(grid))
    for s in shelves:
        canvas.polygon(s.polygon, SHELF_FILL, fill_alpha=0.6, thickness=1)
    return canvas


def render_department_map(
    grid: OccupancyGrid,
    shelves: Sequence[Shelf],
    sides: Sequence[ShelfSide],
    spans: Sequence[DepartmentSpan],
    catalog: Catalog,
    *,
    not_filmed: Stretches | None = None,
    title: str | None = None,
    scale: int | None = None,
) -> Image:
    """Draw every shelf side coloured by department, with a legend of department names and total lengths.

    Filmed sides without a department (no products recognized) are drawn grey; ``not_filmed`` stretches (no
    usable frame saw them) are drawn hatched with their own legend entry.

    Returns
    -------
    numpy.ndarray
        ``(H, W, 3) uint8`` BGR image.
    """
    canvas = _base(grid, shelves, scale)
    band = 0.22
    labelled = {s.side_id for s in spans}
    for side in sides:
        if side.id not in labelled:
            canvas.polygon(_band(side, 0.0, side.face_length, 0.02, band), UNLABELLED, fill_alpha=0.5, thickness=0)
    colours = {d.id: d.bgr for d in catalog.departments}
    by_id = {s.id: s for s in sides}
    for sp in spans:
        spanned = by_id.get(sp.side_id)
        if spanned is None:
            continue
        quad = _band(spanned, max(sp.start_m, 0.0), min(sp.end_m, spanned.face_length), 0.02, band)
        canvas.polygon(quad, colours.get(sp.department_id, UNLABELLED), fill_alpha=1.0, thickness=0)
        cv2.polylines(canvas.image, [canvas.px(quad).reshape(-1, 1, 2)], True, (255, 255, 255), 1, cv2.LINE_AA)
    gaps = _not_filmed(canvas, sides, not_filmed, 0.02, band) if not_filmed else 0.0
    totals = department_totals(spans)
    entries = [(f"{d.name}: {totals.get(d.id, 0.0):.2f} m", d.bgr) for d in catalog.departments if d.id in totals]
    unseen = {k for k, v in (not_filmed or {}).items() if v}
    if any(s.id not in labelled and s.id not in unseen for s in sides):
        entries.append(("filmed, no department found", UNLABELLED))
    if gaps > 0:
        entries.append((f"not filmed: {gaps:.2f} m", NOT_FILMED))
    if entries:
        canvas.legend(entries[:40], corner="outside")
    canvas.title(title or f"{grid.name}: departments along {len(labelled)} shelf sides")
    return canvas.image


def render_virtual_map(
    grid: OccupancyGrid,
    shelves: Sequence[Shelf],
    sides: Sequence[ShelfSide],
    objects: Sequence[SoftObject],
    catalog: Catalog,
    object_department: Mapping[int, str],
    *,
    not_filmed: Stretches | None = None,
    title: str | None = None,
    scale: int | None = None,
) -> Image:
    """Draw the virtual map: each object as a box of its catalog width in front of its shelf face.

    Bottom-level objects sit nearest the face, upper levels further out; colour is the object's department
    (``object_department``: object id -> department id) and strength its confidence (faded when unsure).
    ``not_filmed`` stretches are drawn hatched with their own legend entry.
    """
    canvas = _base(grid, shelves, scale)
    gaps = _not_filmed(canvas, sides, not_filmed, 0.02, 0.3) if not_filmed else 0.0
    colours = {d.id: np.array(d.bgr, dtype=np.float64) for d in catalog.departments}
    by_id = {s.id: s for s in sides}
    depth = 0.12
    for o in objects:
        on = by_id.get(o.side_id)
        if on is None:
            continue
        lv = max(o.level, 0)
        quad = _band(on, o.start_m, o.end_m, 0.02 + lv * (depth + 0.02), 0.02 + lv * (depth + 0.02) + depth)
        base = colours.get(object_department.get(o.id, ""), np.array(UNLABELLED, dtype=np.float64))
        # fade toward white as confidence drops: a person sees at once which objects are sure
        a = 0.25 + 0.75 * float(np.clip(o.confidence, 0.0, 1.0))
        c = tuple(int(v) for v in a * base + (1 - a) * 255.0)
        canvas.polygon(quad, (c[0], c[1], c[2]), fill_alpha=1.0, thickness=0)
        cv2.polylines(canvas.image, [canvas.px(quad).reshape(-1, 1, 2)], True, (90, 90, 90), 1, cv2.LINE_AA)
    used = set(object_department.values())
    entries = [(d.name, d.bgr) for d in catalog.departments if d.id in used]
    if gaps > 0:
        entries.append((f"not filmed: {gaps:.2f} m", NOT_FILMED))
    entries.append(("pale = unsure", (235, 235, 235)))
    entries.append(("inner row = bottom shelf", (255, 255, 255)))
    canvas.legend(entries[:40], corner="outside")
    canvas.title(title or f"{grid.name}: virtual map, {len(objects)} objects")
    return canvas.image
