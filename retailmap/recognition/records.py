"""Result records of recognition."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .params import RecognitionParams
from .pca import Projection


@dataclass(frozen=True, slots=True)
class Detection:
    """A soft detection: one object in the frame with a probability per candidate product.

    Attributes
    ----------
    x, y, w, h
        Pixel box (left, top, width, height) in the frame: the product's size at the frame scale, or the
        verified template's outline through its homography; clipped to the image.
    label
        Most probable product id (``probs[0][0]``); ``None`` for an ``unknown`` detection.
    score
        Heat-map maximum P(S) of the label (summed vote weight; compare to ``RecognitionParams.threshold``).
    probs
        ``(product_id, p)`` pairs, most probable first, the top-k classes renormalized to sum to 1: *which*
        product it is, given that it is one.
    confidence
        How sure it is that a catalog product is there, in [0, 1] (:mod:`.confidence`); separate from ``probs``.
    unknown
        Many votes reach the region but no catalog product explains it: a product that is not in the catalog.
    """

    x: float
    y: float
    w: float
    h: float
    label: str | None
    score: float
    probs: tuple[tuple[str, float], ...]
    confidence: float = 1.0
    unknown: bool = False

    @property
    def centre(self) -> tuple[float, float]:
        """Box centre ``(x, y)`` in pixels."""
        return self.x + self.w / 2.0, self.y + self.h / 2.0


@dataclass(frozen=True, slots=True)
class Timings:
    """Seconds spent per stage on one frame."""

    sift: float
    search: float
    voting: float
    verify: float = 0.0

    @property
    def total(self) -> float:
        """Sum of the stages."""
        return self.sift + self.search + self.voting + self.verify


@dataclass(frozen=True, slots=True)
class SparseFeatures:
    """Sparse SIFT features of every template (template crop pixels).

    Attributes
    ----------
    points
        ``(M, 2)`` float32 keypoint ``(x, y)``.
    descriptors
        ``(M, 128)`` float32 SIFT descriptors.
    template
        ``(M,)`` int32 template of each keypoint.
    template_class
        ``(T,)`` int32 class of each template.
    template_size
        ``(T, 2)`` float32 ``(w, h)`` of each template at the working height the points refer to.
    template_colour
        ``(T, R, C, 4)`` float32 per cell of an R x C grid over each template: mean BGR
        of its product pixels and the share of product pixels (:mod:`.appearance`).
    """

    points: NDArray[np.float32]
    descriptors: NDArray[np.float32]
    template: NDArray[np.int32]
    template_class: NDArray[np.int32]
    template_size: NDArray[np.float32]
    template_colour: NDArray[np.float32]

    @classmethod
    def empty(cls) -> SparseFeatures:
        """No templates (verification off)."""
        return cls(
            np.zeros((0, 2), np.float32),
            np.zeros((0, 128), np.float32),
            np.zeros(0, np.int32),
            np.zeros(0, np.int32),
            np.zeros((0, 2), np.float32),
            np.zeros((0, 1, 1, 4), np.float32),
        )


@dataclass(frozen=True, slots=True)
class TemplateLibrary:
    """Descriptors of every product, ready for nearest-neighbour search.

    Attributes
    ----------
    product_ids
        Class ``c`` is ``product_ids[c]``.
    descriptors
        ``(N, D)`` float32 descriptors (128 SIFT [+ 8 colour]; ``projection.dims`` with a projection).
    labels
        ``(N,)`` int32 class of each descriptor.
    offsets
        ``(N, 2)`` float32 ``(dx, dy)`` frame pixels from the descriptor's position to the product centre.
    scale_index
        ``(N,)`` int16 index into ``scales`` of the view the descriptor came from.
    dist
        ``(N,)`` float32 trained distance Dist (squared-descriptor-distance units).
    boxes_px
        ``(C, S, 2)`` float32 product box ``(w, h)`` in frame pixels per class and scale.
    scales
        The scale factors of the views.
    pixels_per_metre
        Camera pixels per metre at the shelf the library was built for (``None``: template resolution).
    key
        Hash of the catalog files and the parameters that shaped the library.
    sparse
        Sparse SIFT features of the templates for :mod:`.verify` (empty unless ``verify_top > 0``).
    """

    product_ids: tuple[str, ...]
    descriptors: NDArray[np.float32]
    labels: NDArray[np.int32]
    offsets: NDArray[np.float32]
    scale_index: NDArray[np.int16]
    dist: NDArray[np.float32]
    boxes_px: NDArray[np.float32]
    scales: tuple[float, ...]
    pixels_per_metre: float | None
    key: str
    sparse: SparseFeatures = field(default_factory=lambda: SparseFeatures.empty(), compare=False, repr=False)
    cache_file: Path | None = field(default=None, compare=False)
    """The ``.npz`` the library was loaded from or saved to; approximate indexes are cached beside it."""
    indexes: dict[Any, Any] = field(default_factory=dict, compare=False, repr=False)
    """Nearest-neighbour indexes built on demand by :mod:`.nbnn`."""
    params: RecognitionParams | None = field(default=None, compare=False, repr=False)
    """The recognition settings the library was built with (and recognizes with by default)."""
    projection: Projection | None = field(default=None, compare=False, repr=False)
    """With ``pca_dims``: ``descriptors`` are projected by it, and frame descriptors must be (:mod:`.nbnn`)."""

    @property
    def n_classes(self) -> int:
        """Number of products."""
        return len(self.product_ids)

    def summary(self) -> dict[str, Any]:
        """Return counts for printing: products, descriptors (min/median/max per class), scales, memory."""
        per = np.bincount(self.labels, minlength=self.n_classes)
        return {
            "products": self.n_classes,
            "descriptors": len(self.labels),
            "per_class_min": int(per.min()) if len(per) else 0,
            "per_class_median": float(np.median(per)) if len(per) else 0.0,
            "per_class_max": int(per.max()) if len(per) else 0,
            "scales": list(self.scales),
            "pixels_per_metre": self.pixels_per_metre,
            "megabytes": round(self.descriptors.nbytes / 2**20, 1),
            "key": self.key,
        }
