"""Drawing a store plan with its truth: the records, seeded round dimensions, rasterizing, turning.

The plan families of :mod:`retailmap.sim.plans` draw footprints in map metres with these; a plan is painted as
a drawn planimetry (filled solids) or as a SLAM map shows it (every solid an occupied outline around unknown).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
import shapely
from shapely.affinity import rotate, translate
from shapely.geometry import Polygon

from ..geometry import GridFrame, Pose2D
from ..maps import FREE, OCCUPIED, UNKNOWN, OccupancyGrid
from ..shelves.masks import rasterize_polygons


@dataclass(frozen=True, slots=True)
class PlanObject:
    """One object drawn on a plan.

    Attributes
    ----------
    name
        What it is (``"gondola 3"``, ``"checkout 2"``, ``"wall run top"``...).
    kind
        ``"shelf"``, ``"wall_shelf"`` or ``"fixture"``.
    polygon
        Its footprint in map metres (for a wall run: the shelving in front of the wall only).
    """

    name: str
    kind: str
    polygon: Polygon


@dataclass(frozen=True, slots=True, eq=False)
class StorePlan:
    """A rasterized plan and its truth.

    Attributes
    ----------
    grid
        The occupancy grid (origin at ``(0, 0)``, no rotation).
    objects
        Every shelving unit and fixture, with its kind.
    walls
        The wall polygons (not objects: nothing to film).
    family, seed
        How it was made.
    """

    grid: OccupancyGrid
    objects: tuple[PlanObject, ...]
    walls: tuple[Polygon, ...]
    family: str
    seed: int

    @property
    def shelving(self) -> tuple[PlanObject, ...]:
        """The objects that are shelving (``shelf`` and ``wall_shelf``)."""
        return tuple(o for o in self.objects if o.kind != "fixture")


def uniform_round(rng: np.random.Generator, a: float, b: float, step: float = 0.05) -> float:
    """A uniform draw in ``[a, b]`` rounded to ``step`` (drawn plans use round dimensions)."""
    return round(float(rng.uniform(a, b)) / step) * step


def rasterize_plan(
    size: tuple[float, float],
    polys: list[Polygon],
    outside: int,
    inside: Polygon | None,
    res: float,
    name: str,
    outline: bool = False,
) -> OccupancyGrid:
    """Paint a plan into an occupancy grid with its origin at ``(0, 0)``.

    Parameters
    ----------
    size
        ``(width, height)`` of the grid in metres.
    polys
        The solids (walls, shelving, fixtures; multi-polygons allowed), painted occupied.
    outside
        The value of the cells not inside ``inside`` (``FREE`` or ``UNKNOWN``).
    inside
        The store's floor painted free before the solids (``None``: ``outside`` everywhere).
    res, name
        Cell size in metres; the grid's name.
    outline
        Paint it as a SLAM map shows it: of every solid only the cells on its border stay occupied, its inside
        unknown.

    Returns
    -------
    OccupancyGrid
        The painted grid.
    """
    w, h = size
    frame = GridFrame(res, Pose2D(0.0, 0.0, 0.0), round(h / res), round(w / res))
    data = np.full((frame.height, frame.width), outside, dtype=np.int8)
    if inside is not None:
        data[rasterize_polygons([np.asarray(inside.exterior.coords)[:-1]], frame)] = FREE
    rings = []
    for p in polys:
        for g in getattr(p, "geoms", [p]):
            rings.append(np.asarray(g.exterior.coords)[:-1])
    solid = rasterize_polygons(rings, frame)
    data[solid] = OCCUPIED
    if outline:
        inner = cv2.erode(
            solid.astype(np.uint8), np.ones((3, 3), np.uint8), borderType=cv2.BORDER_CONSTANT, borderValue=0
        )
        data[inner > 0] = UNKNOWN
    return OccupancyGrid(data, frame, name=name)


def turn_plan(
    size: tuple[float, float], objects: list[PlanObject], others: list[Polygon], degrees: float
) -> tuple[tuple[float, float], list[PlanObject], list[Polygon]]:
    """Rotate a plan's geometry by ``degrees`` about its centre and shift it into a grid 1 m larger all round.

    Parameters
    ----------
    size
        ``(width, height)`` of the plan in metres.
    objects, others
        The truth objects and the other polygons (walls, the floor), turned alike.
    degrees
        Counter-clockwise; 0 returns the inputs unchanged.

    Returns
    -------
    tuple
        The new ``size``, the turned objects and the turned other polygons.
    """
    if degrees == 0:
        return size, objects, others
    centre = (size[0] / 2, size[1] / 2)
    polys = [rotate(o.polygon, degrees, origin=centre) for o in objects]
    rest = [rotate(p, degrees, origin=centre) for p in others]
    x0, y0, x1, y1 = shapely.unary_union([*polys, *rest]).bounds
    dx, dy = 1.0 - x0, 1.0 - y0
    polys = [translate(p, dx, dy) for p in polys]
    rest = [translate(p, dx, dy) for p in rest]
    turned = [PlanObject(o.name, o.kind, p) for o, p in zip(objects, polys, strict=True)]
    return (x1 - x0 + 2.0, y1 - y0 + 2.0), turned, rest
