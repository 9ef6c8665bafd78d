"""One template's homography to a box: the fitted outline, inlier coverage, implausible views refused."""

from __future__ import annotations

import cv2
import numpy as np

from retailmap.recognition.homography import COVERAGE_GRID, Fit, coverage, fit
from retailmap.recognition.params import RecognitionParams

from .synth import face_at_scale

PARAMS = RecognitionParams(verify_top=3)


def _features(img: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    kps, desc = cv2.SIFT.create().detectAndCompute(cv2.cvtColor(img, cv2.COLOR_BGR2GRAY), None)
    return np.array([k.pt for k in kps], np.float32).reshape(-1, 2), np.asarray(desc, np.float32)


def _template() -> np.ndarray:
    return cv2.resize(face_at_scale(2), None, fx=2.0, fy=2.0, interpolation=cv2.INTER_LINEAR)


def _warped(tmpl: np.ndarray, hom: np.ndarray, size: tuple[int, int] = (400, 360)) -> np.ndarray:
    return np.asarray(cv2.warpPerspective(tmpl, hom, size, borderValue=(120, 120, 120)), np.uint8)


def test_fit_recovers_the_outline_of_a_known_homography():
    """A template shifted, scaled 0.8x and slightly sheared gets its true outline back within a few pixels."""
    tmpl = _template()
    h, w = tmpl.shape[:2]
    hom = np.array([[0.8, 0.05, 60.0], [0.0, 0.8, 40.0], [0.0, 0.0, 1.0]])
    t_pts, t_desc = _features(tmpl)
    pts, desc = _features(_warped(tmpl, hom))
    f = fit(t_pts, t_desc, (float(w), float(h)), pts, desc, PARAMS)
    corners = cv2.perspectiveTransform(np.array([[[0, 0], [w, 0], [w, h], [0, h]]], np.float32), hom)[0]
    x0, y0 = corners.min(axis=0)
    x1, y1 = corners.max(axis=0)
    assert f.inliers >= 20 and f.box is not None and f.hom is not None
    assert np.allclose(f.box, (x0, y0, x1 - x0, y1 - y0), atol=3.0)
    assert f.coverage > 0.5


def test_fit_refuses_an_implausible_view_and_too_few_features():
    """An outline squashed 4x on one axis is no product view (no box); an empty box gives no fit at all."""
    tmpl = _template()
    h, w = tmpl.shape[:2]
    t_pts, t_desc = _features(tmpl)
    squash = np.array([[1.0, 0.0, 20.0], [0.0, 0.25, 20.0], [0.0, 0.0, 1.0]])
    pts, desc = _features(_warped(tmpl, squash))
    f = fit(t_pts, t_desc, (float(w), float(h)), pts, desc, PARAMS)
    assert f.box is None and f.hom is None
    assert fit(t_pts, t_desc, (float(w), float(h)), pts[:1], desc[:1], PARAMS) == Fit(0, 0, None)


def test_coverage_counts_grid_cells_holding_an_inlier():
    """Inliers in one of the grid's cells that hold keypoints cover 1 / (cells with keypoints) of the product."""
    rows, cols = COVERAGE_GRID
    size = (40.0 * cols, 60.0 * rows)
    centres = np.array([[40.0 * c + 20, 60.0 * r + 30] for r in range(rows) for c in range(cols)], np.float32)
    inlier = np.zeros(len(centres), bool)
    assert coverage(centres, inlier, size) == 0.0
    inlier[0] = True
    assert coverage(centres, inlier, size) == 1.0 / (rows * cols)
    assert coverage(centres, np.ones(len(centres), bool), size) == 1.0
    assert coverage(centres[:0], inlier[:0], size) == 0.0
