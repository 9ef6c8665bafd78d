"""Short free-standing SLAM outlines: the physical cues that tell shelving from fixtures (retailmap.shelves.classify).

Every map is a small room drawn with :mod:`tests.shelves.plans` and painted as a SLAM map shows it (each solid
an occupied outline around unknown, ``outlined`` adds a 1 m border: map x, y = plan x + 1, y + 1). Each holds
one long gondola, so extraction always has a shelf.
"""

from __future__ import annotations

import numpy as np
import pytest
from shapely.geometry import Point, Polygon

from retailmap.config import params_from_config
from retailmap.errors import ConfigError
from retailmap.maps import OCCUPIED
from retailmap.shelves import ShelfParams, extract_shelves

from .plans import RES, grid_of, outlined, paint, room


def _disc(data: np.ndarray, cx: float, cy: float, r: float) -> None:
    """Occupy the cells whose centres lie within ``r`` of plan point ``(cx, cy)``."""
    h, w = data.shape
    rows, cols = np.mgrid[0:h, 0:w]
    x, y = (cols + 0.5) * RES, (h - rows - 0.5) * RES
    data[(x - cx) ** 2 + (y - cy) ** 2 <= r * r] = OCCUPIED


def _blob_at(ex, x: float, y: float):
    """The layer blob holding plan point ``(x, y)`` (map = plan + 1 m)."""
    (blob,) = [b for b in ex.layer if Polygon(b.polygon).distance(Point(x + 1.0, y + 1.0)) <= 0.1]
    return blob


def _slam_room(*boxes: tuple[float, float, float, float], discs: tuple[tuple[float, float, float], ...] = ()):
    data = room(16.0, 12.0, 0.2)
    paint(data, 2.0, 10.0, 10.0, 11.0)  # the gondola: 8 x 1 m along the top
    for b in boxes:
        paint(data, *b)
    for d in discs:
        _disc(data, *d)
    return grid_of(outlined(data))


def test_small_deep_outline_is_a_fixture_a_shallow_one_a_shelf():
    """Alone in the room: a 1.2 x 1.0 m outline (a pallet, a table) is a fixture because it is deeper than a
    one-sided unit; a 1.2 x 0.4 m outline (a bookcase) stays a shelf; a 0.65 m square (a column) is a fixture."""
    grid = _slam_room((3.0, 3.0, 4.2, 4.0), (8.0, 3.0, 9.2, 3.4), (12.0, 6.0, 12.65, 6.65))
    ex = extract_shelves(grid)
    deep, shallow, column = _blob_at(ex, 3.6, 3.5), _blob_at(ex, 8.6, 3.2), _blob_at(ex, 12.3, 6.3)
    assert deep.kind == "fixture" and deep.reason.startswith("deep"), deep.reason
    assert shallow.kind == "shelf" and "one-sided" in shallow.reason, shallow.reason
    assert column.kind == "fixture" and column.reason.startswith("squarish"), column.reason
    assert _blob_at(ex, 6.0, 10.5).kind == "shelf"


def test_round_outline_is_a_fixture_whatever_its_neighbours():
    """A 1.3 m disc (a round table) is a fixture by its roundness, even 0.8 m beside a 1.5 x 0.6 m bookcase
    (which stays a shelf); a 1.3 m square in the same place would be a shelf by its row."""
    grid = _slam_room((3.0, 3.0, 3.6, 4.5), discs=((5.05, 3.75, 0.65),))
    ex = extract_shelves(grid)
    disc = _blob_at(ex, 5.05, 3.75)
    assert disc.kind == "fixture" and disc.reason.startswith("round"), disc.reason
    assert _blob_at(ex, 3.3, 3.75).kind == "shelf"


def test_square_outline_is_shelving_only_in_a_row_of_its_size():
    """The bookstore's bookcases: a 1.0 x 0.9 m square outline 0.8 m beside a 1.5 x 0.6 m one, centres on one
    line, is shelving (a row of units); the same square 2.2 m from that unit, or 1.0 m below the 8 m gondola
    (a pallet beside a long gondola), is a fixture."""
    near = _slam_room((3.0, 3.0, 3.6, 4.5), (4.4, 3.3, 5.4, 4.2))
    ex = extract_shelves(near)
    square = _blob_at(ex, 4.9, 3.75)
    assert square.kind == "shelf" and "in a row" in square.reason, square.reason
    assert _blob_at(ex, 3.3, 3.75).kind == "shelf"
    far = _slam_room((3.0, 3.0, 3.6, 4.5), (5.8, 3.3, 6.8, 4.2), (5.5, 8.1, 6.5, 9.0))
    ex = extract_shelves(far)
    for x, y in ((6.3, 3.75), (6.0, 8.5)):
        blob = _blob_at(ex, x, y)
        assert blob.kind == "fixture" and blob.reason.startswith("deep"), blob.reason


def test_small_outlines_are_shelves_keeps_the_old_rule():
    """``small_outlines_are_shelves = true``: every short free-standing outline is a shelf (the disc still is a
    fixture by its roundness); the same maps drawn filled keep the drawn-plan rules (short: fixture)."""
    grid = _slam_room((3.0, 3.0, 4.2, 4.0), (12.0, 6.0, 12.65, 6.65), discs=((8.0, 5.0, 0.65),))
    ex = extract_shelves(grid, ShelfParams(small_outlines_are_shelves=True))
    assert _blob_at(ex, 3.6, 3.5).kind == "shelf" and _blob_at(ex, 12.3, 6.3).kind == "shelf"
    assert _blob_at(ex, 8.0, 5.0).kind == "fixture"


def test_outline_rule_params_are_validated_and_read_from_toml(tmp_path):
    """Out-of-range values are refused with the field named; a ``[shelves]`` table sets them."""
    for bad in (
        {"unit_min_aspect": 0.5},
        {"row_max_ratio": 0.9},
        {"round_max_fill": 1.2},
        {"round_min_solidity": -0.1},
        {"unit_max_depth_m": 0.0},
        {"row_gap_m": -1.0},
    ):
        with pytest.raises(ConfigError, match=next(iter(bad))):
            ShelfParams(**bad)
    toml = tmp_path / "store.toml"
    toml.write_text("[shelves]\nunit_max_depth_m = 0.6\nrow_gap_m = 1.0\nsmall_outlines_are_shelves = true\n")
    p = params_from_config(ShelfParams, toml, "shelves")
    assert (p.unit_max_depth_m, p.row_gap_m, p.small_outlines_are_shelves) == (0.6, 1.0, True)
