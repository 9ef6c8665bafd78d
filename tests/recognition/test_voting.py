import dataclasses

import numpy as np
import pytest

from retailmap.recognition import recognize, recognize_frame
from retailmap.recognition.library import TemplateLibrary
from retailmap.recognition.nbnn import Matches
from retailmap.recognition.params import RecognitionParams
from retailmap.recognition.voting import HeatMaps, detections, heat_maps

from .synth import PARAMS, canvas, face_at_scale, paste


def _tiny_library(n_classes=2) -> TemplateLibrary:
    return TemplateLibrary(
        product_ids=tuple(f"c{i}" for i in range(n_classes)),
        descriptors=np.zeros((n_classes, 128), np.float32),
        labels=np.arange(n_classes, dtype=np.int32),
        offsets=np.array([[10.0, -5.0]] * n_classes, np.float32),
        scale_index=np.zeros(n_classes, np.int16),
        dist=np.full(n_classes, 0.05, np.float32),
        boxes_px=np.full((n_classes, 1, 2), 40.0, np.float32),
        scales=(1.0,),
        pixels_per_metre=None,
        key="t",
    )


def test_heat_is_blurred_impulses_with_peak_weight():
    """One vote of weight w at p + v gives a heat maximum of ~w at the cell of p + v."""
    lib = _tiny_library(1)
    params = RecognitionParams(sigma_px=8.0, heat_cell_px=4, vote_floor=0.0)  # one light vote: keep its map
    pos = np.array([[50.0, 45.0]], np.float32)
    maps = heat_maps(pos, Matches(np.array([0]), np.array([0]), np.array([3.0], np.float32)), lib, (100, 100), params)
    h = maps.heat[0, 0]
    r, c = np.unravel_index(np.argmax(h), h.shape)
    assert (r, c) == (40 // 4, 60 // 4)
    assert h.max() == pytest.approx(3.0, rel=0.05)


def test_overlapping_classes_are_one_object():
    """Coincident votes for two classes make ONE detection whose probabilities follow the vote weights."""
    lib = _tiny_library(2)
    params = RecognitionParams(threshold=1.0)
    pos = np.array([[50.0, 45.0]], np.float32)
    m = Matches(np.array([0, 0]), np.array([0, 1]), np.array([3.0, 1.0], np.float32))
    found = detections(heat_maps(pos, m, lib, (100, 100), params), lib, params)
    assert len(found) == 1
    d = found[0]
    assert d.label == "c0" and dict(d.probs) == pytest.approx({"c0": 0.75, "c1": 0.25}, rel=0.02)
    assert d.centre == pytest.approx((60.0, 40.0), abs=2.5) and (d.w, d.h) == (40.0, 40.0)


@pytest.mark.parametrize("centre", [(150, 110), (163, 117)])
def test_pasted_product_found_at_its_place(synth_library, centre):
    """A product pasted at the library scale is found within 4 px, with the right label, probs summing to 1."""
    img = paste(canvas(), face_at_scale(2), centre)
    found = recognize(img, synth_library, PARAMS)
    assert found, "no detection"
    d = found[0]
    assert d.label == "p2"
    assert np.hypot(d.centre[0] - centre[0], d.centre[1] - centre[1]) < 4.0
    assert sum(p for _, p in d.probs) == pytest.approx(1.0)
    assert (d.w, d.h) == pytest.approx((80, 120), abs=1)
    assert len(found) == 1  # nothing else in the noise above the threshold


def test_brightness_change_is_harmless(synth_library):
    """A global brightness change (+25 grey levels) keeps the label and the position within 4 px."""
    img = paste(canvas(seed=3), face_at_scale(3), (160, 120))
    brighter = np.clip(img.astype(int) + 25, 0, 255).astype(np.uint8)
    for im in (img, brighter):
        d = recognize(im, synth_library, PARAMS)[0]
        assert d.label == "p3" and np.hypot(d.centre[0] - 160, d.centre[1] - 120) < 4.0


def test_two_products_two_detections(synth_library):
    """Two different products side by side give exactly two detections, each at its place with its label."""
    img = paste(paste(canvas(), face_at_scale(1), (70, 110)), face_at_scale(3), (230, 120))
    found = recognize(img, synth_library, PARAMS)
    assert len(found) == 2
    got = sorted((round(d.centre[0]), d.label) for d in found)
    assert [g[1] for g in got] == ["p1", "p3"]
    assert abs(got[0][0] - 70) < 4 and abs(got[1][0] - 230) < 4


def test_local_nbnn_and_nbnn_agree_on_tiny_case(synth_library):
    """NBNN (per-class exact indexes) and Local NBNN find the same product at the same place; only NBNN
    gives every class votes from every descriptor."""
    img = paste(canvas(seed=5), face_at_scale(1), (160, 120))
    nb = dataclasses.replace(PARAMS, method="nbnn", backend="exact")
    a = recognize_frame(img, synth_library, PARAMS)
    b = recognize_frame(img, synth_library, nb)
    assert a.detections[0].label == b.detections[0].label == "p1"
    assert np.hypot(*np.subtract(a.detections[0].centre, b.detections[0].centre)) < 4.0
    assert len(b.maps.classes) == 3


def test_blank_frame_has_no_detection(synth_library):
    """A noise-only frame yields no detection above the default threshold."""
    assert recognize(canvas(seed=9), synth_library, PARAMS) == []


def _floor_case():
    """Votes at one place: class 0 strong (12), 1 medium (6), 2 weak (4), 3 weak inside + strong outside."""
    lib = _tiny_library(5)
    pos = np.array([[50.0, 45.0], [500.0, 45.0]], np.float32)  # the second lands outside a 100 x 100 frame
    q = np.array([0, 0, 0, 0, 0, 0, 1])
    nb = np.array([0, 0, 0, 1, 2, 3, 3])
    w = np.array([4.0, 4.0, 4.0, 6.0, 4.0, 4.9, 20.0], np.float32)
    return lib, pos, Matches(q, nb, w)


def test_vote_floor_prunes_exactly_the_light_classes():
    """Classes whose summed in-frame vote weight is below vote_floor x threshold get no map; the rest keep
    the maps they have without pruning (out-of-frame votes do not count towards the weight)."""
    lib, pos, m = _floor_case()
    full = heat_maps(pos, m, lib, (100, 100), RecognitionParams(threshold=10.0, vote_floor=0.0))
    pruned = heat_maps(pos, m, lib, (100, 100), RecognitionParams(threshold=10.0, vote_floor=0.5))
    assert full.classes.tolist() == [0, 1, 2, 3]
    assert pruned.classes.tolist() == [0, 1]  # 4 < 5 and 4.9 < 5 (the 20 falls outside the frame)
    np.testing.assert_array_equal(pruned.heat, full.heat[:2])
    edge = heat_maps(pos, m, lib, (100, 100), RecognitionParams(threshold=10.0, vote_floor=0.4))
    assert edge.classes.tolist() == [0, 1, 2, 3]  # exactly at the floor (4.0) is kept


def test_vote_floor_keeps_the_detections():
    """Pruning leaves the detection's place, label, box and score as they are; only the pruned classes leave
    its probabilities, the others renormalized."""
    lib, pos, m = _floor_case()
    base = RecognitionParams(threshold=10.0, vote_floor=0.0)
    (a,) = detections(heat_maps(pos, m, lib, (100, 100), base), lib, base)
    p = dataclasses.replace(base, vote_floor=0.5)
    (b,) = detections(heat_maps(pos, m, lib, (100, 100), p), lib, p)
    assert (a.x, a.y, a.w, a.h, a.label, a.score) == (b.x, b.y, b.w, b.h, b.label, b.score)
    assert b.label == "c0" and a.score == pytest.approx(12.0, rel=0.05)
    assert {k for k, _ in a.probs} == {"c0", "c1", "c2", "c3"} and {k for k, _ in b.probs} == {"c0", "c1"}
    assert dict(b.probs)["c0"] == pytest.approx(dict(a.probs)["c0"] / (dict(a.probs)["c0"] + dict(a.probs)["c1"]))


def test_vote_floor_keeps_detections_on_pasted_products(synth_library):
    """On a frame with two pasted products the default floor and no floor give the same detections."""
    img = paste(paste(canvas(seed=4), face_at_scale(1), (70, 110)), face_at_scale(3), (230, 120))
    got = [recognize(img, synth_library, dataclasses.replace(PARAMS, vote_floor=f)) for f in (0.0, 0.25, 0.9)]
    key = [[(d.label, d.x, d.y, d.score) for d in found] for found in got]
    assert len(key[0]) == 2 and key[0] == key[1] == key[2]


def test_no_votes_no_maps():
    """Without matches there are no maps and no detections (and no blur of an empty stack)."""
    lib = _tiny_library(2)
    params = RecognitionParams()
    empty = Matches(np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0, np.float32))
    maps = heat_maps(np.zeros((0, 2), np.float32), empty, lib, (100, 100), params)
    assert maps.heat.shape == (0, 1, 25, 25) and detections(maps, lib, params) == []


