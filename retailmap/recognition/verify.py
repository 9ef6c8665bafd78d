"""Geometric verification of a detection's top candidate classes with sparse SIFT + RANSAC homographies.

Dense votes are robust to clutter but tell apart variants of one brand (same print layout, different text or a
small emblem) poorly: the right class is then usually 2nd or 3rd, sometimes further down. A homography fitted to
distinctive sparse SIFT matches between the product's template and the detection's box is a strict,
complementary check, so each detection's top ``verify_top`` classes, plus the classes the box's sparse features
match most, are re-weighted by their inlier counts.
"""

from __future__ import annotations

import cv2
import numpy as np
from numpy.typing import NDArray

from .dense_sift import to_gray
from .nn import ExactIndex, NNIndex
from .params import RecognitionParams
from .records import Detection, SparseFeatures, TemplateLibrary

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


def sparse_index(library: TemplateLibrary) -> NNIndex:
    """Return the exact index over the templates' sparse descriptors (built once, kept on the library)."""
    if "sparse" not in library.indexes:
        library.indexes["sparse"] = ExactIndex.build(library.sparse.descriptors)
    index: NNIndex = library.indexes["sparse"]
    return index


def match_counts(desc: NDArray[np.float32], library: TemplateLibrary, params: RecognitionParams) -> NDArray[np.int64]:
    """Count, per class, the box keypoints whose nearest template keypoint passes a class-aware ratio test.

    Notes
    -----
    For keypoint descriptor d with nearest template descriptor t_1 (class S) among ``verify_neighbours``, and
    t_o the nearest one of any other class, d votes for S when ||d - t_1|| < ``verify_ratio`` ||d - t_o|| (or
    no other class is among the neighbours). Comparing with another class, not simply the 2nd neighbour, keeps
    the votes of features that repeat within one product's templates.
    """
    counts = np.zeros(library.n_classes, np.int64)
    sp = library.sparse
    if len(desc) == 0 or len(sp.descriptors) == 0:
        return counts
    dist, idx = sparse_index(library).query(desc, params.verify_neighbours)
    cls = sp.template_class[sp.template[idx]]
    other = cls != cls[:, :1]
    has_other = other.any(axis=1)
    d_other = np.where(has_other, dist[np.arange(len(desc)), other.argmax(axis=1)], np.inf)
    good = dist[:, 0] < params.verify_ratio**2 * d_other  # squared distances
    np.add.at(counts, cls[good, 0], 1)
    return counts


def verify(
    image: NDArray[np.uint8], found: list[Detection], library: TemplateLibrary, params: RecognitionParams
) -> list[Detection]:
    """Re-weight each detection's candidate classes by homography inliers.

    Notes
    -----
    For a detection with probabilities p_S, SIFT keypoints are found in its box enlarged by ``verify_margin``
    on each side. The candidates are its top ``verify_top`` classes plus the ``verify_extra`` other classes with
    the most :func:`match_counts`; a candidate outside the detection's kept probabilities gets the smallest kept
    one (its vote share was at most that). Candidate S gets n_S = the most RANSAC inliers of any of its
    templates and p'_S proportional to p_S (1 + n_S)^a with a = ``verify_power`` (other classes keep p_S),
    renormalized: the inliers act as an independent likelihood factor, so a class without geometric support keeps
    its vote-based rank relative to the others and a well-supported one can overtake.
    """
    sp = library.sparse
    if params.verify_top < 1 or not found or len(sp.template_class) == 0:
        return found
    product_ids = library.product_ids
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
        candidates = [pid for pid, _ in d.probs[: params.verify_top]]
        if params.verify_extra:
            counts = match_counts(fdesc, library, params)
            extra = [product_ids[c] for c in np.argsort(-counts, kind="stable") if counts[c] > 0]
            candidates += [pid for pid in extra if pid not in candidates][: params.verify_extra]
        floor = min(probs.values())
        for pid in candidates:
            best = 0
            for t in np.flatnonzero(sp.template_class == index[pid]):
                rows = sp.template == t
                best = max(best, inliers(sp.points[rows], sp.descriptors[rows], pts, fdesc, params))
            probs[pid] = probs.get(pid, floor) * (1.0 + best) ** params.verify_power
        total = sum(probs.values())
        ranked = sorted(((k, v / total) for k, v in probs.items()), key=lambda kv: -kv[1])[: max(params.top_k, 1)]
        norm = sum(v for _, v in ranked)
        top = tuple((k, v / norm) for k, v in ranked)
        out.append(Detection(d.x, d.y, d.w, d.h, top[0][0], d.score, top))
    return out
