"""Sparse verification: inlier counts re-weight a detection's candidate classes; off by default; cached."""

from __future__ import annotations

import dataclasses

import cv2
import numpy as np

from retailmap.recognition import Detection, build_library
from retailmap.recognition.params import UNKNOWN_SCALE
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
    (out,) = verify(img, [det], lib.product_ids, lib.sparse, VERIFY)
    assert out.label == "p3" and out.probs[0][0] == "p3"
    assert abs(sum(p for _, p in out.probs) - 1.0) < 1e-9
    assert (out.x, out.y, out.w, out.h) == (det.x, det.y, det.w, det.h)
    img1, det1 = _scene(1)
    (kept,) = verify(img1, [det1], lib.product_ids, lib.sparse, VERIFY)
    assert kept.label == "p1" and kept.probs[0][1] > 0.5


def test_off_by_default_for_frames_and_on_for_photos(synth_library):
    """Robot-mode defaults build no sparse features and leave detections untouched; the photo preset verifies."""
    assert PARAMS.verify_top == 0 and len(synth_library.sparse.template_class) == 0
    img, det = _scene(3)
    assert verify(img, [det], synth_library.product_ids, synth_library.sparse, PARAMS) == [det]
    assert UNKNOWN_SCALE["verify_top"] >= 1


def test_sparse_features_survive_the_cache(synth_catalog, tmp_path):
    """A cached library with verification reads back the same sparse features (and a different key)."""
    a = build_library(synth_catalog, VERIFY, pixels_per_metre=PPM, cache_dir=tmp_path)
    b = build_library(synth_catalog, VERIFY, pixels_per_metre=PPM, cache_dir=tmp_path)
    assert b.cache_file is not None and b.cache_file == a.cache_file
    np.testing.assert_array_equal(a.sparse.descriptors, b.sparse.descriptors)
    np.testing.assert_array_equal(a.sparse.template_class, b.sparse.template_class)
    plain = build_library(synth_catalog, PARAMS, pixels_per_metre=PPM, cache_dir=tmp_path)
    assert plain.key != a.key
