"""Sparse verification: inlier counts re-weight a detection's candidate classes; off by default; cached."""

from __future__ import annotations

import dataclasses

import cv2
import numpy as np

from retailmap.recognition import Detection, build_library
from retailmap.recognition.photo_preset import PHOTO_PRESET
from retailmap.recognition.verify import verify

from .synth import PARAMS, PPM, face_at_scale

VERIFY = dataclasses.replace(PARAMS, verify_top=3)


def _scene(seed: int) -> tuple[np.ndarray, Detection]:
    """Product ``p<seed>`` pasted at 2x frame scale on grey; a detection box around it that says p1 first."""
    face = cv2.resize(face_at_scale(seed), None, fx=2.0, fy=2.0, interpolation=cv2.INTER_LINEAR)
    img = np.full((360, 320, 3), 120, np.uint8)
    h, w = face.shape[:2]
    img[60 : 60 + h, 80 : 80 + w] = face
    probs = (("p1", 0.5), ("p2", 0.3), ("p3", 0.2))
    return img, Detection(80.0, 60.0, float(w), float(h), "p1", 50.0, probs)


def test_verification_promotes_the_class_the_geometry_supports(synth_catalog):
    """With p1 voted first on an image of p3, the homography inliers of p3 make it the label; probs sum to 1."""
    lib = build_library(synth_catalog, VERIFY, pixels_per_metre=PPM, cache=False)
    assert len(lib.sparse.template_class) == 3 and len(lib.sparse.points) > 20
    img, det = _scene(3)
    (out,) = verify(img, [det], lib, VERIFY)
    assert out.label == "p3" and out.probs[0][0] == "p3"
    assert abs(sum(p for _, p in out.probs) - 1.0) < 1e-9
    assert np.allclose((out.x, out.y, out.w, out.h), (det.x, det.y, det.w, det.h), atol=4.0)  # the true outline
    loose = dataclasses.replace(det, x=det.x + 25, y=det.y - 20, w=0.8 * det.w, h=0.8 * det.h)
    (fitted,) = verify(img, [loose], lib, VERIFY)  # a box off by 20-50 px is fitted to the product's outline
    assert fitted.label == "p3"
    assert np.allclose((fitted.x, fitted.y, fitted.w, fitted.h), (det.x, det.y, det.w, det.h), atol=4.0)
    img1, det1 = _scene(1)
    (kept,) = verify(img1, [det1], lib, VERIFY)
    assert kept.label == "p1" and kept.probs[0][1] > 0.5


def test_off_by_default_for_frames_and_on_for_photos(synth_library):
    """Robot-mode defaults build no sparse features and leave detections untouched; the photo preset verifies."""
    assert PARAMS.verify_top == 0 and len(synth_library.sparse.template_class) == 0
    img, det = _scene(3)
    assert verify(img, [det], synth_library, PARAMS) == [det]
    assert PHOTO_PRESET["verify_top"] >= 1


def test_sparse_features_survive_the_cache(synth_catalog, tmp_path):
    """A cached library with verification reads back the same sparse features (and a different key)."""
    a = build_library(synth_catalog, VERIFY, pixels_per_metre=PPM, cache_dir=tmp_path)
    b = build_library(synth_catalog, VERIFY, pixels_per_metre=PPM, cache_dir=tmp_path)
    assert b.cache_file is not None and b.cache_file == a.cache_file
    np.testing.assert_array_equal(a.sparse.descriptors, b.sparse.descriptors)
    np.testing.assert_array_equal(a.sparse.template_class, b.sparse.template_class)
    plain = build_library(synth_catalog, PARAMS, pixels_per_metre=PPM, cache_dir=tmp_path)
    assert plain.key != a.key


def test_extra_candidate_found_by_sparse_matches(synth_catalog):
    """A product the votes left out of a detection's classes is added by its sparse matches and wins."""
    params = dataclasses.replace(VERIFY, verify_top=1, verify_extra=1)
    lib = build_library(synth_catalog, params, pixels_per_metre=PPM, cache=False)
    img, det = _scene(3)
    det = dataclasses.replace(det, probs=(("p1", 0.7), ("p2", 0.3)))
    (out,) = verify(img, [det], lib, params)
    assert out.label == "p3" and len(out.probs) <= params.top_k
    assert abs(sum(p for _, p in out.probs) - 1.0) < 1e-9
    (without,) = verify(img, [det], lib, dataclasses.replace(params, verify_extra=0))
    assert without.label == "p1" and "p3" not in dict(without.probs)


def test_match_counts_favour_the_pictured_product(synth_catalog):
    """The class-aware ratio test gives the pictured product the most sparse matches."""
    from retailmap.recognition.verify import _sift, match_counts

    lib = build_library(synth_catalog, VERIFY, pixels_per_metre=PPM, cache=False)
    for seed in (1, 2, 3):
        img, _ = _scene(seed)
        _, desc = _sift().detectAndCompute(cv2.cvtColor(img, cv2.COLOR_BGR2GRAY), None)
        counts = match_counts(np.asarray(desc, np.float32), lib, VERIFY)
        assert lib.product_ids[int(np.argmax(counts))] == f"p{seed}" and counts.sum() > 0
