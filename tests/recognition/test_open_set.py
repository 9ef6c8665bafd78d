"""Open set and confidence on real product images: a brand variant outside the catalog is ``unknown``,
catalog products keep their labels, confidences lie in [0, 1] and boxes fit the products."""

from __future__ import annotations

import dataclasses
import logging

import cv2
import numpy as np
import pytest

from retailmap.catalog import load_catalog
from retailmap.recognition import RecognitionParams, build_library, recognize
from retailmap.recognition.appearance import chroma_integral
from retailmap.recognition.confidence import assess
from retailmap.recognition.photo_preset import PHOTO_PRESET
from retailmap.recognition.records import Detection
from retailmap.recognition.scene_score import OpenSetScore
from retailmap.recognition.scenes import shelf_scene
from retailmap.recognition.verify import Checked, box_residual

CATALOG = ("Yoggi-Strawberry-Yoghurt", "Tropicana-Apple-Juice", "Arla-Standard-Milk", "Alpro-Fresh-Soy-Milk")
OUTSIDE = ("Yoggi-Vanilla-Yoghurt",)  # same layout and logo as the catalog's strawberry variant
GREEN = ("Arla-Medium-Fat-Milk",)  # the catalog's red Arla-Standard-Milk carton in green
PARAMS = RecognitionParams(**{**PHOTO_PRESET, "descriptors_per_class": 1500, "vocabulary_size": 64})


@pytest.fixture(scope="module")
def setup(shared_data, tmp_path_factory):
    cat = load_catalog(shared_data / "products/grocery_store")
    faces = {p.id: cv2.imread(str(p.templates[0])) for p in cat.products if p.id in CATALOG + OUTSIDE + GREEN}
    few = dataclasses.replace(cat, products=tuple(p for p in cat.products if p.id in CATALOG))
    return faces, build_library(few, PARAMS, cache_dir=tmp_path_factory.mktemp("cache"))


def test_variant_outside_catalog_is_unknown(setup):
    """On medium and close shelves (seeds 500-502) with the vanilla variant beside catalog products: without
    the open set it always gets the strawberry label; with it, at least a third of its facings are unknown
    while catalog products are called unknown at most 1 time in 10. Confidences are in (0, 1], unknown
    detections have no label, boxes stay in the image."""
    faces, lib = setup
    score, closed = OpenSetScore(), OpenSetScore()
    for kind, seed in (("medium", 500), ("medium", 501), ("close", 502)):
        size = (600, 800) if kind == "close" else (480, 640)
        scene = shelf_scene(faces, CATALOG, OUTSIDE, kind, seed, size=size, other_share=0.4)
        found = recognize(scene.image, lib)
        assert all(0 < d.confidence <= 1 and (d.label is None) == d.unknown for d in found)
        assert all(d.x >= 0 and d.y >= 0 and d.x + d.w <= size[1] + 1e-6 and d.y + d.h <= size[0] + 1e-6 for d in found)
        score.add(found, scene.boxes)
        closed.add(recognize(scene.image, lib, dataclasses.replace(PARAMS, open_set=False)), scene.boxes)
    assert score.others >= 3 and closed.others_labelled_rate >= 0.8 and closed.others_unknown == 0
    assert score.others_unknown >= score.others / 3 and score.others_labelled_rate <= 0.67
    assert score.called_unknown_rate <= 0.1 and score.recall >= 0.8 and score.precision > closed.precision


def test_boxes_fit_products_and_confidence_ranks(setup):
    """Fitted boxes cover their product (IoU >= 0.7 for 90 %); a blank shelf gives no confident detection."""
    faces, lib = setup
    scene = shelf_scene(faces, CATALOG, (), "medium", 510)
    found = [d for d in recognize(scene.image, lib) if not d.unknown]
    ious = []
    for d in found:
        on = [b for b in scene.boxes if b.full and b.contains(*d.centre)]
        if on:
            b = on[0]
            ix = max(0.0, min(d.x + d.w, b.x + b.w) - max(d.x, b.x))
            iy = max(0.0, min(d.y + d.h, b.y + b.h) - max(d.y, b.y))
            ious.append(ix * iy / (d.w * d.h + b.w * b.h - ix * iy))
    assert len(ious) >= 4 and np.mean(np.array(ious) >= 0.7) >= 0.9
    blank = shelf_scene(faces, CATALOG, (), "medium", 511).image
    blank[:] = cv2.GaussianBlur(blank, (0, 0), 40)  # shelf colours, no product texture
    assert all(d.confidence < 0.3 for d in recognize(blank, lib))


