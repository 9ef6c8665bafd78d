"""Shelf extraction on the seeded store-plan families with known answers (retailmap.sim.plans).

Seeds 0-3 at 0.05 m were used while writing the rules; seeds 10+ and the turned / coarser variants were not.
"""

from __future__ import annotations

import pytest
from shapely.geometry import Point, Polygon
from shapely.ops import unary_union

from retailmap.shelves import ShelfParams, extract_shelves, shelf_sides
from retailmap.sim.plan_score import iou, score_plan
from retailmap.sim.plans import store_plan


@pytest.mark.parametrize(
    ("family", "seed", "rotation"),
    [("walled", 0, 0.0), ("open", 0, 0.0), ("walled", 11, 4.0), ("open", 12, 4.0)],
)
def test_goal_on_plan_families(family, seed, rotation):
    """>= 90 % of true shelving units found at IoU >= 0.5 and < 5 % of filmed length on non-shelving."""
    plan = store_plan(family, seed, rotation_deg=rotation)
    ex = extract_shelves(plan.grid)
    sides = shelf_sides(ex.shelves, plan.grid).sides
    score = score_plan(plan, ex.shelves, sides)
    assert score.found_fraction >= 0.9, score.missed
    assert score.wasted_fraction < 0.05, score.wasted
    if family == "open":
        assert score.fixtures >= 10 and score.fixtures_routed <= 1


def test_wall_thickness_estimated_and_wall_runs_filmed_on_their_free_side_only():
    """Walls drawn 0.3-0.4 m thick are measured within a cell; every wall run (1 m thickening) is found as
    wall_shelf, and no side of it is filmed from outside the store although the outside is free."""
    plan = store_plan("walled", 0)  # even seed: free outside the walls
    assert plan.grid.data[2, 2] == 0
    ex = extract_shelves(plan.grid)
    truth_t = min(min(w.bounds[2] - w.bounds[0], w.bounds[3] - w.bounds[1]) for w in plan.walls)
    assert abs(ex.wall_thickness_m - truth_t) <= 1.5 * plan.grid.resolution
    runs = [o for o in plan.objects if o.kind == "wall_shelf"]
    wall_shelves = [s for s in ex.shelves if s.kind == "wall_shelf"]
    for run in runs:
        assert max(iou(run.polygon, Polygon(s.polygon)) for s in wall_shelves) >= 0.6, run.name
    store = unary_union(plan.walls).envelope  # the walls' outer faces
    for d in shelf_sides(ex.shelves, plan.grid).sides:
        assert store.contains(Point(*d.start)) and store.contains(Point(*d.end))


def test_joined_gondolas_split_into_their_units():
    """T, L and comb joints, twins back to back and the gondola joined to the wall: each unit its own shelf."""
    plan = store_plan("walled", 1)
    ex = extract_shelves(plan.grid)
    polys = [Polygon(s.polygon) for s in ex.shelves]
    joined = [o for o in plan.objects if o.name.startswith(("comb", "T ", "L ", "twin", "gondola joined"))]
    assert len(joined) >= 8
    for unit in joined:
        best = max(iou(unit.polygon, p) for p in polys)
        assert best >= 0.75, f"{unit.name}: best IoU {best:.2f}"
    joined_wall = next(s for s in ex.shelves if "joined to the wall" in s.reason)
    assert joined_wall.kind == "shelf" and not joined_wall.against_wall


def test_fixtures_classified_with_reasons():
    """Checkouts, rails, desks, pallets, tables and columns of an open plan are fixtures, each with its rule."""
    plan = store_plan("open", 1)
    ex = extract_shelves(plan.grid)
    reasons = {f.reason.split(":")[0] for f in ex.fixtures}
    assert {"checkout", "thin", "short"} <= reasons
    for obj in (o for o in plan.objects if o.kind == "fixture"):
        c = obj.polygon.representative_point()
        hit = [s for s in ex.layer if Polygon(s.polygon).buffer(0.05).contains(c)]
        assert all(s.kind == "fixture" for s in hit), (obj.name, [s.reason for s in hit])
    # the rule is a parameter set: short units become shelves when the store says so
    loose = extract_shelves(plan.grid, ShelfParams(shelf_min_length_m=1.0, shelf_min_aspect=1.0))
    assert len(loose.shelves) > len(ex.shelves)


