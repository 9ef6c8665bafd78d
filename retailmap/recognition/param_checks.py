"""Validation of :class:`~.params.RecognitionParams`: ranges, and upper bounds on the fields that size allocations."""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..config import check

if TYPE_CHECKING:
    from .params import RecognitionParams

#: Largest accepted value of the fields that size an allocation (see :func:`check_params`).
UPPER_BOUNDS: dict[str, float] = {
    "template_height_px": 2000,
    "patch_px": 256,
    "sigma_px": 1000,
    "k": 1000,
    "hnsw_m": 256,
    "hnsw_ef": 10000,
    "hnsw_ef_construction": 10000,
    "pca_dims": 1024,
    "vocabulary_size": 65536,
    "descriptors_per_class": 100000,
    "max_detections": 10000,
    "top_k": 1000,
    "verify_top": 100,
    "verify_extra": 100,
    "verify_neighbours": 1000,
}


def check_params(p: RecognitionParams) -> None:
    """Raise :class:`~retailmap.errors.ConfigError` naming the first field of ``p`` out of its range."""
    check(p.grid_step_px >= 1, f"grid_step_px must be >= 1, got {p.grid_step_px}")
    check(p.frame_step_px >= 1, f"frame_step_px must be >= 1, got {p.frame_step_px}")
    check(p.patch_px >= 4, f"patch_px must be >= 4, got {p.patch_px}")
    check(p.min_contrast >= 0, f"min_contrast must be >= 0, got {p.min_contrast}")
    check(p.frame_min_contrast >= 0, f"frame_min_contrast must be >= 0, got {p.frame_min_contrast}")
    check(p.colour_weight >= 0, f"colour_weight must be >= 0, got {p.colour_weight}")
    check(0 < p.white_level <= 255, f"white_level must be in (0, 255], got {p.white_level}")
    check(p.template_height_px >= 8, f"template_height_px must be >= 8, got {p.template_height_px}")
    check(len(p.scales) > 0 and all(s > 0 for s in p.scales), f"scales must be > 0, got {p.scales}")
    check(len(p.rotations_deg) > 0, "rotations_deg must not be empty")
    check(
        len(p.aspects) > 0 and all(0 < a <= 1 for a in p.aspects),
        f"aspects must be in (0, 1], got {p.aspects}",
    )
    check(p.descriptors_per_class >= 1, "descriptors_per_class must be >= 1")
    check(p.vocabulary_size >= 2, f"vocabulary_size must be >= 2, got {p.vocabulary_size}")
    check(p.dist_weight >= 0, f"dist_weight must be >= 0, got {p.dist_weight}")
    check(p.k >= 1, f"k must be >= 1, got {p.k}")
    check(p.hnsw_m >= 2 and p.hnsw_ef >= 1 and p.hnsw_ef_construction >= 1, "bad HNSW parameters")
    check(p.pca_dims >= 0, f"pca_dims must be >= 0, got {p.pca_dims}")
    check(p.sigma_px > 0, f"sigma_px must be > 0, got {p.sigma_px}")
    check(p.heat_cell_px >= 1, f"heat_cell_px must be >= 1, got {p.heat_cell_px}")
    check(p.threshold >= 0, f"threshold must be >= 0, got {p.threshold}")
    check(0 <= p.vote_floor < 1, f"vote_floor must be in [0, 1), got {p.vote_floor}")
    check(0 < p.overlap <= 2, f"overlap must be in (0, 2], got {p.overlap}")
    check(p.top_k >= 1 and p.max_detections >= 1, "top_k and max_detections must be >= 1")
    check(p.verify_top >= 0, f"verify_top must be >= 0, got {p.verify_top}")
    check(p.verify_extra >= 0, f"verify_extra must be >= 0, got {p.verify_extra}")
    check(p.verify_neighbours >= 2, f"verify_neighbours must be >= 2, got {p.verify_neighbours}")
    check(p.verify_power > 0, f"verify_power must be > 0, got {p.verify_power}")
    check(0 < p.verify_ratio < 1, f"verify_ratio must be in (0, 1), got {p.verify_ratio}")
    check(p.verify_ransac_px > 0, f"verify_ransac_px must be > 0, got {p.verify_ransac_px}")
    check(p.verify_margin >= 0, f"verify_margin must be >= 0, got {p.verify_margin}")
    check(
        len(p.pyramid) > 0 and all(0 < f <= 4 for f in p.pyramid),
        f"pyramid must be in (0, 4], got {p.pyramid}",
    )
    check(0 <= p.min_confidence <= 1, f"min_confidence must be in [0, 1], got {p.min_confidence}")
    check(p.unknown_inliers > 0, f"unknown_inliers must be > 0, got {p.unknown_inliers}")
    check(p.unknown_colour > 0, f"unknown_colour must be > 0, got {p.unknown_colour}")
    check(p.unknown_colour_coarse > 0, f"unknown_colour_coarse must be > 0, got {p.unknown_colour_coarse}")
    check(p.small_product_px >= 0, f"small_product_px must be >= 0, got {p.small_product_px}")
    check(p.threshold_small_px >= 0, f"threshold_small_px must be >= 0, got {p.threshold_small_px}")
    check(p.small_shelf_px >= 0, f"small_shelf_px must be >= 0, got {p.small_shelf_px}")
    check(p.small_shelf_detections >= 1, f"small_shelf_detections must be >= 1, got {p.small_shelf_detections}")
    # upper bounds: each of these sizes an allocation (an image, a kernel, a search), so a typo of a few
    # zeros must be refused here rather than exhaust the machine's memory
    for name, limit in UPPER_BOUNDS.items():
        value = getattr(p, name)
        check(value <= limit, f"{name} must be <= {limit}, got {value}")
    views = len(p.scales) * len(p.rotations_deg) * len(p.aspects)
    check(views <= 64, f"scales x rotations_deg x aspects must give <= 64 template views, got {views}")
    check(max(p.scales) <= 8, f"scales must be <= 8, got {p.scales}")
