from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from retailmap.errors import InputError
from retailmap.shelves import Shelf, ShelfSide, from_geojson, read_geojson, to_geojson, write_geojson

coord = st.floats(min_value=-1e4, max_value=1e4, allow_nan=False, allow_infinity=False)


@st.composite
def shelves_and_sides(draw):
    n = draw(st.integers(0, 4))
    shelves = []
    for i in range(n):
        k = draw(st.integers(3, 6))
        poly = np.array([[draw(coord), draw(coord)] for _ in range(k)])
        flags = tuple(draw(st.booleans()) for _ in range(k))
        shelves.append(Shelf(i, poly, draw(st.booleans()), flags))
    sides = []
    for j in range(draw(st.integers(0, 4))):
        pts = [np.array([draw(coord), draw(coord)]) for _ in range(4)]
        sides.append(ShelfSide(j, draw(st.integers(0, 9)), draw(st.integers(0, 5)), *pts, draw(st.floats(0.01, 5))))
    return shelves, sides


@settings(max_examples=60, deadline=None)
@given(shelves_and_sides())
def test_round_trip_exact(data):
    """Shelves and sides survive to_geojson -> JSON text -> from_geojson bit for bit."""
    shelves, sides = data
    doc = json.loads(json.dumps(to_geojson(shelves, sides)))
    back_shelves, back_sides = from_geojson(doc)
    assert len(back_shelves) == len(shelves) and len(back_sides) == len(sides)
    for a, b in zip(shelves, back_shelves, strict=True):
        assert (a.id, a.against_wall, a.free_edges) == (b.id, b.against_wall, b.free_edges)
        assert np.array_equal(a.polygon, b.polygon)
    for a, b in zip(sides, back_sides, strict=True):
        assert (a.id, a.shelf_id, a.edge, a.offset_m) == (b.id, b.shelf_id, b.edge, b.offset_m)
        for f in ("start", "end", "face_start", "face_end"):
            assert np.array_equal(getattr(a, f), getattr(b, f))


def test_feature_layout(tmp_path):
    """Shelves are closed Polygons with kind/id/reason/against_wall/free_edges; the file reads back."""
    s = Shelf(0, np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]), True, (True, False, True))
    path = write_geojson(tmp_path / "x.geojson", [s], name="m")
    doc = json.loads(path.read_text())
    f = doc["features"][0]
    assert doc["type"] == "FeatureCollection" and doc["name"] == "m"
    assert (
        f["geometry"]["type"] == "Polygon" and f["geometry"]["coordinates"][0][0] == f["geometry"]["coordinates"][0][-1]
    )
    assert f["properties"] == {
        "kind": "wall_shelf",
        "id": 0,
        "reason": "",
        "against_wall": True,
        "free_edges": [True, False, True],
    }
    back = read_geojson(path)[0][0]
    assert back.polygon.shape == (3, 2) and back.kind == "wall_shelf" and back.against_wall


def test_malformed_is_input_error(tmp_path):
    """A file that is not our FeatureCollection gives a one-line InputError naming it."""
    bad = tmp_path / "bad.geojson"
    bad.write_text('{"type": "FeatureCollection", "features": [{"properties": {"kind": "shelf"}}]}')
    with pytest.raises(InputError, match=r"bad\.geojson"):
        read_geojson(bad)
    bad.write_text("{")
    with pytest.raises(InputError, match="not valid JSON"):
        read_geojson(bad)
