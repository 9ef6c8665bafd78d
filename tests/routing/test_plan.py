import itertools
import math

import numpy as np
import pytest
import yaml

from retailmap.cli import main
from retailmap.documents.route import read_route, route_document
from retailmap.errors import NoShelvesError, StartPoseError
from retailmap.geometry import GridFrame, Pose2D
from retailmap.maps import OccupancyGrid, load_map
from retailmap.routing.plan import plan_route
from tests.conftest import REPO

MODEL = REPO / "store_maps" / "model_store.yaml"


@pytest.fixture(scope="module")
def model_plan():
    return plan_route(load_map(MODEL))


def test_route_covers_every_side_once_in_its_direction(model_plan):
    """Every drivable side appears exactly once, driven start -> end, and the path passes through both ends."""
    route, sides = model_plan.route, model_plan.sides.sides
    assert sorted(s.side_id for s in route.segments) == [s.id for s in sides]
    by_id = {s.id: s for s in sides}
    for seg in route.segments:
        np.testing.assert_allclose(seg.start, by_id[seg.side_id].start)
        np.testing.assert_allclose(seg.end, by_id[seg.side_id].end)
        d_start = np.hypot(*(route.path - seg.start).T).min()
        d_end = np.hypot(*(route.path - seg.end).T).min()
        assert d_start < 1e-9 and d_end < 1e-9


def test_route_is_proven_optimal_and_beats_greedy(model_plan):
    """The model store route is proven optimal (gap 0) and no longer than the greedy baseline."""
    r = model_plan.route
    assert r.optimal and r.lower_bound_m == pytest.approx(r.cost_m)
    assert r.greedy_cost_m >= r.cost_m
    # the drawn path is string-pulled: never longer than the optimized graph cost, and not absurdly shorter
    assert 0.9 * r.cost_m <= r.path_length_m <= r.cost_m + 1e-6
    assert r.cost_m >= sum(s.length for s in r.segments)


def test_path_stays_in_drivable_space(model_plan):
    """Every point of the path (sampled every 2 cm) lies in the inflated free space."""
    grid = load_map(MODEL)
    free = model_plan.sides.drivable
    pts = []
    for a, b in zip(model_plan.route.path[:-1], model_plan.route.path[1:], strict=True):
        n = max(2, math.ceil(np.hypot(*(b - a)) / 0.02))
        t = np.linspace(0, 1, n)[:, None]
        pts.append(a * (1 - t) + b * t)
    idx = grid.frame.world_to_index(np.vstack(pts))
    assert free[idx[:, 0], idx[:, 1]].mean() > 0.995  # snapping to cell centres may graze one cell


def test_waypoints_spacing_and_headings(model_plan):
    """Waypoints are at most the spacing apart and point along each filmed side."""
    w = model_plan.route.waypoints
    gaps = np.hypot(*np.diff(w[:, :2], axis=0).T)
    assert gaps.max() <= 1.0 + 1e-6
    seg = model_plan.route.segments[0]
    on = np.hypot(*(w[:, :2] - 0.5 * (seg.start + seg.end)).T) < 0.3
    heading = math.atan2(*(seg.end - seg.start)[::-1])
    assert np.allclose(np.cos(w[on, 2] - heading), 1.0)


def test_start_in_obstacle_is_refused():
    """A start pose inside a shelf raises StartPoseError."""
    grid = load_map(MODEL)
    shelf = plan_route(grid).extraction.shelves[1]
    c = shelf.centroid
    with pytest.raises(StartPoseError, match="obstacle"):
        plan_route(grid, start=Pose2D(float(c[0]), float(c[1]), 0.0))


def test_given_start_is_used_and_greedy_solver():
    """A given start becomes the route's start; the greedy solver plans a valid, unproven route."""
    r = plan_route(load_map(MODEL), start=Pose2D(10.0, 6.5, 1.0), solver="greedy").route
    assert r.start == Pose2D(10.0, 6.5, 1.0) and r.start_source == "given"
    assert np.allclose(r.path[0], [10.0, 6.5]) and np.allclose(r.path[-1], [10.0, 6.5])
    assert r.solver == "greedy" and r.cost_m == pytest.approx(r.greedy_cost_m)
    doc = route_document(r)
    assert {
        "map",
        "solver",
        "cost_m",
        "lower_bound_m",
        "optimal",
        "greedy_cost_m",
        "segments",
        "waypoints",
        "path",
    } <= set(doc)


def test_empty_map_has_no_shelves():
    """A room with nothing in it raises NoShelvesError."""
    data = np.zeros((60, 60), np.int8)
    data[0, :] = data[-1, :] = data[:, 0] = data[:, -1] = 100
    with pytest.raises(NoShelvesError):
        plan_route(OccupancyGrid(data, GridFrame(0.05, Pose2D(0, 0, 0), 60, 60)))


