"""Score a shelf layer against a plan's truth: shelving found, filming spent on non-shelving, faces unfilmed."""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import LineString, Polygon, box
from shapely.geometry.base import BaseGeometry
from shapely.ops import unary_union

from ..shelves.records import Shelf, ShelfSide
from .plan_drawing import StorePlan


@dataclass(frozen=True, slots=True)
class PlanScore:
    """How well a shelf layer matches a plan's truth.

    Attributes
    ----------
    units, found
        Number of true shelving units, and how many have a routed shelf at IoU >= ``iou_min``.
    missed
        Names of the units not found.
    filmed_m, wasted_m
        Filmed face length in total, and on faces that are not shelving.
    wasted
        What wasted filming was spent on: names of truth fixtures, ``"wall"`` (a bare wall's face),
        ``"duplicate"`` (a face another side already films) or ``"nothing"`` (free floor).
    fixtures, fixtures_routed
        Number of true fixtures, and how many of them get filmed.
    faces_m, faces_filmed_m
        Length of the true shelving faces a robot can film (exposed: not against another object or a wall,
        the driving point ``offset_m`` out clear of every obstacle by ``robot_radius_m``), and how much of it
        some side films.
    """

    units: int
    found: int
    missed: tuple[str, ...]
    filmed_m: float
    wasted_m: float
    wasted: tuple[str, ...]
    fixtures: int
    fixtures_routed: int
    faces_m: float = 0.0
    faces_filmed_m: float = 0.0

    @property
    def found_fraction(self) -> float:
        """Fraction of shelving units found."""
        return self.found / self.units if self.units else 1.0

    @property
    def faces_filmed_fraction(self) -> float:
        """Fraction of the filmable true shelving faces that some side films."""
        return self.faces_filmed_m / self.faces_m if self.faces_m > 0 else 1.0

    @property
    def wasted_fraction(self) -> float:
        """Fraction of the filmed length spent on non-shelving."""
        return self.wasted_m / self.filmed_m if self.filmed_m > 0 else 0.0


def iou(a: Polygon, b: Polygon) -> float:
    """Intersection over union of two polygons (0 when either is empty)."""
    union = a.union(b).area
    return float(a.intersection(b).area / union) if union > 0 else 0.0


def _faces(
    plan: StorePlan, sides: Sequence[ShelfSide], tol: float, offset_m: float, radius_m: float
) -> tuple[float, float]:
    """Filmable length of the true shelving faces, and the part of it within ``tol`` of a filmed face."""
    step = 0.05
    solids = [o.polygon for o in plan.objects] + list(plan.walls)
    height = plan.grid.frame.height * plan.grid.resolution
    width = plan.grid.frame.width * plan.grid.resolution
    drivable = box(0.0, 0.0, width, height).buffer(-radius_m).difference(unary_union(solids).buffer(radius_m))
    faces = [LineString([d.face_start, d.face_end]) for d in sides]
    bands = unary_union([f.buffer(tol, cap_style="flat") for f in faces]) if faces else Polygon()
    total = filmed = 0.0
    for unit in plan.shelving:
        ring = np.asarray(unit.polygon.exterior.coords, dtype=np.float64)
        if unit.polygon.exterior.is_ccw is False:
            ring = ring[::-1]
        rest = unary_union([q for q in solids if q is not unit.polygon]).buffer(tol)
        for a, b in itertools.pairwise(ring):
            length = float(np.hypot(*(b - a)))
            if length < step:
                continue
            u = (b - a) / length
            t = np.arange(step / 2, length, step)
            pts = a + t[:, None] * u
            out = pts + offset_m * np.array([u[1], -u[0]])  # right of a CCW edge: outside
            exposed = ~shapely.contains_xy(rest, pts[:, 0], pts[:, 1])
            ok = exposed & shapely.contains_xy(drivable, out[:, 0], out[:, 1])
            total += step * float(ok.sum())
            filmed += step * float((ok & shapely.contains_xy(bands, pts[:, 0], pts[:, 1])).sum())
    return total, filmed


