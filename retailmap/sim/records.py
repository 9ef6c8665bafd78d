"""The records of a generated store: units, their faces, departments, products, glass and the movable box.

Geometry (docs/design.md section 2): map metres, x right, y up; heights ``z`` in metres above the floor.

A **face** is one side of a shelving unit as the robot films it. Its segment ``face_start -> face_end`` is the
unit's polygon edge in driving order: a robot with a right-facing camera circles each unit clockwise, so the
unit is on the right of ``face_start -> face_end`` and the inward normal is that direction turned -90 deg.
Positions *along* a face are metres from ``face_start``. A shopper (or camera) facing the shelf sees
``face_start`` on the **right** and ``face_end`` on the left, so a product's image, column 0 at its left edge,
spans along-face positions from ``end_m`` (image left) to ``start_m`` (image right): see
:meth:`Face.texture_quad`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..geometry import FloatArray
from ..maps import OccupancyGrid
from ..shelves.records import Shelf
from .catalog_gen import SimCatalog
from .params import StoreParams


@dataclass(frozen=True, slots=True, eq=False)
class ShelfUnit:
    """A shelving unit: ``(4, 2)`` corners, counter-clockwise; ``against_wall`` for perimeter shelving.

    ``wall_edge`` is the index of the polygon edge ``polygon[i] -> polygon[i + 1]`` that stands against the wall
    (-1 for free-standing units).
    """

    id: int
    polygon: FloatArray
    against_wall: bool
    wall_edge: int = -1

    def to_shelf(self) -> Shelf:
        """Return the unit as a :class:`retailmap.shelves.Shelf` (free edges = all but the wall edge)."""
        n = len(self.polygon)
        return Shelf(self.id, self.polygon.copy(), self.against_wall, tuple(i != self.wall_edge for i in range(n)))


@dataclass(frozen=True, slots=True)
class DepartmentSpan:
    """A department's stretch of a face, whole sections, metres from ``face_start``."""

    department_id: str
    start_m: float
    end_m: float


@dataclass(frozen=True, slots=True, eq=False)
class Face:
    """One side of a unit, in driving order (see the module notes).

    Attributes
    ----------
    id, unit_id
        Side number (unique in the store) and the unit it belongs to.
    edge
        Index ``i`` of the unit polygon's counter-clockwise edge ``polygon[i] -> polygon[i + 1]``; the face runs
        the other way, ``face_start = polygon[i + 1]``, ``face_end = polygon[i]``.
    face_start, face_end
        ``(2,)`` map metres.
    sections
        ``(S, 2)`` along-face ``[start_m, end_m]`` of the standard sections (may be empty: an end panel).
    departments
        Department spans along the face, in order, covering every section.
    """

    id: int
    unit_id: int
    edge: int
    face_start: FloatArray
    face_end: FloatArray
    sections: FloatArray
    departments: tuple[DepartmentSpan, ...]

    @property
    def length_m(self) -> float:
        """Length of the face."""
        return float(np.hypot(*(self.face_end - self.face_start)))

    @property
    def direction(self) -> FloatArray:
        """``(2,)`` unit vector from ``face_start`` to ``face_end``."""
        d = self.face_end - self.face_start
        return np.asarray(d / max(float(np.hypot(*d)), 1e-12), dtype=np.float64)

    @property
    def normal(self) -> FloatArray:
        """``(2,)`` unit normal pointing into the unit (the camera's viewing direction)."""
        u = self.direction
        return np.array([u[1], -u[0]])

    @property
    def heading(self) -> float:
        """Driving direction along the face (yaw)."""
        u = self.direction
        return math.atan2(float(u[1]), float(u[0]))

    def point(self, along_m: float | FloatArray) -> FloatArray:
        """Map positions ``(2,)`` or ``(N, 2)`` at ``along_m`` metres from ``face_start`` on the face line."""
        a = np.asarray(along_m, dtype=np.float64)
        return np.asarray(self.face_start + a[..., None] * self.direction, dtype=np.float64)

    def texture_quad(self, start_m: float, end_m: float, z_min_m: float, z_max_m: float) -> FloatArray:
        """Return the 3D corners ``(4, 3)`` (x, y, z metres) of a rectangle on the face, in image order.

        Rows are the corners of an upright image pasted on the face as seen from the aisle: top-left,
        top-right, bottom-right, bottom-left. Since the viewer sees ``face_start`` on the right, image left is
        ``end_m`` and image right is ``start_m``.
        """
        left, right = self.point(end_m), self.point(start_m)
        return np.array(
            [[*left, z_max_m], [*right, z_max_m], [*right, z_min_m], [*left, z_min_m]],
            dtype=np.float64,
        )


