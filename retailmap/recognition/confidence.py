"""How sure a detection is that a catalog product is there, and which regions are products outside the catalog.

``probs`` says *which* product a detection is, given that it is one; they always sum to 1, so a ghost box on a
price strip can look as sure as a real product. :func:`assess` adds the separate ``confidence`` from the
evidence: the coherent vote density of the label (``score``) and, when verification ran, the homography
inliers of its best template. A region whose votes and geometry point to a catalog product whose colours it
does not have is an ``unknown`` product (``open_set``); detections below ``min_confidence`` are dropped.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np

from .params import RecognitionParams
from .records import Detection
from .verify import Checked


def vote_evidence(score: float, params: RecognitionParams) -> float:
    """Evidence in [0, 1) from the label's heat-map peak: 1 - exp(-score / (2 threshold))."""
    scale = 2.0 * max(params.threshold, 1e-9)
    return float(1.0 - np.exp(-score / scale))


def geometric_evidence(inliers: int, params: RecognitionParams) -> float:
    """Evidence in [0, 1) from the label's homography inliers: 1 - exp(-inliers / unknown_inliers)."""
    return float(1.0 - np.exp(-inliers / max(params.unknown_inliers, 1e-9)))


def assess(checked: Sequence[Checked], shape: tuple[int, ...], params: RecognitionParams) -> list[Detection]:
    """Set confidence and ``unknown``, clip boxes to the ``shape`` image, drop weak detections.

    Notes
    -----
    Without verification the confidence is the vote evidence v = 1 - exp(-P / (2 epsilon)) of the peak P
    against the threshold epsilon. With it, c = v (1 + g) / 2 with the geometric evidence
    g = 1 - exp(-n / n_0) of the label's n homography inliers (n_0 = ``unknown_inliers``): a label a template's
    geometry confirms keeps its vote evidence, an unconfirmed one half of it. With ``open_set`` a detection is
    ``unknown`` when its label's template fits the box geometrically (a plausible homography) but not in
    colour: the colour residual (:func:`~.appearance.colour_residual`, worst fifth of the template's cells
    after white balance) exceeds ``unknown_colour``. That is a variant of a catalog product's brand (same
    layout and logo, another flavour) that the catalog does not hold; products of other brands rarely gather
    coherent votes at all. Where the comparison is coarse the bound is ``unknown_colour_coarse``: a product
    too small for a plausible homography (a handful of inliers at 50-110 px) has no such residual and its
    label's template stretched over the vote box is compared instead (``Checked.box_colour``, misaligned by a
    few pixels), and a homography on a product under ``small_product_px`` high maps cells of 2-4 pixels from
    few features. An unknown keeps ``probs`` (the nearest
    catalog products) and gets label ``None`` and confidence v (that a product is there).
    """
    h, w = shape[:2]
    verified = params.verify_top > 0
    out = []
    for c in checked:
        d = c.detection
        v = vote_evidence(d.score, params)
        g = geometric_evidence(c.inliers, params) if verified else 1.0
        conf = v * (1.0 + g) / 2.0
        unknown = params.open_set and verified and _off_colour(c, params)
        x0, y0 = max(0.0, d.x), max(0.0, d.y)
        x1, y1 = min(float(w), d.x + d.w), min(float(h), d.y + d.h)
        if x1 <= x0 or y1 <= y0:
            continue
        if unknown:
            conf = v
        if conf < params.min_confidence:
            continue
        out.append(
            dataclasses.replace(
                d,
                x=x0,
                y=y0,
                w=x1 - x0,
                h=y1 - y0,
                label=None if unknown else d.label,
                confidence=round(conf, 4),
                unknown=unknown,
            )
        )
    return out


def _off_colour(c: Checked, params: RecognitionParams) -> bool:
    """Whether the label's template does not have the box's colours (homography residual, else box residual)."""
    if np.isfinite(c.colour):
        small = c.detection.h < params.small_product_px
        return bool(c.colour > (params.unknown_colour_coarse if small else params.unknown_colour))
    return bool(np.isfinite(c.box_colour) and c.box_colour > params.unknown_colour_coarse)
