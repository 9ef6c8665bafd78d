"""Geometric verification of a detection's top candidate classes with sparse SIFT + RANSAC homographies.

Dense votes are robust to clutter but tell apart variants of one brand (same print layout, different text or a
small emblem) poorly: the right class is then usually 2nd or 3rd, sometimes further down. A homography fitted to
distinctive sparse SIFT matches between the product's template and the detection's box is a strict,
complementary check, so each detection's top ``verify_top`` classes, plus the classes the box's sparse features
match most, are re-weighted by their inlier counts.
"""

from __future__ import annotations

from typing import NamedTuple

import cv2
import numpy as np
from numpy.typing import NDArray

from .appearance import chroma_integral, colour_grid, colour_residual
from .dense_sift import to_gray
from .homography import Fit, fit
from .nn import ExactIndex, NNIndex
from .params import RecognitionParams
from .records import Detection, SparseFeatures, TemplateLibrary

_SIFT: list[cv2.SIFT] = []


def _sift() -> cv2.SIFT:
    if not _SIFT:
        _SIFT.append(cv2.SIFT.create())
    return _SIFT[0]


def sparse_features(crops: list[tuple[int, NDArray[np.uint8], NDArray[np.bool_]]], height_px: float) -> SparseFeatures:
    """Detect and describe SIFT keypoints on each ``(class, template crop, mask)`` resized to ``height_px`` high.

    One working height for every template: a 2,000 px photo and a 200 px web image of a product give about
    the same keypoints, so neither collects more homography inliers for being sharper.
    """
    pts, desc, tmpl, cls, size, colour = [], [], [], [], [], []
    for t, (c, crop, mask) in enumerate(crops):
        f = height_px / crop.shape[0]
        interp = cv2.INTER_AREA if f < 1 else cv2.INTER_LINEAR
        dsize = (max(1, round(crop.shape[1] * f)), max(1, round(height_px)))
        work = np.asarray(cv2.resize(crop, dsize, interpolation=interp), np.uint8)
        wmask = cv2.resize(mask.astype(np.uint8), dsize, interpolation=cv2.INTER_NEAREST) > 0
        kps, d = _sift().detectAndCompute(to_gray(work), None)
        cls.append(c)
        size.append((work.shape[1], work.shape[0]))
        colour.append(colour_grid(work, wmask))
        if d is None:
            continue
        pts.append(np.array([k.pt for k in kps], np.float32).reshape(-1, 2))
        desc.append(d.astype(np.float32))
        tmpl.append(np.full(len(d), t, np.int32))
    if not pts:
        return SparseFeatures.empty()
    return SparseFeatures(
        np.concatenate(pts),
        np.concatenate(desc),
        np.concatenate(tmpl),
        np.array(cls, np.int32),
        np.array(size, np.float32).reshape(-1, 2),
        np.array(colour, np.float32),
    )


def sparse_index(library: TemplateLibrary) -> NNIndex:
    """Return the exact index over the templates' sparse descriptors (built once, kept on the library)."""
    if "sparse" not in library.indexes:
        library.indexes["sparse"] = ExactIndex.build(library.sparse.descriptors)
    index: NNIndex = library.indexes["sparse"]
    return index


def nearest_classes(
    desc: NDArray[np.float32], library: TemplateLibrary, params: RecognitionParams
) -> NDArray[np.int64]:
    """Class each keypoint votes for by the class-aware ratio test of :func:`match_counts` (-1: none).

    Notes
    -----
    For keypoint descriptor d with nearest template descriptor t_1 (class S) among ``verify_neighbours``, and
    t_o the nearest one of any other class, d votes for S when ||d - t_1|| < ``verify_ratio`` ||d - t_o|| (or
    no other class is among the neighbours). Comparing with another class, not simply the 2nd neighbour, keeps
    the votes of features that repeat within one product's templates.
    """
    sp = library.sparse
    if len(desc) == 0 or len(sp.descriptors) == 0:
        return np.full(len(desc), -1, np.int64)
    dist, idx = sparse_index(library).query(desc, params.verify_neighbours)
    cls = sp.template_class[sp.template[idx]].astype(np.int64)
    other = cls != cls[:, :1]
    has_other = other.any(axis=1)
    d_other = np.where(has_other, dist[np.arange(len(desc)), other.argmax(axis=1)], np.inf)
    good = dist[:, 0] < params.verify_ratio**2 * d_other  # squared distances
    return np.where(good, cls[:, 0], -1)