def score_plan(
    plan: StorePlan,
    shelves: Sequence[Shelf],
    sides: Sequence[ShelfSide],
    *,
    iou_min: float = 0.5,
    offset_m: float = 0.61,
    robot_radius_m: float = 0.25,
) -> PlanScore:
    """Score routed ``shelves`` and their ``sides`` against ``plan``'s truth.

    Notes
    -----
    A true unit is found when a shelf polygon overlaps it with IoU >= ``iou_min``. A side's filmed face counts
    as shelving when the face, pushed half a cell (at least 5 cm) into its shelf, lies mostly (> 50 % of its
    length within ``max(0.1, 1.5 cells)`` m) on a true shelving unit and most of it is not filmed by an earlier
    side already (else it is a ``"duplicate"``); otherwise its length is wasted, charged to the truth fixtures
    it lies on, else to the walls (``"wall"``), else to ``"nothing"``. Drawn edges fall between cell centres,
    so a rasterized edge may sit a cell off the drawing.

    Faces: every true shelving unit's outline is sampled every 5 cm; a sample is a filmable face unless it lies
    within the tolerance of another object or a wall (a joint, the wall behind wall shelving) or its point
    ``offset_m`` straight out is within ``robot_radius_m`` of any object, wall or the map's edge (no driving
    line there); it is filmed when it lies within ``max(0.2, 2 cells)`` m of a side's face (the camera films a
    face a cell or two off the fitted edge as well).
    """
    polys = [Polygon(s.polygon).buffer(0) for s in shelves]
    missed, found = [], 0
    for unit in plan.shelving:
        if any(iou(unit.polygon, p) >= iou_min for p in polys):
            found += 1
        else:
            missed.append(unit.name)
    centre = {s.id: Polygon(s.polygon).centroid for s in shelves}
    res = plan.grid.resolution
    push, tol = max(0.05, res / 2), max(0.1, 1.5 * res)
    shelving = [o.polygon.buffer(tol) for o in plan.shelving]
    filmed = wasted = 0.0
    on: list[str] = []
    routed_fixtures: set[str] = set()
    credited: BaseGeometry | None = None  # bands round the faces counted as shelving so far
    for d in sides:
        face = LineString([d.face_start, d.face_end])
        length = face.length
        filmed += length
        c = centre.get(d.shelf_id)
        if c is not None:  # move the face 5 cm toward the shelf's centre, into the drawn object
            mid = face.interpolate(0.5, normalized=True)
            v = (c.x - mid.x, c.y - mid.y)
            n = max(1e-9, (v[0] ** 2 + v[1] ** 2) ** 0.5)
            face = LineString([(p[0] + push * v[0] / n, p[1] + push * v[1] / n) for p in face.coords])
        if max((face.intersection(p).length for p in shelving), default=0.0) > 0.5 * length:
            if credited is None or face.intersection(credited).length <= 0.5 * length:
                band = face.buffer(tol, cap_style="flat")
                credited = band if credited is None else credited.union(band)
                continue
            wasted += length
            on.append("duplicate")
            continue
        wasted += length
        hit = [o.name for o in plan.objects if o.kind == "fixture" and o.polygon.buffer(tol).intersects(face)]
        if not hit and any(w.buffer(tol).intersection(face).length > 0.5 * length for w in plan.walls):
            on.append("wall")
        else:
            on.extend(hit or ["nothing"])
        routed_fixtures.update(hit)
    n_fix = sum(o.kind == "fixture" for o in plan.objects)
    faces_m, faces_filmed_m = _faces(plan, sides, max(0.2, 2 * res), offset_m, robot_radius_m)
    return PlanScore(
        len(plan.shelving),
        found,
        tuple(missed),
        filmed,
        wasted,
        tuple(sorted(set(on))),
        n_fix,
        len(routed_fixtures),
        faces_m,
        faces_filmed_m,
    )