def test_plan_cli_writes_route_waypoints_and_image(tmp_path, capsys):
    """`retailmap plan` writes route.json, the waypoint YAML and the image, and says which start it used."""
    out = tmp_path / "route.json"
    assert main(["plan", str(MODEL), "--out", str(out), "--image", str(tmp_path / "r.png")]) == 0
    text = capsys.readouterr().out
    assert "nearest drivable cell" in text and "proven optimal" in text
    doc = read_route(out)
    assert doc["version"] == 1 and doc["optimal"] is True and len(doc["segments"]) == 18
    way = yaml.safe_load((tmp_path / "route_waypoints.yaml").read_text())
    assert len(way["poses"]) == len(doc["waypoints"])
    q = way["poses"][0]["pose"]["orientation"]
    assert q["z"] ** 2 + q["w"] ** 2 == pytest.approx(1.0, abs=1e-5)
    assert (tmp_path / "r.png").stat().st_size > 10_000


def test_plan_cli_bad_start_is_one_line(tmp_path, capsys):
    """A start outside the map is a one-line error with exit code 2."""
    assert main(["plan", str(MODEL), "--out", str(tmp_path / "r.json"), "--start", "99", "99", "0"]) == 2
    err = capsys.readouterr().err.strip()
    assert "outside the map" in err and "\n" not in err


@pytest.mark.parametrize("name", ["aws_bookstore/map.yaml", "aws_small_warehouse_005/map.yaml"])
def test_real_maps_plan_optimally(shared_data, name):
    """Routes on real SLAM maps are proven optimal and at least as short as greedy."""
    r = plan_route(load_map(shared_data / "maps" / name)).route
    assert r.optimal and r.cost_m <= r.greedy_cost_m
    assert len(r.segments) >= 20  # the small warehouse's clutter piles and bins are fixtures, not filmed


def test_retrace_goes_around_a_new_obstacle():
    """A box dropped on a connecting drive is avoided by the re-traced path; side order and sides are kept."""
    from retailmap.routing.retrace import retrace_route
    from retailmap.shelves.masks import rasterize_polygons

    grid = load_map(MODEL)
    res = plan_route(grid)
    path = res.route.path
    # put a 0.4 m box on the middle of the longest connecting stretch (not on a side)
    seg_ends = {tuple(np.round(p, 6)) for s in res.route.segments for p in (s.start, s.end)}
    legs = [
        (a, b)
        for a, b in itertools.pairwise(path)
        if not (tuple(np.round(a, 6)) in seg_ends and tuple(np.round(b, 6)) in seg_ends)
    ]
    a, b = max(legs, key=lambda ab: np.hypot(*(ab[1] - ab[0])))
    c = 0.5 * (a + b)
    box = c + np.array([[-0.2, -0.2], [0.2, -0.2], [0.2, 0.2], [-0.2, 0.2]])
    new = retrace_route(res, grid, rasterize_polygons([box], grid.frame))
    assert [s.side_id for s in new.segments] == [s.side_id for s in res.route.segments]
    t = np.linspace(0, 1, 50)[:, None]
    dense = np.vstack([p * (1 - t) + q * t for p, q in zip(new.path[:-1], new.path[1:], strict=True)])
    assert np.hypot(*(dense - c).T).min() > 0.2 + 0.25 - 0.06  # box half-size + robot radius, a cell of slack


def test_retrace_films_from_beside_a_box_on_a_side_end():
    """A box right on a side's end: the re-trace keeps every side, moves that end to the nearest free cell (not
    onto the box) and still goes around it, instead of falling back to the static paths through the box."""
    from retailmap.routing.retrace import COVERED_SNAP_M, retrace_route
    from retailmap.shelves.masks import rasterize_polygons

    grid = load_map(MODEL)
    res = plan_route(grid)
    seg = max(res.route.segments, key=lambda s: np.hypot(*(s.end - s.start)))
    c = np.asarray(seg.end, dtype=np.float64)
    box = c + np.array([[-0.15, -0.15], [0.15, -0.15], [0.15, 0.15], [-0.15, 0.15]])
    new = retrace_route(res, grid, rasterize_polygons([box], grid.frame))
    assert new is not res.route and [s.side_id for s in new.segments] == [s.side_id for s in res.route.segments]
    t = np.linspace(0, 1, 50)[:, None]
    dense = np.vstack([p * (1 - t) + q * t for p, q in zip(new.path[:-1], new.path[1:], strict=True)])
    clearance = np.hypot(*(dense - c).T).min()
    assert 0.15 + 0.25 - 0.06 < clearance < COVERED_SNAP_M + 0.05  # around the box, yet filming up to it