def test_slam_thickened_wall_is_wall_shelving():
    """SLAM style: walls are 2-cell lines; shelving against the top wall shows as the outline the laser saw,
    0.7 m in front of the wall, unknown behind it. It is a wall_shelf filmed from the store side only."""
    from retailmap.maps import UNKNOWN

    from .plans import grid_of, paint, room

    data = room(12.0, 8.0, 0.1)
    paint(data, 3.0, 7.1, 9.0, 7.2)  # the shelf's front face seen by the laser, 0.7 m in front of the wall
    paint(data, 3.0, 7.1, 3.1, 7.9)
    paint(data, 8.9, 7.1, 9.0, 7.9)
    paint(data, 3.1, 7.2, 8.9, 7.9, UNKNOWN)  # never seen: behind the face
    grid = grid_of(data)
    ex = extract_shelves(grid)
    (shelf,) = [s for s in ex.shelves if s.kind == "wall_shelf"]
    assert iou(Polygon(shelf.polygon), Polygon([(3, 7.1), (9, 7.1), (9, 8.0), (3, 8.0)])) >= 0.8
    sides = [d for d in shelf_sides(ex.shelves, grid).sides if d.shelf_id == shelf.id]
    assert not [d for d in sides if min(d.face_start[1], d.face_end[1]) > 7.8]  # the wall side is not filmed
    assert any(abs(d.face_start[1] - 7.1) < 0.06 and d.face_length > 5.0 for d in sides)


def test_short_units_in_a_run_are_shelving_a_lone_one_is_a_fixture():
    """Drawn plan: two 1.2 m units end to end 0.4 m apart are shelving (a run 2.8 m long); a lone 1.2 m unit
    and a 1.4 m square table are fixtures, with the rule named in their reasons."""
    from .plans import grid_of, paint, room

    data = room(12.0, 8.0, 0.2)
    paint(data, 2.0, 5.0, 3.2, 5.6)
    paint(data, 3.6, 5.0, 4.8, 5.6)
    paint(data, 8.0, 5.0, 9.2, 5.6)
    paint(data, 6.0, 1.5, 7.4, 2.9)
    ex = extract_shelves(grid_of(data))
    assert sorted(round(float(s.centroid[0]), 1) for s in ex.shelves) == [2.6, 4.2]
    assert all("run of units end to end" in s.reason for s in ex.shelves)
    reasons = sorted(f.reason.split(":")[0] for f in ex.fixtures)
    assert reasons == ["short", "short"]


def test_slam_style_open_plan_fixtures_by_physical_cues():
    """An open plan drawn as a SLAM map shows it (faces only, tuning seed 1): by default the small fixture
    outlines (tables, desk, pallets, columns, round table, deli counter) are fixtures by depth, roundness and
    context; ``small_outlines_are_shelves = true`` (the old rule) films them. All shelving found either way."""
    plan = store_plan("open", 1, outline=True)
    scores = []
    for p in (ShelfParams(), ShelfParams(small_outlines_are_shelves=True)):
        ex = extract_shelves(plan.grid, p)
        scores.append(score_plan(plan, ex.shelves, shelf_sides(ex.shelves, plan.grid, p).sides))
    assert all(s.found_fraction >= 0.9 for s in scores)
    assert scores[0].wasted_fraction < 0.05 and scores[0].fixtures_routed <= 1, scores[0].wasted
    assert scores[1].fixtures_routed >= 8 and scores[1].wasted_fraction > 0.08


@pytest.mark.parametrize("door", [False, True])
def test_slam_thick_wall_outline_is_wall_not_shelving(door):
    """SLAM style, walls 0.35 m thick seen on both faces (unknown between): the wall's inside is not a shelf.
    Only the 1 m wall run in front of the top wall (one outline with the wall) and the gondola are filmed,
    and the wall thickness is measured on the outline; with a door in the bottom wall too."""
    from .plans import RES, grid_of, outlined, paint, room

    data = room(14.0, 9.0, 0.35)
    if door:
        paint(data, 6.0, 0.0, 8.5, 0.35, 0)
    paint(data, 2.0, 7.65, 11.0, 8.65)  # wall run: a 1 m thickening of the top wall
    paint(data, 3.0, 3.0, 10.0, 4.2)  # free-standing gondola
    grid = grid_of(outlined(data))
    # outlined() adds a 1 m border: map x, y = plan x + 1, y + 1
    ex = extract_shelves(grid)
    assert abs(ex.wall_thickness_m - 0.35) <= 1.5 * RES
    run = Polygon([(3.0, 8.65), (12.0, 8.65), (12.0, 9.65), (3.0, 9.65)])  # in front of the wall
    gondola = Polygon([(4.0, 4.0), (11.0, 4.0), (11.0, 5.2), (4.0, 5.2)])
    kinds = {s.kind: s for s in ex.shelves}
    assert set(kinds) == {"wall_shelf", "shelf"} and len(ex.shelves) == 2, [s.reason for s in ex.shelves]
    assert iou(run, Polygon(kinds["wall_shelf"].polygon)) >= 0.6  # its polygon holds the wall behind it too
    assert iou(gondola, Polygon(kinds["shelf"].polygon)) >= 0.8
    sides = shelf_sides(ex.shelves, grid).sides
    on = unary_union([run, gondola]).buffer(0.1)
    assert sides and all(on.contains(Point(*d.face_start)) and on.contains(Point(*d.face_end)) for d in sides)