def test_first_pass_skips_the_half_level_only_for_small_products(setup, caplog):
    """A wide shot of 60-110 px products skips the image-halved level and finds as many products as without
    the first pass (few with this test's small library); a close shot of 390-470 px products runs it (they
    exceed the library's largest view) and skips the enlarged level (no shelf of small products)."""
    faces, lib = setup
    on = dataclasses.replace(PARAMS, pyramid_first_pass=True)
    off = dataclasses.replace(PARAMS, pyramid_first_pass=False)
    wide = shelf_scene(faces, CATALOG, OUTSIDE, "wide", 520)
    close = shelf_scene(faces, CATALOG, OUTSIDE, "close", 521, size=(600, 800))
    with caplog.at_level(logging.DEBUG, logger="retailmap.recognition.detect"):
        fast, full = OpenSetScore(), OpenSetScore()
        fast.add(recognize(wide.image, lib, on), wide.boxes)
        assert "level 0.50 skipped" in caplog.text
        full.add(recognize(wide.image, lib, off), wide.boxes)
        caplog.clear()
        big = OpenSetScore()
        big.add(recognize(close.image, lib, on), close.boxes)
        assert "level 0.50 skipped" not in caplog.text and "level 1.50 skipped" in caplog.text
    assert sum(b.products for b in fast.bands) >= 15 and fast.recall >= full.recall and fast.tp > 0
    assert fast.precision >= full.precision - 0.05
    assert big.recall >= 0.5


def test_box_colour_tells_a_small_variant_in_other_colours(setup):
    """Wide shots (60-110 px, seeds 530-532) of the catalog's red milk carton beside its green variant: the red
    template stretched over each true box matches the red facings (box residual <= ``unknown_colour_coarse`` for
    at least 95 %) and not the green ones (above it for at least 80 %), the separation the open set relies on
    where products are too small for a homography."""
    faces, lib = setup
    red = lib.product_ids.index("Arla-Standard-Milk")
    templates = np.flatnonzero(lib.sparse.template_class == red)
    same, other = [], []
    for seed in (530, 531, 532):
        scene = shelf_scene(faces, ("Arla-Standard-Milk",), GREEN, "wide", seed, other_share=0.5)
        chroma = chroma_integral(scene.image)
        for b in scene.boxes:
            if b.full:
                d = Detection(b.x, b.y, b.w, b.h, "Arla-Standard-Milk", 1.0, (("Arla-Standard-Milk", 1.0),))
                (same if b.in_catalog else other).append(box_residual(chroma, d, templates, lib))
    bound = PARAMS.unknown_colour_coarse
    assert len(same) >= 10 and len(other) >= 10
    assert np.mean(np.array(same) <= bound) >= 0.95 and np.mean(np.array(other) > bound) >= 0.8


def test_assess_uses_the_box_colour_only_without_a_homography():
    """A label without a plausible homography (``colour`` inf) is unknown when its box residual exceeds
    ``unknown_colour_coarse``; with a homography its residual decides (against ``unknown_colour``, or the coarse
    bound for a box under ``small_product_px`` high) and the box residual is not looked at."""
    d = Detection(10.0, 10.0, 40.0, 80.0, "a", 1.0, (("a", 0.9), ("b", 0.1)))
    bound = PARAMS.unknown_colour_coarse

    def one(colour: float, box: float) -> Detection:
        (out,) = assess([Checked(d, 3, 40, 0.1, colour, box_colour=box)], (200, 200, 3), PARAMS)
        return out

    assert one(float("inf"), bound + 0.01).unknown and one(float("inf"), bound + 0.01).label is None
    assert one(float("inf"), bound - 0.01).label == "a" and one(float("inf"), float("inf")).label == "a"
    assert one(PARAMS.unknown_colour / 2, 1.0).label == "a"
    # the box is 80 px high, under small_product_px: its homography residual also gets the coarse bound
    assert one((PARAMS.unknown_colour + bound) / 2, 0.0).label == "a" and one(bound + 0.01, 0.0).unknown
    big = dataclasses.replace(PARAMS, small_product_px=50.0)  # now it counts as large: the fine bound
    (out,) = assess([Checked(d, 30, 40, 0.5, (PARAMS.unknown_colour + bound) / 2)], (200, 200, 3), big)
    assert out.unknown
