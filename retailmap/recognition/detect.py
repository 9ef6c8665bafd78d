"""Recognize products in one frame: dense SIFT -> NBNN matches -> Gaussian votes -> soft detections."""

from __future__ import annotations

import dataclasses
import logging
import time
from typing import NamedTuple

import cv2
import numpy as np
from numpy.typing import NDArray

from ..errors import ConfigError
from .confidence import assess
from .dense_sift import describe
from .nbnn import match
from .params import RecognitionParams
from .records import Detection, TemplateLibrary, Timings
from .verify import verify_checked
from .voting import HeatMaps, detections, heat_maps

log = logging.getLogger(__name__)


class Recognition(NamedTuple):
    """Everything :func:`recognize_frame` computes: detections, stage timings, heat maps and vote totals."""

    detections: list[Detection]
    timings: Timings
    maps: HeatMaps
    votes: NDArray[np.float64] | None = None
    """``(C,)`` summed vote weight per library class over the whole image and every pyramid level (the
    image-level Local NBNN score, :func:`rank_classes`); ``None`` from callers that built the record by hand."""


def recognize_frame(
    image: NDArray[np.uint8], library: TemplateLibrary, params: RecognitionParams | None = None
) -> Recognition:
    """Recognize the products in ``image`` and report how long each stage took.

    Parameters
    ----------
    image
        ``(H, W, 3)`` BGR or ``(H, W)`` grey uint8 frame, at the scale the library was built for
        (``library.pixels_per_metre``).
    library
        Template library (:func:`~retailmap.recognition.library.build_library`).
    params
        Recognition parameters; default: the ones the library was built with (``library.params``). Others may
        change only the per-frame fields (``ConfigError`` if a field that shaped the library differs).

    Returns
    -------
    Recognition
        Detections strongest first, :class:`Timings` (seconds) and the heat maps of the first pyramid level.

    Notes
    -----
    Each level f of ``params.pyramid`` recognizes the image resized by f (dense SIFT, matching, voting); with
    ``pyramid_first_pass`` a later, smaller level runs only when the first level found nothing or found a
    product at least as high as the smallest one that level sees, and a larger level (f > the first) only when
    the first level found a shelf of small products (:func:`_small_shelf`; a first-pass scale estimate); the
    detections of all levels, mapped back to image pixels, are merged strongest first (a detection centred
    within ``overlap`` x the box of a stronger one is dropped). Verification then runs once on the full image,
    and :func:`~.confidence.assess` sets each detection's confidence, marks unknown products, clips the boxes
    and drops detections below ``min_confidence``.
    """
    params = settings(library, params)
    sift = search = voting = 0.0
    found: list[Detection] = []
    first_maps: HeatMaps | None = None
    n_desc = n_match = 0
    votes = np.zeros(library.n_classes, np.float64)
    first: list[Detection] | None = None
    for f in params.pyramid:
        if found and params.pyramid_first_pass and f < params.pyramid[0] and not _reaches(found, library, f):
            log.debug("pyramid level %.2f skipped: the first pass found only products below its range", f)
            continue
        if (
            first is not None
            and params.pyramid_first_pass
            and f > params.pyramid[0]
            and not _small_shelf(first, params)
        ):
            log.debug("pyramid level %.2f skipped: the first pass found no shelf of small products", f)
            continue
        t0 = time.perf_counter()
        img = image if f == 1.0 else _resized(image, f)
        pos, desc = describe(
            img,
            params.frame_step_px,
            params.patch_px,
            params.frame_min_contrast,
            params.colour_weight,
            root=params.root_sift,
        )
        t1 = time.perf_counter()
        matches = match(desc, library, params)
        votes += np.bincount(library.labels[matches.neighbour], matches.weight, minlength=library.n_classes)
        t2 = time.perf_counter()
        maps = heat_maps(pos, matches, library, img.shape, params)
        level = detections(maps, library, params, f)
        if f != 1.0:
            level = [dataclasses.replace(d, x=d.x / f, y=d.y / f, w=d.w / f, h=d.h / f) for d in level]
        found.extend(level)
        first = list(found) if first is None else first
        first_maps = first_maps or maps
        sift, search, voting = sift + t1 - t0, search + t2 - t1, voting + time.perf_counter() - t2
        n_desc, n_match = n_desc + len(desc), n_match + len(matches.weight)
    if len(params.pyramid) > 1:
        found = merge(found, params.overlap, params.max_detections)
    t3 = time.perf_counter()
    checked = verify_checked(image, found, library, params)
    found = assess(checked, image.shape, params)
    timings = Timings(sift, search, voting, time.perf_counter() - t3)
    log.debug(
        "%d descriptors, %d matches, %d detections; sift %.3fs search %.3fs voting %.3fs verify %.3fs",
        n_desc,
        n_match,
        len(found),
        timings.sift,
        timings.search,
        timings.voting,
        timings.verify,
    )
    if first_maps is None:  # RecognitionParams refuses an empty pyramid; a hand-built one must not pass silently
        raise ConfigError(f"pyramid must hold at least one image scale, got {params.pyramid}")
    return Recognition(found, timings, first_maps, votes)


def _reaches(found: list[Detection], library: TemplateLibrary, f: float) -> bool:
    """Whether a detection so far is as high as the smallest product a pyramid level ``f`` < 1 can see.

    Level f sees products of at least (smallest view height) / f image pixels; a shelf's products share a scale
    band, so when every detection of the first pass is smaller, the level would find nothing new.
    """
    smallest = float(library.boxes_px[:, :, 1].min(axis=1).min()) if library.boxes_px.size else 0.0
    return any(d.h >= smallest / f for d in found)