def test_slam_twin_gondola_split_along_its_step_a_gondola_with_a_box_stays_whole():
    """SLAM style: twin gondolas back to back (8 m and 5.5 m units, 0.6 m each) show as one contour with a
    step; it is cut into its two units. A gondola with a 0.35 m box against part of its side (not a twin: a
    quarter of its depth) and a plain one stay whole."""
    from .plans import grid_of, outlined, paint, room

    data = room(16.0, 10.0, 0.2)
    paint(data, 2.0, 6.0, 10.0, 6.6)  # twin front
    paint(data, 2.0, 6.6, 7.5, 7.2)  # twin back, shorter
    paint(data, 2.0, 3.0, 12.0, 4.2)  # gondola with a 0.35 m deep box along 3 m of its bottom side
    paint(data, 5.0, 2.65, 8.0, 3.0)
    paint(data, 11.0, 6.0, 14.5, 7.2)  # plain gondola
    grid = grid_of(outlined(data))
    ex = extract_shelves(grid)
    polys = [Polygon(s.polygon) for s in ex.shelves]
    want = {
        "twin front": [(3.0, 7.0), (11.0, 7.0), (11.0, 7.6), (3.0, 7.6)],
        "twin back": [(3.0, 7.6), (8.5, 7.6), (8.5, 8.2), (3.0, 8.2)],
        "with box": [(3.0, 3.9), (13.0, 3.9), (13.0, 5.2), (3.0, 5.2)],
        "plain": [(12.0, 7.0), (15.5, 7.0), (15.5, 8.2), (12.0, 8.2)],
    }
    for name, corners in want.items():
        best = max(iou(Polygon(corners), p) for p in polys)
        assert best >= 0.75, f"{name}: best IoU {best:.2f}"
    assert len(ex.shelves) == 4, [s.reason for s in ex.shelves]


@pytest.mark.parametrize("slam", [False, True])
def test_gondola_joined_to_the_wall_keeps_its_depth(slam):
    """0.1 m cells: a 24.5 x 1.2 m gondola whose end joins a 0.3 m wall (bare above and below the joint) is cut
    from the wall at its own depth: the bits of wall beside the joint that the opening takes with it are
    trimmed (they made it 1.5 m deep), so its long faces are filmed where they are, drawn or SLAM-style."""
    from shapely.geometry import box

    from retailmap.maps import UNKNOWN
    from retailmap.sim.plan_drawing import rasterize_plan

    res = 0.1
    walls = [box(1.0, 1.0, 27.0, 1.3), box(1.0, 9.7, 27.0, 10.0), box(1.0, 1.0, 1.3, 10.0), box(26.7, 1.0, 27.0, 10.0)]
    gondola = box(1.3, 4.4, 25.8, 5.6)
    grid = rasterize_plan((28.0, 11.0), [*walls, gondola], UNKNOWN, box(1.0, 1.0, 27.0, 10.0), res, "j", outline=slam)
    ex = extract_shelves(grid)
    (g,) = [s for s in ex.shelves if "joined to the wall" in s.reason]
    _, y0, x1, y1 = Polygon(g.polygon).bounds
    assert abs(y0 - 4.4) <= res + 1e-9 and abs(y1 - 5.6) <= res + 1e-9, (y0, y1)
    assert abs(x1 - 25.8) <= res + 1e-9


@pytest.mark.parametrize("slam", [False, True])
def test_twin_front_face_beyond_the_back_unit_is_filmed(slam):
    """Twin gondolas of different lengths (8 m and 5.5 m units, 0.6 m each): the longer unit's back face is
    exposed beyond the shorter one's end (2.5 m) and gets its own side there, clipped to that stretch; the
    faces the two units share get none."""
    from .plans import grid_of, outlined, paint, room

    data = room(16.0, 10.0, 0.2)
    paint(data, 2.0, 6.0, 10.0, 6.6)  # twin front
    paint(data, 2.0, 6.6, 7.5, 7.2)  # twin back, shorter
    grid = grid_of(outlined(data) if slam else data)
    off = 1.0 if slam else 0.0  # outlined() adds a 1 m border
    ex = extract_shelves(grid)
    sides = shelf_sides(ex.shelves, grid).sides

    def on_joint(y: float) -> bool:
        return abs(y - (6.6 + off)) <= 0.15

    on_step = [d for d in sides if on_joint(d.face_start[1]) and on_joint(d.face_end[1])]
    assert len(on_step) == 1, [(d.face_start, d.face_end) for d in sides]
    x0, x1 = sorted((on_step[0].face_start[0] - off, on_step[0].face_end[0] - off))
    assert 7.4 <= x0 <= 8.2 and 9.8 <= x1 <= 10.1, (x0, x1)  # the exposed 7.5-10 m, less the robot's clearance
