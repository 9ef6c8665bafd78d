"""The simple baseline a user might try first: sparse SIFT + ratio test + RANSAC homography per template.

Returns the same :class:`~.records.Detection` records as the voting recognizer, for side-by-side comparison.
One detection per product whose homography has enough inliers; probabilities proportional to inlier counts.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from ..catalog import Catalog
from ..config import check
from ..errors import CatalogError
from .dense_sift import to_gray
from .records import Detection
from .templates import crop_to_product


@dataclass(frozen=True, slots=True)
class BaselineParams:
    """Parameters of the sparse baseline (Lowe 2004 defaults).

    Attributes
    ----------
    ratio
        Lowe's ratio test: keep a match if nearest / second-nearest distance < ratio.
    ransac_px
        RANSAC reprojection threshold in pixels.
    min_inliers
        Homography inliers needed for a detection.
    white_level
        Template white-margin level (templates are cropped to the product, as in the library).
    top_k
        Class probabilities kept per detection.
    """

    ratio: float = 0.75
    ransac_px: float = 5.0
    min_inliers: int = 8
    white_level: int = 235
    top_k: int = 5

    def __post_init__(self) -> None:
        check(0 < self.ratio < 1, f"ratio must be in (0, 1), got {self.ratio}")
        check(self.ransac_px > 0, f"ransac_px must be > 0, got {self.ransac_px}")
        check(self.min_inliers >= 4, f"min_inliers must be >= 4, got {self.min_inliers}")
        check(self.top_k >= 1, "top_k must be >= 1")


@dataclass(frozen=True, slots=True)
class SparseTemplate:
    """SIFT keypoints ``(N, 2)`` float32, descriptors ``(N, 128)`` float32 and size ``(w, h)`` of one template."""

    product_id: str
    points: NDArray[np.float32]
    descriptors: NDArray[np.float32]
    size: tuple[int, int]


def build_baseline(catalog: Catalog, params: BaselineParams | None = None) -> list[SparseTemplate]:
    """Detect and describe SIFT keypoints on every template of ``catalog`` (cropped to the product)."""
    params = params or BaselineParams()
    sift = cv2.SIFT.create()
    out = []
    for product in catalog.products:
        for path in product.templates:
            raw = cv2.imread(str(path), cv2.IMREAD_COLOR)
            if raw is None:
                raise CatalogError(f"{path}: template image cannot be read")
            crop, _ = crop_to_product(np.asarray(raw, np.uint8), params.white_level)
            kps, desc = sift.detectAndCompute(to_gray(crop), None)
            if desc is None or len(kps) < 4:
                continue
            pts = np.array([k.pt for k in kps], np.float32)
            out.append(SparseTemplate(product.id, pts, desc.astype(np.float32), (crop.shape[1], crop.shape[0])))
    return out


def recognize_baseline(
    image: NDArray[np.uint8], templates: list[SparseTemplate], params: BaselineParams | None = None
) -> list[Detection]:
    """Match every template against ``image``; one detection per product with enough RANSAC inliers.

    Returns
    -------
    list[Detection]
        Strongest (most inliers) first; ``score`` is the inlier count, ``probs`` the top-k inlier shares of
        all products with a valid homography; the box is the bounding box of the projected template corners.
    """
    params = params or BaselineParams()
    sift = cv2.SIFT.create()
    kps, desc = sift.detectAndCompute(to_gray(image), None)
    if desc is None or len(kps) < 2:
        return []
    pts = np.array([k.pt for k in kps], np.float32)
    matcher = cv2.BFMatcher(cv2.NORM_L2)
    best: dict[str, tuple[int, tuple[float, float, float, float]]] = {}
    for t in templates:
        pairs = matcher.knnMatch(t.descriptors, desc.astype(np.float32), k=2)
        good = [m for m, *rest in (p for p in pairs if len(p) == 2) if m.distance < params.ratio * rest[0].distance]
        if len(good) < 4:
            continue
        src = t.points[[m.queryIdx for m in good]]
        dst = pts[[m.trainIdx for m in good]]
        hom, inl = cv2.findHomography(src, dst, cv2.RANSAC, params.ransac_px)
        if hom is None:
            continue
        n = int(inl.sum())
        w, h = t.size
        corners = cv2.perspectiveTransform(np.array([[[0, 0], [w, 0], [w, h], [0, h]]], np.float32), hom)[0]
        x0, y0 = corners.min(axis=0)
        x1, y1 = corners.max(axis=0)
        if n > best.get(t.product_id, (-1,))[0]:
            best[t.product_id] = (n, (float(x0), float(y0), float(x1 - x0), float(y1 - y0)))
    ranked = sorted(best.items(), key=lambda kv: -kv[1][0])
    total = sum(n for _, (n, _) in ranked[: params.top_k])
    probs = tuple((pid, n / total) for pid, (n, _) in ranked[: params.top_k]) if total else ()
    out = []
    for pid, (n, box) in ranked:
        if n < params.min_inliers:
            break
        mine = (pid, dict(probs).get(pid, 0.0))
        others = tuple(p for p in probs if p[0] != pid)
        out.append(Detection(*box, pid, float(n), (mine, *others)))
    return out


def rank_baseline(
    image: NDArray[np.uint8], templates: list[SparseTemplate], params: BaselineParams | None = None
) -> list[str]:
    """Rank products for whole-image classification by inlier count (every product with a homography)."""
    relaxed = dataclasses.replace(params or BaselineParams(), min_inliers=4)
    return [d.label for d in recognize_baseline(image, templates, relaxed) if d.label is not None]
