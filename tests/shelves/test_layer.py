"""Edited shelf layers: read back, checked against the map, planned from."""

from __future__ import annotations

import copy
import json

import pytest

from retailmap.cli import main
from retailmap.documents.route import read_route
from retailmap.errors import InputError
from retailmap.maps import save_map
from retailmap.shelves import extract_shelves, shelf_sides, to_geojson
from retailmap.shelves.layer import layer_from_geojson, read_layer

from .plans import drawn_plan, grid_of, paint, room


def _plan_with_desk():
    """The drawn plan plus a 1.5 x 0.8 m desk (a fixture) at x 10-11.5, y 8-8.8."""
    g = drawn_plan()
    data = g.data.copy()
    paint(data, 10.0, 8.0, 11.5, 8.8)
    return grid_of(data)


def _doc(grid):
    ex = extract_shelves(grid)
    return to_geojson(ex.layer, shelf_sides(ex.shelves, grid).sides), ex


def test_layer_round_trip_keeps_kinds_ids_and_edges():
    """A layer read back unedited gives the same polygons, kinds, ids and free-edge flags."""
    grid = _plan_with_desk()
    doc, ex = _doc(grid)
    assert [s.kind for s in ex.fixtures] == ["fixture"]
    back = layer_from_geojson(json.loads(json.dumps(doc)), grid)
    assert [(s.id, s.kind, s.free_edges) for s in back] == [(s.id, s.kind, s.free_edges) for s in ex.layer]


def test_edits_change_what_is_planned(tmp_path, capsys):
    """Changing the desk's kind to shelf, deleting a gondola and drawing a new one (no id, a MultiPolygon of one
    part, clockwise) change the planned sides accordingly."""
    grid = _plan_with_desk()
    y = save_map(grid, tmp_path / "plan.yaml")
    doc, ex = _doc(grid)
    feats = [f for f in doc["features"] if f["properties"]["kind"] != "side"]
    desk = next(f for f in feats if f["properties"]["kind"] == "fixture")
    desk["properties"]["kind"] = "shelf"
    gone = next(s for s in ex.shelves if s.kind == "shelf")
    feats = [f for f in feats if f["properties"]["id"] != gone.id]
    cw = [[[4.0, 6.0], [4.0, 7.0], [7.0, 7.0], [7.0, 6.0], [4.0, 6.0]]]
    feats.append({"type": "Feature", "geometry": {"type": "MultiPolygon", "coordinates": [cw]}, "properties": {}})
    doc["features"] = feats
    path = tmp_path / "edited.geojson"
    path.write_text(json.dumps(doc))
    layer = read_layer(path, grid)
    assert len(layer) == len(ex.layer)
    new = layer[-1]
    assert new.id == max(s.id for s in ex.layer) + 1 and new.kind == "shelf" and all(new.free_edges)
    out = tmp_path / "route.json"
    cmd = ["plan", str(y), "--shelves", str(path), "--out", str(out), "--solver", "greedy"]
    assert main(cmd) == 0
    assert "fixtures (not filmed)" in capsys.readouterr().out
    route = read_route(out)
    filmed = {seg["shelf_id"] for seg in route["segments"]}
    assert desk["properties"]["id"] in filmed and new.id in filmed and gone.id not in filmed


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda f: f[0]["properties"].update(kind="shelve"), r"feature 0 \(id 0\): unknown kind 'shelve'"),
        (
            lambda f: f[0].update(
                geometry={"type": "Polygon", "coordinates": [[[1, 1], [3, 3], [3, 1], [1, 3], [1, 1]]]}
            ),
            r"feature 0 \(id 0\): bad geometry \(Self-intersection",
        ),
        (
            lambda f: f[0].update(geometry={"type": "Polygon", "coordinates": [[[-4, 1], [3, 1], [3, 2], [-4, 1]]]}),
            r"feature 0 \(id 0\): off the map",
        ),
        (lambda f: f.append(copy.deepcopy(f[1])), r"feature 1 \(id 1\) and feature \d+ \(id 1\) overlap by"),
        (
            lambda f: f[0].update(geometry={"type": "LineString", "coordinates": [[1, 1], [2, 2]]}),
            r"feature 0 \(id 0\): a \w+ must be one Polygon, got LineString",
        ),
        (
            lambda f: f[0].update(geometry={"type": "Polygon", "coordinates": [[[1, 1], [2, 1], [1, 1]]]}),
            r"feature 0 \(id 0\): bad geometry",
        ),
    ],
)
def test_bad_edits_are_refused_in_one_line(edit, message):
    """Unknown kind, self-intersection, off the map, overlap, not a polygon, no area: one line naming the feature."""
    grid = _plan_with_desk()
    doc, _ = _doc(grid)
    feats = [f for f in doc["features"] if f["properties"]["kind"] != "side"]
    edit(feats)
    doc["features"] = feats
    with pytest.raises(InputError, match=message) as err:
        layer_from_geojson(doc, grid, where="s.geojson")
    assert "\n" not in str(err.value) and str(err.value).startswith("s.geojson: ")


def test_plan_refuses_a_bad_layer_with_exit_2(tmp_path, capsys):
    """`retailmap plan --shelves` with a broken file exits 2 with one line on stderr."""
    y = save_map(grid_of(room(5.0, 5.0, 0.2)), tmp_path / "r.yaml")
    bad = tmp_path / "bad.geojson"
    bad.write_text('{"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {"kind": "x"}}]}')
    assert main(["plan", str(y), "--shelves", str(bad), "--out", str(tmp_path / "r.json")]) == 2
    err = capsys.readouterr().err.strip()
    assert "unknown kind 'x'" in err and "\n" not in err
