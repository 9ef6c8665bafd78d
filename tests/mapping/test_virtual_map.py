from pathlib import Path

import numpy as np
import pytest

from retailmap.catalog import Catalog, Department, Product
from retailmap.mapping.virtual_map import PlacedDetection, VirtualMapParams, build_virtual_map


def _cat():
    d = (Department("a", "A", "#ff0000"),)
    p = (Product("wide", "wide", "", 0.4, 0.3, ("a",)), Product("narrow", "narrow", "", 0.1, 0.2, ("a",)))
    return Catalog(Path("."), d, p)


def _det(side, along, probs, level=0):
    return PlacedDetection(side, along, level, np.array([along, 1.0]), np.asarray(probs, float))


def test_repeated_observations_merge_and_average():
    """Three sightings of one product merge: probabilities summed and renormalized, centre averaged."""
    dets = [_det(0, 1.00, [0.8, 0.2]), _det(0, 1.06, [0.6, 0.4]), _det(0, 0.97, [0.7, 0.3])]
    (obj,) = build_virtual_map(dets, _cat())
    assert obj.observations == 3
    assert obj.along_m == pytest.approx(1.01)
    np.testing.assert_allclose(obj.probs, [0.7, 0.3])
    assert obj.half_width_m == pytest.approx(0.2)  # full-size model of its most likely product


def test_neighbours_sides_and_levels_stay_apart():
    """Adjacent products, other sides and other levels are different objects; singletons are dropped."""
    dets = [
        _det(0, 1.0, [0, 1]),
        _det(0, 1.0, [0, 1]),
        _det(0, 1.1, [0, 1]),
        _det(0, 1.1, [0, 1]),  # narrow products 0.1 m apart: neighbours
        _det(1, 1.0, [0, 1]),
        _det(1, 1.0, [0, 1]),
        _det(0, 1.0, [0, 1], level=1),
        _det(0, 1.0, [0, 1], level=1),
        _det(0, 3.0, [1, 0]),  # seen once
    ]
    objs = build_virtual_map(dets, _cat())
    assert sorted((o.side_id, o.level, round(o.along_m, 2)) for o in objs) == [
        (0, 0, 1.0),
        (0, 0, 1.1),
        (0, 1, 1.0),
        (1, 0, 1.0),
    ]
    assert [o.id for o in objs] == list(range(4))
    assert len(build_virtual_map(dets, _cat(), VirtualMapParams(min_observations=1))) == 5
