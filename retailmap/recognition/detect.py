"""Recognize products in one frame: dense SIFT -> NBNN matches -> Gaussian votes -> soft detections."""

from __future__ import annotations

import logging
import time
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from .dense_sift import describe
from .nbnn import match
from .params import RecognitionParams
from .records import Detection, TemplateLibrary, Timings
from .verify import verify
from .voting import HeatMaps, detections, heat_maps

log = logging.getLogger(__name__)


class Recognition(NamedTuple):
    """Everything :func:`recognize_frame` computes: detections, stage timings and the heat maps."""

    detections: list[Detection]
    timings: Timings
    maps: HeatMaps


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
        Recognition parameters; must be the ones the library was built with for the library fields.

    Returns
    -------
    Recognition
        Detections strongest first, :class:`Timings` (seconds) and the heat maps.
    """
    params = params or RecognitionParams()
    t0 = time.perf_counter()
    pos, desc = describe(
        image, params.frame_step_px, params.patch_px, params.min_contrast, params.colour_weight, root=params.root_sift
    )
    t1 = time.perf_counter()
    matches = match(desc, library, params)
    t2 = time.perf_counter()
    maps = heat_maps(pos, matches, library, image.shape, params)
    found = detections(maps, library, params)
    t3 = time.perf_counter()
    found = verify(image, found, library, params)
    timings = Timings(t1 - t0, t2 - t1, t3 - t2, time.perf_counter() - t3)
    log.debug(
        "%d descriptors, %d matches, %d detections; sift %.3fs search %.3fs voting %.3fs verify %.3fs",
        len(desc),
        len(matches.weight),
        len(found),
        timings.sift,
        timings.search,
        timings.voting,
        timings.verify,
    )
    return Recognition(found, timings, maps)


def recognize(
    image: NDArray[np.uint8], library: TemplateLibrary, params: RecognitionParams | None = None
) -> list[Detection]:
    """Return the soft detections in ``image``, strongest first (see :func:`recognize_frame`)."""
    return recognize_frame(image, library, params).detections


def rank_classes(result: Recognition, library: TemplateLibrary) -> list[str]:
    """Rank every product for whole-image classification: the best detection's classes, then the rest.

    The strongest detection's top-k come first in probability order; the remaining products follow by
    their heat-map maximum over the whole image (products without votes last, in catalog order).
    """
    ranked: list[str] = [pid for pid, _ in result.detections[0].probs] if result.detections else []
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