def test_small_views_need_their_share_of_the_threshold():
    """With ``threshold_small_px`` a peak of a view h px high needs threshold x h / threshold_small_px.

    Only for photos (``scale_invariant``): robot frames keep one threshold. At a pyramid level f the view's
    height in the photo is h / f, so a level 0.5 asks the full threshold of the same 40 px view.
    """
    lib = _tiny_library(1)  # one view, 40 px high
    heat = np.zeros((1, 1, 25, 25), np.float32)
    heat[0, 0, 12, 12] = 0.7
    maps = HeatMaps(np.array([0]), heat, 4)
    photo = RecognitionParams(threshold=1.0, scale_invariant=True, threshold_small_px=80.0)  # 40 px: needs 0.5
    found = detections(maps, lib, photo)
    assert len(found) == 1 and found[0].score == pytest.approx(0.7)
    assert detections(maps, lib, dataclasses.replace(photo, threshold_small_px=0.0)) == []
    assert detections(maps, lib, dataclasses.replace(photo, scale_invariant=False)) == []
    assert detections(maps, lib, photo, level=0.5) == []  # 40 px at level 0.5: an 80 px product
    assert detections(maps, lib, dataclasses.replace(photo, threshold_small_px=56.0)) == []  # needs 0.714 > 0.7


def test_an_enlarged_level_asks_every_view_the_full_threshold():
    """At a pyramid level f > 1 (a shelf of small products enlarged) no view gets the small-view share.

    The share makes up for products narrower than a descriptor window at the photo's scale; enlarged, they are
    not, and the share there admitted mostly products outside the catalog (tuning wide shots).
    """
    lib = _tiny_library(1)  # one view, 40 px high
    heat = np.zeros((1, 1, 25, 25), np.float32)
    heat[0, 0, 12, 12] = 0.7
    maps = HeatMaps(np.array([0]), heat, 4)
    photo = RecognitionParams(threshold=1.0, scale_invariant=True, threshold_small_px=80.0)
    assert len(detections(maps, lib, photo, level=1.0)) == 1  # 40 px at the photo's scale: needs 0.5
    assert detections(maps, lib, photo, level=1.5) == []  # enlarged: needs the full 1.0
    heat[0, 0, 12, 12] = 1.2
    assert len(detections(maps, lib, photo, level=1.5)) == 1
