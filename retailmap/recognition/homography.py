"""One template's homography to a detection's box: ratio-test matches, RANSAC, the fitted outline, coverage.

The geometric check behind :mod:`.verify`: a plausible homography from a template's sparse SIFT features to the
box's both counts the product's support (inliers, and how much of the template they cover) and gives the box
the product's outline in the image.
"""

from __future__ import annotations

from typing import NamedTuple

import cv2
import numpy as np
from numpy.typing import NDArray

from .params import RecognitionParams


class Fit(NamedTuple):
    """Best homography of one class's templates to a box: inliers, matches tried, the fitted outline, coverage."""

    inliers: int
    matches: int
    box: tuple[float, float, float, float] | None
    coverage: float = 0.0
    """Share of the template's keypoint-holding cells (:data:`COVERAGE_GRID`) that hold an inlier."""
    hom: NDArray[np.float64] | None = None
    """Template-to-image homography (with ``box``)."""


COVERAGE_GRID = (6, 4)
"""Rows x columns of the template grid of :attr:`Fit.coverage`."""


def coverage(template_pts: NDArray[np.float32], inlier: NDArray[np.bool_], size: tuple[float, float]) -> float:
    """Share of grid cells with template keypoints that hold an inlier (how much of the product is explained).

    A product outside the catalog that shares a brand's logo with a catalog product matches that logo well
    but leaves the rest of the template (flavour picture, text) unexplained.
    """
    if len(template_pts) == 0:
        return 0.0
    rows, cols = COVERAGE_GRID
    r = np.clip((template_pts[:, 1] / max(size[1], 1e-9) * rows).astype(int), 0, rows - 1)
    c = np.clip((template_pts[:, 0] / max(size[0], 1e-9) * cols).astype(int), 0, cols - 1)
    cell = r * cols + c
    held = np.unique(cell)
    hit = np.unique(cell[inlier])
    return float(len(hit) / len(held)) if len(held) else 0.0


def fit(
    template_pts: NDArray[np.float32],
    template_desc: NDArray[np.float32],
    size: tuple[float, float],
    pts: NDArray[np.float32],
    desc: NDArray[np.float32],
    params: RecognitionParams,
) -> Fit:
    """RANSAC homography among ratio-test matches of a template's features to ``desc`` (points ``pts``).

    ``box`` is the bounding box of the template outline ``(0, 0)-size`` through the homography, when at least
    8 matches agree and the outline is a plausible view (convex, no side shrunk or stretched by more than 3x).
    """
    if len(template_desc) < 4 or len(desc) < 2:
        return Fit(0, 0, None)
    pairs = cv2.BFMatcher(cv2.NORM_L2).knnMatch(template_desc, desc, k=2)
    good = [p[0] for p in pairs if len(p) == 2 and p[0].distance < params.verify_ratio * p[1].distance]
    if len(good) < 4:
        return Fit(0, len(good), None)
    src = template_pts[[m.queryIdx for m in good]]
    dst = pts[[m.trainIdx for m in good]]
    found, mask = cv2.findHomography(src, dst, cv2.RANSAC, params.verify_ransac_px)
    if found is None:
        return Fit(0, len(good), None)
    hom = np.asarray(found, np.float64)
    n = int(mask.sum())
    inl = np.zeros(len(template_pts), bool)
    inl[np.array([m.queryIdx for m in good])[mask.ravel() > 0]] = True
    box = _outline(hom, size) if n >= 8 else None
    return Fit(n, len(good), box, coverage(template_pts, inl, size), hom if box is not None else None)


def _outline(hom: NDArray[np.float64], size: tuple[float, float]) -> tuple[float, float, float, float] | None:
    w, h = size
    q = cv2.perspectiveTransform(np.array([[[0, 0], [w, 0], [w, h], [0, h]]], np.float32), hom)[0]
    if not cv2.isContourConvex(q.astype(np.float32)):
        return None
    sides = np.linalg.norm(q - np.roll(q, -1, axis=0), axis=1) / np.array([w, h, w, h])
    if sides.min() <= 0 or sides.max() / sides.min() > 3:
        return None
    x0, y0 = q.min(axis=0)
    x1, y1 = q.max(axis=0)
    return float(x0), float(y0), float(x1 - x0), float(y1 - y0)


def inliers(
    template_pts: NDArray[np.float32],
    template_desc: NDArray[np.float32],
    pts: NDArray[np.float32],
    desc: NDArray[np.float32],
    params: RecognitionParams,
) -> int:
    """Return the RANSAC homography inliers among ratio-test matches of a template's features to ``desc``."""
    return fit(template_pts, template_desc, (1.0, 1.0), pts, desc, params).inliers
