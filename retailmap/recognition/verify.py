"""Geometric verification of a detection's top candidate classes with sparse SIFT + RANSAC homographies.

Dense votes are robust to clutter but tell apart variants of one brand (same print layout, different text or a
small emblem) poorly: the right class is then usually 2nd or 3rd. A homography fitted to distinctive sparse
SIFT matches between the product's template and the detection's box is a strict, complementary check, so each
detection's top ``verify_top`` classes are re-weighted by their inlier counts.
"""

from __future__ import annotations

import cv2
import numpy as np
from numpy.typing import NDArray

from .dense_sift import to_gray
from .params import RecognitionParams
from .records import Detection, SparseFeatures

_SIFT: list[cv2.SIFT] = []


def _sift() -> cv2.SIFT:
    if not _SIFT:
        _SIFT.append(cv2.SIFT.create())
    return _SIFT[0]


def sparse_features(crops: list[tuple[int, NDArray[np.uint8]]]) -> SparseFeatures:
    """Detect and describe SIFT keypoints on each ``(class, template crop)``."""
    pts, desc, tmpl, cls = [], [], [], []
    for t, (c, crop) in enumerate(crops):
        kps, d = _sift().detectAndCompute(to_gray(crop), None)
        cls.append(c)
        if d is None:
            continue
        pts.append(np.array([k.pt for k in kps], np.float32).reshape(-1, 2))
        desc.append(d.astype(np.float32))
        tmpl.append(np.full(len(d), t, np.int32))
    if not pts:
        return SparseFeatures.empty()
    return SparseFeatures(np.concatenate(pts), np.concatenate(desc), np.concatenate(tmpl), np.array(cls, np.int32))


def inliers(
    template_pts: NDArray[np.float32],
    template_desc: NDArray[np.float32],
    pts: NDArray[np.float32],
    desc: NDArray[np.float32],
    params: RecognitionParams,
) -> int:
    """Return the RANSAC homography inliers among ratio-test matches of a template's features to ``desc``."""
    if len(template_desc) < 4 or len(desc) < 2:
        return 0
    pairs = cv2.BFMatcher(cv2.NORM_L2).knnMatch(template_desc, desc, k=2)
    good = [p[0] for p in pairs if len(p) == 2 and p[0].distance < params.verify_ratio * p[1].distance]
    if len(good) < 4:
        return 0
    src = template_pts[[m.queryIdx for m in good]]
    dst = pts[[m.trainIdx for m in good]]
    hom, mask = cv2.findHomography(src, dst, cv2.RANSAC, params.verify_ransac_px)
    return 0 if hom is None else int(mask.sum())


def verify(
    image: NDArray[np.uint8],
    found: list[Detection],
    product_ids: tuple[str, ...],
    sparse: SparseFeatures,
    params: RecognitionParams,
) -> list[Detection]:
    """Re-weight the top ``params.verify_top`` classes of every detection by homography inliers.

    Notes
    -----
    For a detection with probabilities p_S, SIFT keypoints are found in its box enlarged by ``verify_margin``
    on each side; class S among the top ``verify_top`` gets n_S = the most RANSAC inliers of any of its
    templates, and p'_S proportional to p_S (1 + n_S) (other classes keep p_S), renormalised: the inliers act
    as an independent likelihood factor, so a class without geometric support keeps its vote-based rank
    relative to the others and a well-supported runner-up can overtake.
    """
    if params.verify_top < 1 or not found or len(sparse.template_class) == 0:
        return found
    index = {pid: c for c, pid in enumerate(product_ids)}
    gray = to_gray(image)
    out = []
    for d in found:
        mx, my = params.verify_margin * d.w, params.verify_margin * d.h
        x0, y0 = max(0, int(d.x - mx)), max(0, int(d.y - my))
        x1, y1 = min(gray.shape[1], int(np.ceil(d.x + d.w + mx))), min(gray.shape[0], int(np.ceil(d.y + d.h + my)))
        if x1 - x0 < 8 or y1 - y0 < 8:
            out.append(d)
            continue
        kps, desc = _sift().detectAndCompute(gray[y0:y1, x0:x1], None)
        if desc is None:
            out.append(d)
            continue
        pts = np.array([k.pt for k in kps], np.float32).reshape(-1, 2)
        fdesc = np.asarray(desc, np.float32)
        probs = dict(d.probs)
        for pid, _ in d.probs[: params.verify_top]:
            best = 0
            for t in np.flatnonzero(sparse.template_class == index[pid]):
                rows = sparse.template == t
                best = max(best, inliers(sparse.points[rows], sparse.descriptors[rows], pts, fdesc, params))
            probs[pid] *= 1.0 + best
        total = sum(probs.values())
        ranked = tuple(sorted(((k, v / total) for k, v in probs.items()), key=lambda kv: -kv[1]))
        out.append(Detection(d.x, d.y, d.w, d.h, ranked[0][0], d.score, ranked))
    return out
