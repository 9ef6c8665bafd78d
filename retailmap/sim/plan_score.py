"""Score a shelf layer against a plan's truth: shelving found at IoU >= 0.5, filming spent on non-shelving."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from shapely.geometry import LineString, Polygon
from shapely.geometry.base import BaseGeometry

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
    """

    units: int
    found: int
    missed: tuple[str, ...]
    filmed_m: float
    wasted_m: float
    wasted: tuple[str, ...]
    fixtures: int
    fixtures_routed: int

    @property
    def found_fraction(self) -> float:
        """Fraction of shelving units found."""
        return self.found / self.units if self.units else 1.0

    @property
    def wasted_fraction(self) -> float:
        """Fraction of the filmed length spent on non-shelving."""
        return self.wasted_m / self.filmed_m if self.filmed_m > 0 else 0.0


def iou(a: Polygon, b: Polygon) -> float:
    """Intersection over union of two polygons (0 when either is empty)."""
    union = a.union(b).area
    return float(a.intersection(b).area / union) if union > 0 else 0.0


def score_plan(
    plan: StorePlan, shelves: Sequence[Shelf], sides: Sequence[ShelfSide], *, iou_min: float = 0.5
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
    return PlanScore(
        len(plan.shelving), found, tuple(missed), filmed, wasted, tuple(sorted(set(on))), n_fix, len(routed_fixtures)
    )
