"""The route.json document: a planned route written and read back is the same document; bad files refused."""

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from retailmap.documents.route import VERSION, read_route, route_document, write_route_document
from retailmap.errors import InputError
from retailmap.geometry import Pose2D
from retailmap.routing.route import DroppedSide, Route, RouteSegment, write_route

coord = st.floats(-1e4, 1e4, allow_nan=False, allow_infinity=False)
yaw = st.floats(-np.pi, np.pi, allow_nan=False)
length = st.floats(0, 1e5, allow_nan=False, allow_infinity=False)
ident = st.integers(-1, 10_000)
point = st.tuples(coord, coord).map(np.array)


@st.composite
def routes(draw: st.DrawFn) -> Route:
    """Any planned route: segments, waypoints, path, dropped sides, with or without a lower bound."""
    segments = draw(
        st.lists(st.builds(RouteSegment, ident, ident, point, point), max_size=6).map(tuple),
    )
    waypoints = np.array(draw(st.lists(st.tuples(coord, coord, yaw), min_size=1, max_size=8)))
    path = np.array(draw(st.lists(st.tuples(coord, coord), min_size=1, max_size=8)))
    dropped = draw(st.lists(st.builds(DroppedSide, ident, st.integers(0, 50), ident, st.text(max_size=20))))
    greedy = draw(st.just(0.0) | st.floats(0.01, 1e5))
    return Route(
        map_name=draw(st.text(max_size=20)),
        solver=draw(st.sampled_from(["exact", "lkh", "greedy"])),
        cost_m=draw(length),
        lower_bound_m=draw(st.none() | length),
        optimal=draw(st.booleans()),
        greedy_cost_m=greedy,
        start=Pose2D(draw(coord), draw(coord), draw(yaw)),
        start_source=draw(st.sampled_from(["given", "nearest drivable cell"])),
        segments=segments,
        waypoints=waypoints,
        path=path,
        seconds=draw(length),
        dropped_sides=tuple(dropped),
    )


@settings(max_examples=60)
@given(routes())
def test_round_trip(tmp_path_factory, route):
    """Written and read back, a route's document is unchanged and keeps every segment, pose and dropped side."""
    path = tmp_path_factory.mktemp("route") / "route.json"
    doc = route_document(route)
    write_route_document(doc, path)
    back = read_route(path)
    assert back == doc and back["version"] == VERSION
    assert [s["side_id"] for s in back["segments"]] == [s.side_id for s in route.segments]
    assert len(back["waypoints"]) == len(route.waypoints) and len(back["path"]) == len(route.path)
    assert back["lower_bound_m"] is None if route.lower_bound_m is None else back["lower_bound_m"] is not None
    assert np.allclose(back["start"], list(route.start), atol=1e-4)
    assert [d["reason"] for d in back["dropped_sides"]] == [d.reason for d in route.dropped_sides]


def _route() -> Route:
    seg = RouteSegment(3, 1, np.array([0.0, 0.0]), np.array([2.0, 0.0]))
    return Route(
        "m", "exact", 10.0, 10.0, True, 12.0, Pose2D(0, 0, 0), "given", (seg,),
        np.array([[0.0, 0.0, 0.0], [2.0, 0.0, 0.0]]), np.array([[0.0, 0.0], [2.0, 0.0]]), 0.5,
    )  # fmt: skip


def _doc() -> dict:
    """A plain (untyped) copy of a small route's document, to break."""
    return json.loads(json.dumps(route_document(_route())))


def test_write_route_also_writes_the_waypoint_yaml(tmp_path):
    """write_route puts the versioned document and the waypoint list beside it."""
    json_path, yaml_path = write_route(_route(), tmp_path / "r.json")
    assert read_route(json_path)["segments"][0]["length_m"] == 2.0
    assert yaml_path.name == "r_waypoints.yaml" and yaml_path.read_text().count("pose:") == 2


def test_unversioned_file_reads_as_version_1(tmp_path):
    """A route.json written before the document was versioned (no version key) is read as version 1."""
    doc = _doc()
    del doc["version"]
    (tmp_path / "old.json").write_text(json.dumps(doc))
    assert read_route(tmp_path / "old.json")["version"] == 1


def test_bad_route_files(tmp_path):
    """Missing, non-JSON, other-version and mistyped files raise InputError naming the file and the key."""
    with pytest.raises(InputError, match="not found"):
        read_route(tmp_path / "none.json")
    (tmp_path / "bad.json").write_text("{")
    with pytest.raises(InputError, match=r"bad\.json"):
        read_route(tmp_path / "bad.json")
    (tmp_path / "v2.json").write_text('{"version": 2}')
    with pytest.raises(InputError, match="version 2"):
        read_route(tmp_path / "v2.json")
    doc = _doc()
    doc["segments"][0]["start"] = [1.0]
    (tmp_path / "seg.json").write_text(json.dumps(doc))
    with pytest.raises(InputError, match=r"segments\[0\]\.start must be a point"):
        read_route(tmp_path / "seg.json")
    doc = _doc()
    del doc["waypoints"]
    (tmp_path / "way.json").write_text(json.dumps(doc))
    with pytest.raises(InputError, match="missing key 'waypoints'"):
        read_route(tmp_path / "way.json")
    doc = _doc()
    doc["lower_bound_m"] = "a"
    (tmp_path / "lb.json").write_text(json.dumps(doc))
    with pytest.raises(InputError, match="lower_bound_m must be a number or null"):
        read_route(tmp_path / "lb.json")
