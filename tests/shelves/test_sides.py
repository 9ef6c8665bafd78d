from __future__ import annotations

import numpy as np
import pytest

from retailmap.shelves import CameraSide, Shelf, ShelfParams, extract_shelves, inflated_free_mask, shelf_sides
from retailmap.shelves.polygons import canonical

from .plans import grid_of, paint, room

RECT = canonical([(3.0, 2.0), (5.0, 2.0), (5.0, 3.0), (3.0, 3.0)])


def _one_shelf_room(extra=()):
    data = room(8.0, 6.0, 0.1)
    paint(data, 3.0, 2.0, 5.0, 3.0)
    for box in extra:
        paint(data, *box)
    return grid_of(data), Shelf(0, RECT, False, (True,) * 4)


def test_rectangle_in_room_four_clockwise_sides():
    """A 2 x 1 m shelf gets 4 sides at 0.61 m, driven clockwise (camera right), with exact coordinates."""
    grid, shelf = _one_shelf_room()
    res = shelf_sides([shelf], grid)
    assert res.issues == ()
    got = [(s.edge, s.start.round(6).tolist(), s.end.round(6).tolist()) for s in res.sides]
    assert got == [
        (3, [2.39, 2.0], [2.39, 3.0]),  # up the west face
        (2, [3.0, 3.61], [5.0, 3.61]),  # east along the north face
        (1, [5.61, 3.0], [5.61, 2.0]),  # down the east face
        (0, [5.0, 1.39], [3.0, 1.39]),  # west along the south face
    ]
    s = res.sides[1]
    assert s.face_start.tolist() == [3.0, 3.0] and s.face_end.tolist() == [5.0, 3.0]
    assert [d.id for d in res.sides] == [0, 1, 2, 3] and all(d.offset_m == 0.61 for d in res.sides)
    # clockwise: the shelf centre is on the robot's right of every side
    for d in res.sides:
        u = (d.end - d.start) / d.length
        right = np.array([u[1], -u[0]])
        assert (shelf.centroid - d.start) @ right > 0


def test_camera_left_counter_clockwise():
    """With the camera on the left the same shelf is circled counter-clockwise, edges in polygon order."""
    grid, shelf = _one_shelf_room()
    res = shelf_sides([shelf], grid, ShelfParams(camera_side=CameraSide.LEFT))
    assert [s.edge for s in res.sides] == [0, 1, 2, 3]
    assert res.sides[0].start.round(6).tolist() == [3.0, 1.39] and res.sides[0].end.round(6).tolist() == [5.0, 1.39]


def test_shelf_against_wall_three_sides():
    """A perimeter shelf standing on the bottom wall gets 3 sides; its side faces are clipped near the wall."""
    data = room(8.0, 6.0, 0.1)
    paint(data, 2.5, 0.1, 5.5, 1.1)  # 3 x 1 m: long enough to be shelving, not a fixture
    grid = grid_of(data)
    ex = extract_shelves(grid)
    assert len(ex.shelves) == 1 and ex.shelves[0].against_wall
    res = shelf_sides(ex.shelves, grid)
    assert len(res.sides) == 3
    assert sorted(s.edge for s in res.sides) == [1, 2, 3]
    clipped = [i for i in res.issues if i.action == "clipped"]
    assert len(clipped) == 2  # both end faces lose the stretch next to the wall (wall + robot radius)
    for s in res.sides:
        assert min(s.start[1], s.end[1]) > 0.1 + 0.25


def test_obstacles_clip_and_drop_sides():
    """A pillar across the north line clips that side; a block on the west line drops it; both are reported."""
    grid, shelf = _one_shelf_room(extra=[(3.0, 3.45, 3.8, 3.75), (2.2, 1.5, 2.6, 3.5)])
    res = shelf_sides([shelf], grid)
    by_edge = {s.edge: s for s in res.sides}
    assert 3 not in by_edge  # west side dropped
    north = by_edge[2]
    assert north.start[0] > 3.8 + 0.25 - 0.05 and north.end[0] == pytest.approx(5.0)
    assert north.face_start[1] == pytest.approx(3.0) and north.face_start[0] == pytest.approx(north.start[0])
    actions = {(i.edge, i.action) for i in res.issues}
    assert (3, "dropped") in actions and (2, "clipped") in actions
    assert all(i.reason for i in res.issues)


def test_short_edges_skipped_and_reported():
    """Edges shorter than min_edge_m get no side and are reported as skipped."""
    grid, shelf = _one_shelf_room()
    res = shelf_sides([shelf], grid, ShelfParams(min_edge_m=1.5))
    assert sorted(s.edge for s in res.sides) == [0, 2]
    assert {(i.edge, i.action) for i in res.issues} == {(1, "skipped"), (3, "skipped")}


def test_inflated_free_mask_distance():
    """A cell is drivable iff it is farther than the robot radius from every blocked cell centre."""
    grid, shelf = _one_shelf_room()
    m = inflated_free_mask(grid, 0.25, [shelf])
    # row of y = 2.5 m; shelf spans x 3-5 (cols 60-99); cells at col 59 - k have centre distance (k + 1) * 0.05
    row = grid.frame.height - 51
    assert not m[row, 55] and m[row, 54]  # 0.25 m -> blocked, 0.30 m -> free
    assert m.sum() < grid.free.sum()
    assert inflated_free_mask(grid, 0.0).sum() == grid.free.sum()


def test_face_interrupted_by_an_obstacle_gets_a_side_each_side_of_it():
    """A 6 m shelf whose south face is blocked in the middle by a 0.4 m column 0.3 m off it (the driving line
    runs into it): one side west and one east of the column on the same edge, both clipped; a 0.5 m stretch
    left at the end (shorter than ``free_min_stretch_m``) gets none."""
    data = room(12.0, 8.0, 0.1)
    paint(data, 3.0, 4.0, 9.0, 5.0)  # the shelf
    paint(data, 5.8, 3.3, 6.2, 3.7)  # a column in its south aisle
    paint(data, 3.2, 3.3, 3.5, 3.7)  # a post near its west end
    grid = grid_of(data)
    shelf = Shelf(0, canonical([(3.0, 4.0), (9.0, 4.0), (9.0, 5.0), (3.0, 5.0)]), False, (True,) * 4)
    res = shelf_sides([shelf], grid)
    south = sorted((d for d in res.sides if d.edge == 0), key=lambda d: d.face_end[0])
    assert len(south) == 2, [(d.face_start, d.face_end) for d in south]
    west, east = south
    assert 5.5 <= west.face_start[0] <= 5.7 and west.face_end[0] <= 4.3  # driven west: starts at the column
    assert east.face_start[0] >= 8.9 and 6.3 <= east.face_end[0] <= 6.5
    assert sum(i.action == "clipped" and i.edge == 0 for i in res.issues) == 2
    one = shelf_sides([shelf], grid, ShelfParams(free_min_stretch_m=10.0))
    assert len([d for d in one.sides if d.edge == 0]) == 1  # only the longest stretch