@dataclass(frozen=True, slots=True)
class Placement:
    """One product facing on a shelf: ``[start_m, end_m]`` along ``side_id``, shelf ``level`` (0 = lowest).

    ``z_min_m`` is the level's bottom (the product stands on the shelf), ``z_max_m`` its top;
    ``position`` the ``(x, y)`` map metres of the front face's centre (on the face line).
    """

    product_id: str
    side_id: int
    start_m: float
    end_m: float
    level: int
    z_min_m: float
    z_max_m: float
    position: tuple[float, float]


@dataclass(frozen=True, slots=True)
class Gap:
    """An empty stretch of a shelf level (out of stock, or section slack), along ``side_id``."""

    side_id: int
    level: int
    start_m: float
    end_m: float


@dataclass(frozen=True, slots=True)
class GlassPane:
    """A glass door in front of ``[start_m, end_m]`` of a face, from ``z_min_m`` to ``z_max_m``."""

    side_id: int
    start_m: float
    end_m: float
    z_min_m: float
    z_max_m: float


@dataclass(frozen=True, slots=True)
class Obstacle:
    """The movable box: square footprint of side ``size_m`` centred at ``center``, turned by ``yaw``."""

    center: tuple[float, float]
    size_m: float
    height_m: float
    yaw: float

    @property
    def footprint(self) -> FloatArray:
        """``(4, 2)`` corners in map metres, counter-clockwise."""
        h = self.size_m / 2
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        local = np.array([[-h, -h], [h, -h], [h, h], [-h, h]])
        return np.asarray(local @ np.array([[c, s], [-s, c]]) + np.array(self.center), dtype=np.float64)


@dataclass(frozen=True, slots=True, eq=False)
class Store:
    """A generated store with complete ground truth.

    Attributes
    ----------
    params
        What it was generated from; ``seed`` the integer seed (``None`` if a generator was passed).
    grid
        The static occupancy map (walls, units; not the movable obstacle).
    catalog
        Departments, products and packaging designs.
    units, faces
        Shelving units and all their faces (``faces[i].id == i``); end panels have no sections.
    placements, gaps
        Every product facing and every empty stretch (longer than a few cm) of every level.
    glass
        Glass doors.
    obstacle
        The movable box, or ``None``.
    """

    params: StoreParams
    seed: int | None
    grid: OccupancyGrid
    catalog: SimCatalog
    units: tuple[ShelfUnit, ...]
    faces: tuple[Face, ...]
    placements: tuple[Placement, ...]
    gaps: tuple[Gap, ...]
    glass: tuple[GlassPane, ...]
    obstacle: Obstacle | None

    def shelves(self) -> tuple[Shelf, ...]:
        """Return the units as :class:`retailmap.shelves.Shelf` records (for routing on the true shelves)."""
        return tuple(u.to_shelf() for u in self.units)

    def face_placements(self, side_id: int) -> tuple[Placement, ...]:
        """Return the placements on one face, ordered by level then along-face start."""
        return tuple(sorted((p for p in self.placements if p.side_id == side_id), key=lambda p: (p.level, p.start_m)))
