"""Scoring a shelf layer against a plan's truth: what wasted filming is charged to."""

from __future__ import annotations

import numpy as np
from shapely.geometry import box

from retailmap.geometry import GridFrame, Pose2D
from retailmap.maps import OccupancyGrid
from retailmap.shelves.records import Shelf, ShelfSide
from retailmap.sim.plan_score import score_plan
from retailmap.sim.plans import PlanObject, StorePlan


def _plan() -> StorePlan:
    grid = OccupancyGrid(np.zeros((80, 160), np.int8), GridFrame(0.05, Pose2D(0.0, 0.0, 0.0), 80, 160), name="t")
    objects = (
        PlanObject("gondola", "shelf", box(2.0, 2.0, 4.0, 3.0)),
        PlanObject("table", "fixture", box(5.0, 2.0, 5.8, 2.8)),
    )
    return StorePlan(grid, objects, (box(0.0, 0.0, 8.0, 0.3),), "walled", 0)


def _shelf(i: int, x0: float, y0: float, x1: float, y1: float) -> Shelf:
    return Shelf(i, np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=float))


def _side(i: int, shelf: int, a: tuple[float, float], b: tuple[float, float]) -> ShelfSide:
    fa, fb = np.array(a, dtype=float), np.array(b, dtype=float)
    return ShelfSide(i, shelf, 0, fa, fb, fa, fb, 0.61)


def test_waste_charged_to_fixture_wall_duplicate_or_nothing():
    """A gondola's face counts once (its second side is a duplicate); a face on a bare wall is charged to the
    wall, one on a table to the table, one on free floor to nothing."""
    plan = _plan()
    shelves = [_shelf(0, 2, 2, 4, 3), _shelf(1, 0, 0, 8, 0.3), _shelf(2, 5, 2, 5.8, 2.8), _shelf(3, 6, 4, 7, 5)]
    sides = [
        _side(0, 0, (2.0, 2.0), (4.0, 2.0)),
        _side(1, 0, (2.05, 2.0), (3.95, 2.0)),  # the same face again
        _side(2, 1, (1.0, 0.3), (3.0, 0.3)),
        _side(3, 2, (5.0, 2.0), (5.8, 2.0)),
        _side(4, 3, (6.0, 4.0), (7.0, 4.0)),
    ]
    sc = score_plan(plan, shelves, sides)
    assert sc.units == 1 and sc.found == 1 and sc.fixtures == 1 and sc.fixtures_routed == 1
    assert abs(sc.filmed_m - (2.0 + 1.9 + 2.0 + 0.8 + 1.0)) < 1e-9
    assert abs(sc.wasted_m - (1.9 + 2.0 + 0.8 + 1.0)) < 1e-9
    assert sc.wasted == ("duplicate", "nothing", "table", "wall")
    clean = score_plan(plan, shelves[:1], sides[:1])
    assert clean.wasted_m == 0.0 and clean.wasted == () and clean.fixtures_routed == 0


def test_faces_filmable_and_filmed():
    """The gondola's four faces (6 m) can all be filmed (the table 1 m off its east face leaves room for the
    driving line, the wall 1.7 m below); one side along its south face films 2 m of them. A face against
    another object is not counted."""
    plan = _plan()
    shelves = [_shelf(0, 2, 2, 4, 3)]
    sc = score_plan(plan, shelves, [_side(0, 0, (2.0, 2.0), (4.0, 2.0))])
    assert abs(sc.faces_m - 6.0) <= 0.1 and 2.0 <= sc.faces_filmed_m <= 2.4
    assert abs(sc.faces_filmed_fraction - sc.faces_filmed_m / sc.faces_m) < 1e-12
    assert score_plan(plan, shelves, []).faces_filmed_m == 0.0
    touching = StorePlan(
        plan.grid,
        (*plan.objects, PlanObject("box", "fixture", box(4.0, 2.0, 4.3, 3.0))),
        plan.walls,
        "walled",
        0,
    )
    # the east face is against the box (and the north and south faces' last stretch, within the tolerance)
    assert 4.5 <= score_plan(touching, shelves, []).faces_m <= 5.0
