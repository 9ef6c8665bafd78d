"""Shelf extraction: an occupancy grid -> shelf polygons in map metres, and what was dropped and why.

Both map families of docs/design.md section 3 go through one pipeline:

1. occupied mask, small gaps closed (broken SLAM outlines), collinear dashes joined (rack legs);
2. unknown cells that do not reach the image border filled (the inside of a SLAM shelf outline);
3. connected components; a component touching the image border or the unknown outside the building, or
   enclosing free floor, is the outer wall;
4. the outer wall is opened with a disk thicker than a wall: what survives is perimeter shelving
   (``against_wall=True``), the rest is wall; other components are split at thin necks (touching racks);
5. each blob becomes its minimum-area rectangle, or its simplified contour when the rectangle fits badly;
6. size filter (chair legs and pillars are too small, unmapped rooms too deep); free edges probed.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np

from ..errors import NoShelvesError
from ..geometry import FloatArray
from ..maps import OccupancyGrid
from .blobs import segment
from .dashes import join_dashes
from .masks import Mask, cells, close_gaps, fill_enclosed
from .params import ShelfParams
from .polygons import BlobShape, fit_polygon, free_edges
from .records import Shelf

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
        Shelves with ids ``0 .. n-1``, ordered top to bottom, then left to right (by centroid).
    dropped
        Blobs that were not shelves, with reasons.
    obstacles
        ``(H, W)`` bool: occupied cells after gap closing, dash joining and filling enclosed unknown.
    wall
        ``(H, W)`` bool: the outer wall without the perimeter shelving cut from it.
    dash_joins
        Number of gaps bridged between collinear dashes.
    """

    shelves: tuple[Shelf, ...]
    dropped: tuple[DroppedBlob, ...] = ()
    obstacles: Mask = field(default_factory=lambda: np.zeros((0, 0), dtype=bool))
    wall: Mask = field(default_factory=lambda: np.zeros((0, 0), dtype=bool))
    dash_joins: int = 0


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
    Perimeter shelving is whatever of the outer wall a disk of diameter ``wall_max_thickness_m`` plus one cell
    fits into (morphological opening): walls are thinner than shelving units. Its polygon includes the stretch
    of wall behind it, and its wall-facing edges are not free.
    """
    p = params or ShelfParams()
    frame, res = grid.frame, grid.resolution
    occ = close_gaps(grid.occupied, cells(p.close_gap_m, frame))
    occ, joins = join_dashes(occ, frame, p)
    filled, exterior = fill_enclosed(occ, grid.unknown, grid.free, cells(p.close_gap_m, frame), p.speck_max_m2 / res**2)
    candidates, wall = segment(filled, occ, exterior, grid, p)
    probe_free = grid.free & ~filled
    kept: list[tuple[BlobShape, bool]] = []
    dropped: list[DroppedBlob] = []
    for xs, ys, from_wall in candidates:
        shape = fit_polygon(xs, ys, frame, p)
        area = len(xs) * res * res
        why = _judge(shape, area, p)
        if why is None:
            kept.append((shape, from_wall))
        else:
            centre = frame.cell_to_world([ys.mean()], [xs.mean()])[0]
            dropped.append(DroppedBlob(centre, area, shape.length_m, shape.depth_m, from_wall, why))
    kept.sort(key=lambda t: (-float(t[0].polygon[:, 1].mean()), float(t[0].polygon[:, 0].mean())))
    shelves = tuple(
        Shelf(i, shape.polygon, from_wall, free_edges(shape.polygon, probe_free, frame, p))
        for i, (shape, from_wall) in enumerate(kept)
    )
    log.info(
        "%s: %d shelves (%d against walls), %d blobs dropped",
        grid.name,
        len(shelves),
        sum(s.against_wall for s in shelves),
        len(dropped),
    )
    if not shelves:
        raise NoShelvesError(f"{grid.name}: no shelves found ({len(dropped)} obstacle blobs, none shelf-sized)")
    return ShelfExtraction(shelves, tuple(dropped), filled, wall, joins)