def match_counts(desc: NDArray[np.float32], library: TemplateLibrary, params: RecognitionParams) -> NDArray[np.int64]:
    """Count, per class, the keypoints whose nearest template keypoint passes the class-aware ratio test."""
    votes = nearest_classes(desc, library, params)
    return np.bincount(votes[votes >= 0], minlength=library.n_classes).astype(np.int64)


class Checked(NamedTuple):
    """A verified detection with the geometric evidence for its label."""

    detection: Detection
    inliers: int
    """Homography inliers of the label's best template (0: none or not verified)."""
    keypoints: int
    """Sparse keypoints in the enlarged box."""
    coverage: float = 0.0
    """:attr:`Fit.coverage` of the label's best template."""
    colour: float = float("inf")
    """:func:`~.appearance.colour_residual` of the label's best template (``inf``: no plausible homography)."""
    template_keypoints: int = 0
    """Sparse keypoints of the label's best template (at the working height; 0: no template fitted)."""
    runner_up_inliers: int = 0
    """Most homography inliers of any other candidate class."""
    vote_prob: float = 0.0
    """The label's probability from the votes alone, before verification re-weighted it."""
    box_colour: float = float("inf")
    """Without a plausible homography: the least :func:`~.appearance.colour_residual` of the label's templates
    stretched over the detection's box (``inf``: a homography was fitted, or the box is too far out of view)."""


def verify(
    image: NDArray[np.uint8], found: list[Detection], library: TemplateLibrary, params: RecognitionParams
) -> list[Detection]:
    """Re-weight each detection's candidate classes by homography inliers (see :func:`verify_checked`)."""
    return [c.detection for c in verify_checked(image, found, library, params)]


