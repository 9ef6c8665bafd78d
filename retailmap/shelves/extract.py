"""Shelf extraction: an occupancy grid -> shelf polygons in map metres, and what was dropped and why.

Both map families of docs/design.md section 3 go through one pipeline:

1. occupied mask, small gaps closed (broken SLAM outlines), collinear dashes joined (rack legs);
2. unknown cells that do not reach the image border filled (the inside of a SLAM shelf outline);
3. connected components; a component touching the image border or the unknown outside the building, or
   enclosing free floor, is the outer wall;
4. the outer wall is opened with a disk thicker than a wall: what survives is perimeter shelving
   (``against_wall=True``), the rest is wall; other components are split at thin necks (touching racks);
   the wall is thicker than the store's wall thickness (estimated from the map) by a clear margin;
5. joined gondolas (T, L, comb, twins, a gondola joined to wall shelving) are cut into rectangular units (a SLAM
   outline, ragged, only into twins back to back or where too deep for one shelf);
6. each blob becomes its minimum-area rectangle, or its simplified contour when the rectangle fits badly;
7. size filter (chair legs and pillars are too small, unmapped rooms too deep); the rest is classified as
   ``shelf``, ``wall_shelf`` or ``fixture`` by shape and size (:mod:`.classify`); free edges are probed
   against the store floor (free space inside the outer wall's hull).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import cv2
import numpy as np
from shapely.geometry import Polygon

from ..errors import NoShelvesError
from ..geometry import FloatArray
from ..maps import OccupancyGrid
from .blobs import segment
from .classify import Candidate, classify
from .dashes import join_dashes
from .masks import Mask, cells, close_gaps, fill_enclosed
from .params import ShelfParams
from .polygons import BlobShape, fit_polygon, free_edges
from .records import Shelf
from .walls import store_floor

log = logging.getLogger(__name__)


@dataclass(frozen=True, slots=True, eq=False)
class DroppedBlob:
    """An obstacle blob that did not become a shelf.

    Attributes
    ----------
    centroid
        ``(2,)`` map metres, the mean of the blob's cell centres.
    area_m2, length_m, depth_m
        Blob area and the long and short side of its minimum-area rectangle.
    from_wall
        Whether the blob was a thick part of the outer wall.
    reason
        Why it was dropped, one line (e.g. ``"too small: 0.04 m2 < 0.25 m2"``).
    """

    centroid: FloatArray
    area_m2: float
    length_m: float
    depth_m: float
    from_wall: bool
    reason: str


@dataclass(frozen=True, slots=True, eq=False)
class ShelfExtraction:
    """The result of :func:`extract_shelves`.

    Attributes
    ----------
    shelves
        Shelves to film (``shelf`` and ``wall_shelf``; fixtures too if ``route_fixtures``) with ids
        ``0 .. n-1``, ordered top to bottom, then left to right (by centroid).
    fixtures
        Blobs classified ``fixture`` and not routed, ids from ``n`` on, in the same order.
    dropped
        Blobs that were not shelves, with reasons.
    obstacles
        ``(H, W)`` bool: occupied cells after gap closing, dash joining and filling enclosed unknown.
    wall
        ``(H, W)`` bool: the outer wall without the perimeter shelving cut from it.
    dash_joins
        Number of gaps bridged between collinear dashes.
    wall_thickness_m
        The wall thickness used for wall shelving (given or estimated).
    candidates
        What classification saw of each blob of :attr:`layer`, in the same order (size, fill, solidity, SLAM
        outline or not): the cues its ``reason`` was decided on.
    """

    shelves: tuple[Shelf, ...]
    dropped: tuple[DroppedBlob, ...] = ()
    obstacles: Mask = field(default_factory=lambda: np.zeros((0, 0), dtype=bool))
    wall: Mask = field(default_factory=lambda: np.zeros((0, 0), dtype=bool))
    dash_joins: int = 0
    fixtures: tuple[Shelf, ...] = ()
    wall_thickness_m: float = 0.0
    candidates: tuple[Candidate, ...] = ()

    @property
    def layer(self) -> tuple[Shelf, ...]:
        """Shelves and fixtures: the whole shelf layer."""
        return self.shelves + self.fixtures


def _judge(shape: BlobShape, area_m2: float, p: ShelfParams) -> str | None:
    """Why a blob is not a shelf, or ``None`` if it is one."""
    if shape.length_m < p.min_length_m:
        return f"too short: {shape.length_m:.2f} m < {p.min_length_m} m"
    if area_m2 < p.min_area_m2:
        return f"too small: {area_m2:.2f} m2 < {p.min_area_m2} m2"
    if shape.depth_m > p.max_depth_m:
        return f"too deep: {shape.depth_m:.2f} m > {p.max_depth_m} m"
    return None


def extract_shelves(grid: OccupancyGrid, params: ShelfParams | None = None) -> ShelfExtraction:
    """Extract the shelves of a store map.

    Parameters
    ----------
    grid
        The store map (drawn plan or SLAM map, possibly rotated a little).
    params
        Thresholds in metres; defaults suit stores in general.

    Returns
    -------
    ShelfExtraction
        Shelves (ids from 0, CCW polygons in map metres, free edges flagged), dropped blobs with reasons, and
        the processed obstacle and wall masks.

    Raises
    ------
    NoShelvesError
        If no blob passes as a shelf.

    Notes
    -----
    Perimeter shelving is whatever of the outer wall a disk of diameter ``max(wall_shelf_ratio * t,
    t + wall_shelf_extra_m)`` plus one cell fits into (morphological opening), ``t`` the wall thickness: walls
    are thinner than shelving units. Its polygon includes the stretch of wall behind it; its wall-facing edge
    looks onto the wall or beyond it, not onto the store floor, and is not filmed.
    """
    p = params or ShelfParams()
    frame, res = grid.frame, grid.resolution
    occ0 = close_gaps(grid.occupied, cells(p.close_gap_m, frame))
    occ, joins = join_dashes(occ0, frame, p)
    bridged = occ & ~occ0
    filled, exterior = fill_enclosed(occ, grid.unknown, grid.free, cells(p.close_gap_m, frame), p.speck_max_m2 / res**2)
    candidates, wall, t_wall = segment(filled, occ, exterior, grid, p)
    probe_free = store_floor(grid.free & ~filled, wall)
    unknown = grid.unknown
    kept: list[tuple[BlobShape, Candidate]] = []
    dropped: list[DroppedBlob] = []
    for xs, ys, from_wall in candidates:
        shape = fit_polygon(xs, ys, frame, p)
        area = len(xs) * res * res
        why = _judge(shape, area, p)
        if why is None:
            outlined = bool(unknown[ys, xs].mean() >= 0.3)
            kept.append((shape, _candidate(shape, from_wall, bool(bridged[ys, xs].any()), outlined)))
        else:
            centre = frame.cell_to_world([ys.mean()], [xs.mean()])[0]
            dropped.append(DroppedBlob(centre, area, shape.length_m, shape.depth_m, from_wall, why))
    kinds = classify([c for _, c in kept], p)
    order = sorted(
        range(len(kept)),
        key=lambda i: (-float(kept[i][0].polygon[:, 1].mean()), float(kept[i][0].polygon[:, 0].mean())),
    )
    routed = [i for i in order if kinds[i][0] != "fixture" or p.route_fixtures]
    fixed = [i for i in order if kinds[i][0] == "fixture" and not p.route_fixtures]
    layer = []
    for new_id, i in enumerate(routed + fixed):
        shape, kind = kept[i][0], kinds[i]
        edges = free_edges(shape.polygon, probe_free, frame, p)
        if kind[0] == "wall_shelf" and _both_long_sides_free(shape.polygon, edges):
            kind = ("shelf", f"gondola joined to the wall at its end ({kind[1]})")
        layer.append(Shelf(new_id, shape.polygon, kind[0] == "wall_shelf", edges, kind[0], kind[1]))
    shelves, fixtures = tuple(layer[: len(routed)]), tuple(layer[len(routed) :])
    log.info(
        "%s: %d shelves (%d against walls), %d fixtures, %d blobs dropped; wall %.2f m",
        grid.name,
        len(shelves),
        sum(s.against_wall for s in shelves),
        len(fixtures),
        len(dropped),
        t_wall,
    )
    if not shelves:
        raise NoShelvesError(
            f"{grid.name}: no shelves found ({len(fixtures)} fixtures, {len(dropped)} obstacle blobs too small)"
        )
    seen = tuple(kept[i][1] for i in routed + fixed)
    return ShelfExtraction(shelves, tuple(dropped), filled, wall, joins, fixtures, t_wall, seen)


def _both_long_sides_free(polygon: np.ndarray, edges: tuple[bool, ...]) -> bool:
    """Whether a rectangle's two long edges both look onto the store floor (a gondola, not wall shelving)."""
    if len(polygon) != 4:
        return False
    lengths = np.hypot(*(np.roll(polygon, -1, axis=0) - polygon).T)
    long = [i for i in range(4) if lengths[i] >= lengths[(i + 1) % 4]]
    return all(edges[i] for i in long[:2]) and len(long) >= 2


def _candidate(shape: BlobShape, from_wall: bool, dashed: bool, outlined: bool) -> Candidate:
    """What classification needs of a fitted blob: its rectangle's centre, long axis and size."""
    rect = cv2.minAreaRect(shape.polygon.astype(np.float32))
    box = cv2.boxPoints(rect).astype(np.float64)
    e1, e2 = box[1] - box[0], box[2] - box[1]
    e = e1 if np.hypot(*e1) >= np.hypot(*e2) else e2
    axis = e / max(float(np.hypot(*e)), 1e-12)
    cx, cy = rect[0]
    solidity = 1.0
    if shape.kind == "contour":
        poly = Polygon(shape.polygon).buffer(0)
        hull = poly.convex_hull.area
        solidity = float(poly.area / hull) if hull > 0 else 1.0
    return Candidate(
        np.array([cx, cy]),
        axis,
        shape.length_m,
        shape.depth_m,
        shape.fill,
        from_wall,
        dashed,
        bool(outlined),
        solidity,
    )