def _small_shelf(first: list[Detection], params: RecognitionParams) -> bool:
    """Whether the first pass found a shelf of small products: an enlarged pyramid level is worth its cost.

    At least ``small_shelf_detections`` detections reach the full ``threshold`` and their median height is under
    ``small_shelf_px``: a shelf's products share a scale band, so the photo is a wide shot of small products.
    """
    h = [d.h for d in first if d.score >= params.threshold]
    return len(h) >= max(1, params.small_shelf_detections) and float(np.median(h)) < params.small_shelf_px


def settings(library: TemplateLibrary, params: RecognitionParams | None) -> RecognitionParams:
    """The parameters to recognize with: ``params`` checked against the library's, or the library's own."""
    own = library.params
    if params is None:
        return own or RecognitionParams()
    if own is not None and params.library_key() != own.library_key():
        diff = sorted(k for k, v in params.library_key().items() if own.library_key().get(k) != v)
        raise ConfigError(f"recognition settings differ from the library's in {', '.join(diff)}; rebuild it")
    return params


def _resized(image: NDArray[np.uint8], f: float) -> NDArray[np.uint8]:
    h, w = image.shape[:2]
    size = (max(1, round(w * f)), max(1, round(h * f)))
    return np.asarray(cv2.resize(image, size, interpolation=cv2.INTER_AREA if f < 1 else cv2.INTER_LINEAR), np.uint8)


def merge(found: list[Detection], overlap: float, limit: int) -> list[Detection]:
    """Strongest first, drop a detection centred within ``overlap`` x the larger box of a kept one (per axis)."""
    kept: list[Detection] = []
    for d in sorted(found, key=lambda d: -d.score):
        cx, cy = d.centre
        if any(
            abs(cx - k.centre[0]) < overlap * max(d.w, k.w) and abs(cy - k.centre[1]) < overlap * max(d.h, k.h)
            for k in kept
        ):
            continue
        kept.append(d)
        if len(kept) >= limit:
            break
    return kept


def recognize(
    image: NDArray[np.uint8], library: TemplateLibrary, params: RecognitionParams | None = None
) -> list[Detection]:
    """Return the soft detections in ``image``, strongest first (see :func:`recognize_frame`)."""
    return recognize_frame(image, library, params).detections


def rank_classes(
    result: Recognition,
    library: TemplateLibrary,
    image: NDArray[np.uint8] | None = None,
    params: RecognitionParams | None = None,
) -> list[str]:
    """Rank every product for whole-image classification: the best detection's classes, then the rest.

    The strongest detection's top-k come first in probability order; only detections that reach ``threshold``
    count (a small view admitted by ``threshold_small_px`` is not a product filling the photo). Without one,
    when the ``image`` is given and ``params`` (default: the library's) verify (``verify_top`` > 0), the photo
    is taken to show one product that fills it: of the top-k products by vote weight over the whole image,
    re-weighted by their homography inliers on the whole image, the winner comes first. The remaining products
    follow by their heat-map maximum (products without votes last, in catalog order).

    Notes
    -----
    A product that fills the frame or is cut by its edges (a close-up photo of one product) often makes no
    detection: its votes spread over a box larger than the image, so the scale-invariant heat (vote weight
    per descriptor of a product-sized box) stays below the threshold, and the heat maximum favours whatever
    small view gathered a few coherent votes. The image is then one box: its candidates are the classes by
    summed vote weight (the Local NBNN image classifier, McCann & Lowe 2012), re-weighted by homography
    inliers as a detection's are (:func:`~.verify.verify_checked`, no margin). On the Grocery Store tuning
    quarter (100 photos) 22 photos had no detection: 13 were right by the heat maximum, 10 by the vote sums
    alone, 17 verified; with ``threshold_small_px`` 2 of them had only a small ghost detection (a 56 px view on
    a part of the product), hence only detections at the full threshold count (benchmarks/RESULTS.md,
    "Product recognition"). Only the verified winner is taken from the vote sums: their runners-up are the
    classes that gather votes on any photo (a vanilla yoghurt's plain white and blue), where the heat maxima
    rank the product's near variants. On 169 Grocery Store photos of the 12 classes whose top-5 changed, the
    verified top-5 kept the product in the top 5 for 152, the winner followed by the heat maxima for 164
    (top-1 138 both; 159 before the whole-image verification).
    """
    p = settings(library, params)
    strong = [d for d in result.detections if d.score >= p.threshold]  # a small view's lowered share: not one
    ranked: list[str] = [pid for pid, _ in strong[0].probs] if strong else []
    if not strong and image is not None and p.verify_top > 0 and result.votes is not None:
        top = np.argsort(-result.votes, kind="stable")[: p.top_k]
        top = top[result.votes[top] > 0]
        if len(top):
            share = result.votes[top] / result.votes[top].sum()
            probs = tuple((library.product_ids[int(c)], float(v)) for c, v in zip(top, share, strict=True))
            h, w = image.shape[:2]
            whole = Detection(0.0, 0.0, float(w), float(h), probs[0][0], 0.0, probs)
            checked = verify_checked(image, [whole], library, dataclasses.replace(p, verify_margin=0.0))
            ranked = [checked[0].detection.probs[0][0]]  # the verified winner; the rest by heat (see Notes)
    seen = set(ranked)
    if len(result.maps.classes):
        peak = result.maps.class_heat().reshape(len(result.maps.classes), -1).max(axis=1)
        for a in np.argsort(-peak, kind="stable"):
            pid = library.product_ids[int(result.maps.classes[a])]
            if pid not in seen:
                ranked.append(pid)
                seen.add(pid)
    ranked.extend(pid for pid in library.product_ids if pid not in seen)
    return ranked
