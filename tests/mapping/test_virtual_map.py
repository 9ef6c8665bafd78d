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
    # sides stand 1 m apart in the map
    return PlacedDetection(side, along, level, np.array([along, 1.0 + side]), np.asarray(probs, float))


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


def _acc_dets(side, along, probs, n, level=0, y=1.0):
    return [PlacedDetection(side, along, level, np.array([along, y]), np.asarray(probs, float))] * n


def test_one_product_split_by_noise_is_consolidated():
    """Two clusters of one product 0.04 m apart (0.4 of its width) become one object; its stronger cluster
    keeps its centre weight, probabilities add up."""
    dets = _acc_dets(0, 1.00, [0, 1], 6) + _acc_dets(0, 1.04, [0, 1], 2)
    (obj,) = build_virtual_map(dets, _cat(), VirtualMapParams(merge_fraction=0.2))
    assert obj.observations == 8
    assert obj.along_m == pytest.approx(1.01)
    off = build_virtual_map(dets, _cat(), VirtualMapParams(merge_fraction=0.2, consolidate_fraction=0))
    assert len(off) == 2


def test_consolidation_keeps_neighbouring_facings_and_other_products():
    """Facings a full width apart, other products and other levels are never consolidated."""
    dets = (
        _acc_dets(0, 1.0, [0, 1], 3)
        + _acc_dets(0, 1.1, [0, 1], 3)  # the next facing of the same product
        + _acc_dets(0, 1.45, [1, 0], 3)
        + _acc_dets(0, 1.48, [0, 1], 3)  # another product 0.03 m away
        + _acc_dets(0, 1.0, [0, 1], 3, level=1)
    )
    objs = build_virtual_map(dets, _cat(), VirtualMapParams(merge_fraction=0.1))
    assert len(objs) == 5


def test_objects_on_two_sides_are_never_consolidated():
    """A product near a corner seen on both sides stays two objects: nothing tells which side it stands on."""
    dets = _acc_dets(3, 2.00, [0, 1], 7, y=1.0) + _acc_dets(4, 0.10, [0, 1], 2, y=1.0)
    dets[-1] = PlacedDetection(4, 0.10, 0, np.array([2.03, 1.02]), np.array([0.0, 1.0]))
    dets[-2] = dets[-1]
    objs = build_virtual_map(dets, _cat())
    assert sorted((o.side_id, o.observations) for o in objs) == [(3, 7), (4, 2)]


def test_objects_centred_past_the_end_of_their_side_are_dropped():
    """Detections past a side's end are averaged; an object whose centre stays past the end is not kept."""
    narrow = [0.0, 1.0]
    dets = [_det(0, 0.01, narrow), _det(0, -0.02, narrow)]  # centre -0.005: a product at the start, kept
    dets += [_det(0, 2.03, narrow), _det(0, 2.05, narrow)]  # centre 2.04 on a 2 m face: the next side's product
    dets += [_det(1, 2.03, narrow), _det(1, 2.05, narrow)]  # the same on a side 3 m long: kept
    lengths = {0: 2.0, 1: 3.0}
    kept = build_virtual_map(dets, _cat(), VirtualMapParams(off_face_m=0.01), face_lengths=lengths)
    assert [(o.side_id, round(o.along_m, 3)) for o in kept] == [(0, -0.005), (1, 2.04)]
    assert len(build_virtual_map(dets, _cat())) == 3  # no face lengths: nothing dropped
    assert len(build_virtual_map(dets, _cat(), VirtualMapParams(off_face_m=0.05), face_lengths=lengths)) == 3
    with pytest.raises(ValueError, match="off_face_m"):
        VirtualMapParams(off_face_m=-0.1)