def verify_checked(
    image: NDArray[np.uint8], found: list[Detection], library: TemplateLibrary, params: RecognitionParams
) -> list[Checked]:
    """Re-weight each detection's candidate classes by homography inliers; fit its box to the label's outline.

    Notes
    -----
    SIFT keypoints are found once on the whole image; a detection uses those in its box enlarged by
    ``verify_margin`` on each side. The candidates are its top ``verify_top`` classes plus the ``verify_extra``
    other classes with the most :func:`match_counts` among those keypoints; a candidate outside the detection's
    kept probabilities gets the smallest kept one (its vote share was at most that). Candidate S gets n_S = the
    most RANSAC inliers of any of its templates and p'_S proportional to p_S (1 + n_S)^a with
    a = ``verify_power`` (other classes keep p_S), renormalized: the inliers act as an independent likelihood
    factor, so a class without geometric support keeps its vote-based rank relative to the others and a
    well-supported one can overtake. Templates are described at one working height (``template_height_px``),
    so a high-resolution template has no more keypoints, hence no more inliers, than a small one of the same
    product. When the winning template's homography is plausible the box becomes its outline.
    """
    sp = library.sparse
    if params.verify_top < 1 or not found or len(sp.template_class) == 0:
        return [Checked(d, 0, 0) for d in found]
    product_ids = library.product_ids
    index = {pid: c for c, pid in enumerate(product_ids)}
    gray = to_gray(image)
    kps, raw_desc = _sift().detectAndCompute(gray, None)
    if raw_desc is None or not kps:
        return [Checked(d, 0, 0) for d in found]
    all_pts = np.array([k.pt for k in kps], np.float32).reshape(-1, 2)
    all_desc = np.asarray(raw_desc, np.float32)
    votes = nearest_classes(all_desc, library, params) if params.verify_extra else None
    sizes = sp.template_size
    chroma: NDArray[np.float64] | None = None
    out = []
    for d in found:
        mx, my = params.verify_margin * d.w, params.verify_margin * d.h
        x0, y0, x1, y1 = d.x - mx, d.y - my, d.x + d.w + mx, d.y + d.h + my
        sel = np.flatnonzero(
            (all_pts[:, 0] >= x0) & (all_pts[:, 0] < x1) & (all_pts[:, 1] >= y0) & (all_pts[:, 1] < y1)
        )
        if len(sel) < 2:
            out.append(Checked(d, 0, len(sel)))
            continue
        pts, fdesc = all_pts[sel], all_desc[sel]
        probs = dict(d.probs)
        candidates = [pid for pid, _ in d.probs[: params.verify_top]]
        if votes is not None:
            v = votes[sel]
            counts = np.bincount(v[v >= 0], minlength=library.n_classes)
            extra = [product_ids[c] for c in np.argsort(-counts, kind="stable") if counts[c] > 0]
            candidates += [pid for pid in extra if pid not in candidates][: params.verify_extra]
        floor = min(probs.values())
        fits: dict[str, tuple[Fit, int]] = {}
        for pid in candidates:
            best, best_t = Fit(0, 0, None), -1
            f: Fit
            for t in np.flatnonzero(sp.template_class == index[pid]):
                rows = sp.template == t
                size = (float(sizes[t, 0]), float(sizes[t, 1]))
                f = fit(sp.points[rows], sp.descriptors[rows], size, pts, fdesc, params)
                if f.inliers > best.inliers:
                    best, best_t = f, int(t)
            fits[pid] = (best, best_t)
            probs[pid] = probs.get(pid, floor) * (1.0 + best.inliers) ** params.verify_power
        total = sum(probs.values())
        ranked = sorted(((k, v / total) for k, v in probs.items()), key=lambda kv: -kv[1])[: max(params.top_k, 1)]
        norm = sum(v for _, v in ranked)
        top = tuple((k, v / norm) for k, v in ranked)
        label_fit, tl = fits.get(top[0][0], (Fit(0, 0, None), -1))
        x, y, w, h = label_fit.box if label_fit.box is not None else (d.x, d.y, d.w, d.h)
        residual = stretched = float("inf")
        if chroma is None:
            chroma = chroma_integral(image)
        if label_fit.hom is not None and tl >= 0:
            size = (float(sizes[tl, 0]), float(sizes[tl, 1]))
            residual = colour_residual(chroma, sp.template_colour[tl], size, label_fit.hom)
        else:
            stretched = box_residual(chroma, d, np.flatnonzero(sp.template_class == index[top[0][0]]), library)
        new = Detection(x, y, w, h, top[0][0], d.score, top, d.confidence, d.unknown)
        t_kps = int((sp.template == tl).sum()) if tl >= 0 else 0
        runner = max((f.inliers for pid, (f, _) in fits.items() if pid != top[0][0]), default=0)
        vote_p = float(dict(d.probs).get(top[0][0], 0.0))
        out.append(
            Checked(new, label_fit.inliers, len(sel), label_fit.coverage, residual, t_kps, runner, vote_p, stretched)
        )
    return out


def box_residual(
    chroma: NDArray[np.float64], d: Detection, templates: NDArray[np.int64], library: TemplateLibrary
) -> float:
    """Least colour residual of the ``templates`` stretched over the box of ``d`` (no homography to map them).

    A product too small for a homography (a few inliers at 50-110 px) can still be told from a brand variant
    whose colours differ over large areas: a green carton voted for as the red one. Stretching the template
    over the vote box misaligns it by a few pixels, which the coarse colour grid mostly absorbs.
    """
    sp = library.sparse
    best = float("inf")
    for t in templates:
        w, h = float(sp.template_size[t, 0]), float(sp.template_size[t, 1])
        hom = np.array([[d.w / w, 0.0, d.x], [0.0, d.h / h, d.y], [0.0, 0.0, 1.0]], np.float64)
        best = min(best, colour_residual(chroma, sp.template_colour[t], (w, h), hom))
    return best
