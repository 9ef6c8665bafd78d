"""Shelf scenes: seeded, boxes where the products are, size bands per kind, a disjoint tuning / held-out split."""

from __future__ import annotations

import numpy as np
import pytest

from retailmap.recognition.scene_score import OpenSetScore, band_of
from retailmap.recognition.scenes import shelf_scene, split_products

from .synth import pack_image


@pytest.fixture(scope="module")
def faces():
    return {f"p{s}": pack_image(s) for s in range(1, 9)}


def test_same_seed_same_scene_and_boxes_in_band(faces):
    """A seed gives the same photo; every kind's product heights lie in its band (5 % slack for perspective)."""
    cat, other = [f"p{s}" for s in range(1, 7)], ["p7", "p8"]
    a = shelf_scene(faces, cat, other, "wide", 3)
    b = shelf_scene(faces, cat, other, "wide", 3)
    assert np.array_equal(a.image, b.image) and a.boxes == b.boxes
    assert not np.array_equal(a.image, shelf_scene(faces, cat, other, "wide", 4).image)
    for kind, (lo, hi), count in (("wide", (60, 110), (25, 60)), ("close", (390, 470), (1, 6))):
        s = shelf_scene(faces, cat, other, kind, 5, size=(600, 800) if kind == "close" else (480, 640))
        full = [x for x in s.boxes if x.full]
        assert count[0] <= len(s.boxes) <= count[1]
        assert full and all(0.9 * lo * 0.95 <= x.h <= hi * 1.05 for x in full)
        assert all(x.x >= 0 and x.y >= 0 and x.x + x.w <= s.image.shape[1] for x in full)
    assert any(not x.in_catalog for x in a.boxes) and all(x.in_catalog == (x.product_id in cat) for x in a.boxes)


def test_product_split_is_disjoint():
    """Tuning and held-out products never overlap; a quarter of each half is outside the catalog."""
    ids = [f"p{i:02d}" for i in range(31)]
    sp = split_products(ids)
    tuning = set(sp.tuning_catalog) | set(sp.tuning_others)
    held = set(sp.held_catalog) | set(sp.held_others)
    assert not tuning & held and tuning | held == set(ids)
    assert set(sp.catalog) == set(sp.tuning_catalog) | set(sp.held_catalog)
    assert not set(sp.catalog) & (set(sp.tuning_others) | set(sp.held_others))
    assert len(sp.tuning_others) == 4 and len(sp.held_others) == 3


def test_open_set_score_counts(faces):
    """Right, wrong, out-of-catalog and unknown detections land in the right counters."""
    from retailmap.recognition import Detection
    from retailmap.recognition.scenes import SceneBox

    truth = [SceneBox(0, 0, 50, 80, "a", True, True), SceneBox(60, 0, 50, 80, "z", False, True)]

    def det(x, label, unknown=False):
        return Detection(x - 5, 35, 10, 10, label, 1.0, (("a", 1.0),), unknown=unknown)

    sc = OpenSetScore()
    sc.add([det(25, "a"), det(85, "a")], truth)
    assert (sc.tp, sc.fp, sc.others_labelled, sc.recall) == (1, 1, 1, 1.0)
    sc2 = OpenSetScore()
    sc2.add([det(25, None, True), det(85, None, True), det(200, None, True)], truth)
    assert sc2.called_unknown_rate == 1.0 and sc2.others_unknown == 1 and sc2.unknown_background == 1
    assert sc2.precision == 1.0 and sc2.recall == 0.0 and band_of(80) == 0 and band_of(470) == 2
