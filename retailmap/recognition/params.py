"""Parameters of product recognition (docs/design.md section 5), one validated frozen dataclass.

Defaults are the paper's where it gives them (the 5 px template mesh, Cleveland et al. 2015, IV-C) and otherwise
values chosen by measurement on data that is not the real-photo test set (``templates_extra_train`` photos,
synthetic pastes, rendered simulator frames; see ``benchmarks/RESULTS.md``). The frame mesh departs from the
paper's 5 px on purpose: equal frame and template steps alias (see ``frame_step_px``).
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from enum import StrEnum
from typing import Any

from .param_checks import check_params
from .photo_preset import PHOTO_PRESET

__all__ = ["PHOTO_PRESET", "Backend", "Method", "RecognitionParams"]
"""``PHOTO_PRESET`` lives in :mod:`.photo_preset`; it is re-exported here, where it used to be defined."""


class Method(StrEnum):
    """Which naive-Bayes nearest-neighbour rule feeds the votes."""

    NBNN = "nbnn"
    """Boiman et al. 2008: the nearest neighbour in every class, one index per class."""
    LOCAL_NBNN = "local_nbnn"
    """McCann & Lowe 2012: k neighbours from one shared index, distances relative to the (k+1)th."""


class Backend(StrEnum):
    """Nearest-neighbour index behind :mod:`retailmap.recognition.nn`."""

    EXACT = "exact"
    HNSW = "hnsw"


@dataclass(frozen=True, slots=True)
class RecognitionParams:
    """Everything that shapes the template library and the per-frame recognizer.

    Attributes
    ----------
    grid_step_px
        Mesh step of dense SIFT on templates (pixels at library scale). Paper: 5.
    frame_step_px
        Mesh step of dense SIFT on frames; larger is faster. Paper: 5, but 6 by measurement: with equal frame
        and template steps every frame descriptor of a product sits at one fixed sub-mesh offset from the
        template's mesh, so whichever template's mesh happens to line up best with the frame wins the regions
        a brand's variants share; a step coprime to ``grid_step_px`` (gcd 1) visits every offset within a few
        descriptors of each product. At 1,000 products label accuracy went 0.84 -> 0.98 (0.85-1.00 depending
        on a 0-4 px image shift at step 5, 0.98-1.00 at step 6), model store 0.86-0.99 -> 1.00, and frames are
        ~1.4x faster (benchmarks/RESULTS.md, "Accuracy at 1,000 products"). 7 (coprime to 5 as well) since
        issue 15: 0.74x the frame descriptors, 0.78x the recognition CPU per frame, with ``threshold`` scaled by
        (6 / 7)^2 to the sparser votes; model-store accuracy unchanged on tuning and held-out stores
        (docs/design.md section 5, "Frame descriptors that carry nothing").
    patch_px
        Width of one SIFT descriptor window (4 x 4 bins) in pixels.
    min_contrast
        Patches whose grey-level standard deviation (0-255) is below this carry no texture (white template
        margins, blank shelf backs) and are not described. Applies to templates (part of the library).
    frame_min_contrast
        The same test on frames (robot frames and photos), not part of the library: a frame patch is described
        only when its grey-level standard deviation reaches this. Set from the sensor noise, not tuned: 8-bit
        video carries noise of sigma ~2-4.5 grey levels (read noise 2 plus shot noise, 4.3 at a bright 235;
        the simulator's camera model), and a patch of standard deviation s holds signal sqrt(s^2 - sigma^2);
        10 keeps patches whose texture is at least twice the noise at the brightest level. See docs/design.md
        section 5, "Frame descriptors that carry nothing".
    colour_weight
        Weight of the 8 chroma features appended to each SIFT descriptor (0: grey SIFT only).
    root_sift
        Use RootSIFT (Hellinger-normalized SIFT) instead of L2-normalized SIFT.
    white_level
        Template pixels brighter than this in every channel count as the white background around the product.
    template_height_px
        Nominal product height in pixels when the camera scale is unknown (``pixels_per_metre=None``): every
        template's product crop is resized to it before ``scales`` apply.
    scales
        Factors applied to the nominal template scale; the library holds the templates at each. With the
        camera's pixels per metre known one factor (1.0) is enough; for photos of unknown scale use a few.
    rotations_deg
        In-plane rotations of each template added to the library (products held or leaning).
    aspects
        Horizontal compression factors of each template view (a package turned about its vertical axis).
    descriptors_per_class
        K_w: descriptors kept per product after seeded random selection (all if a product has fewer).
    vocabulary_size
        Words of the k-means vocabulary behind the trained distance Dist.
    dist_weight
        Dist of a descriptor = dist_weight x (frequency of its word / mean word frequency), in squared
        descriptor distance units (descriptors have unit L2 norm).
    method, backend
        NBNN rule and nearest-neighbour index.
    k
        Neighbours per query for Local NBNN (the (k+1)th is the background distance).
    hnsw_m, hnsw_ef_construction, hnsw_ef
        HNSW graph degree, build and query beam widths. ``hnsw_ef`` 16 (48 before) by measurement on robot
        frames (``benchmarks/bench_search.py``, model store seed 0): the search costs 0.52x the CPU of 48, it
        finds 83 % of the exact k + 1 neighbours (92 % at 48) and the frames' detections are those of exact
        search (100 % / 99.6 % of them on two graphs); end to end the accuracy is unchanged on the tuning and
        held-out stores (docs/design.md section 5, "Search cost"). The search needs ``ef >= k + 1``; a smaller
        value is raised to it per query.
    pca_dims
        Project descriptors onto this many principal axes of the library's descriptors before they are indexed
        and searched (:mod:`.pca`; 0: off, the full descriptor). Part of the library (its cache key).
    sigma_px
        Standard deviation of the Gaussian vote stamp in frame pixels.
    heat_cell_px
        Side of one heat-map cell in frame pixels (votes are accumulated on this coarser grid).
    threshold
        Epsilon: a heat-map maximum above it becomes a detection (units: summed vote weight). The heat of a
        product grows with the number of frame descriptors on it, 1 / ``frame_step_px``^2, so the threshold goes
        with the mesh: 40 at the 6 px mesh, 40 (6 / 7)^2 = 29.4 at the default 7 px.
    vote_floor
        Classes whose summed vote weight in a frame is below ``vote_floor x threshold`` get no heat map (a
        class's heat never exceeds its summed vote weight, so with a floor < 1 they cannot make a detection;
        they only drop out of other detections' ``probs``). 0 keeps every class with a vote. In [0, 1).
        Default chosen on rendered model- and large-store frames: detections unchanged, voting 6-13x faster at
        1,000 products, probabilities on the model store unchanged (benchmarks/RESULTS.md).
    overlap
        Two maxima closer than this fraction of the product box (per axis) are one object.
    top_k
        Class probabilities kept per detection.
    max_detections
        At most this many detections per frame (strongest first).
    seed
        Seed of the random descriptor selection and of the vocabulary.
    verify_top
        Candidate classes per detection re-weighted by sparse SIFT + RANSAC inliers (:mod:`.verify`; 0: off).
        The library then also keeps the templates' sparse SIFT features.
    verify_extra
        Further candidates per detection: the classes (outside the top ``verify_top``) with the most sparse SIFT
        matches in the box that pass a class-aware ratio test. They catch products the dense votes rank low.
    verify_neighbours
        Sparse template neighbours searched per box keypoint to find the nearest one of another class.
    verify_power
        Exponent a of the inlier factor (1 + n)^a that re-weights a candidate's probability.
    verify_ratio, verify_ransac_px, verify_margin
        Lowe's ratio test, RANSAC reprojection threshold (pixels) and box enlargement (fraction of the box per
        side) of the verification.
    scale_invariant
        Photos of unknown scale: vote stamps widen with the view's scale and heat is vote weight per product
        descriptor (:func:`.voting.heat_maps`), so one ``threshold`` serves products 50-600 px high.
    pyramid
        Factors the image is resized by before recognition (1.0: as is); detections of every level are merged.
        0.5 brings products larger than the library's largest view into its range at a quarter of the cost.
    pyramid_first_pass
        Run the levels after the first only when the first level's detections say they help (a shelf's products
        share a scale band): a smaller level when a detection reaches into its size range (or there is none), so
        a wide shot of small products skips it; a larger level only for a shelf of small products (see
        ``small_shelf_px``), so close and medium shots skip it.
    min_confidence
        Detections whose :attr:`~.records.Detection.confidence` is below this are dropped (:mod:`.confidence`).
    open_set
        Report regions that many votes reach but no catalog product explains as ``unknown`` detections
        (:mod:`.confidence`); off: every detection keeps its best catalog label.
    unknown_inliers
        Scale n_0 of the geometric evidence 1 - exp(-inliers / n_0) in the confidence.
    unknown_colour
        With ``open_set``: a verified label whose template's colours differ from the box by more than this
        (chromaticity distance, worst fifth of the cells; :mod:`.appearance`) makes the detection ``unknown``.
    unknown_colour_coarse
        With ``open_set``: the bound where the colour comparison is coarse, used instead of ``unknown_colour``:
        a label without a plausible homography, its template stretched over the detection's box, and a
        product under ``small_product_px`` high, whose homography comes from a handful of features and whose
        template cells cover 2-4 image pixels (how 0.25 was chosen: :mod:`.photo_preset`).
    small_product_px
        Products whose verified box is lower than this (pixels) are judged with ``unknown_colour_coarse``: the
        top of the 50-110 px band of wide shelf shots.
    small_shelf_px, small_shelf_detections
        A first pass whose detections at the full ``threshold`` number at least ``small_shelf_detections`` and
        have a median height under ``small_shelf_px`` found a shelf of small products (``pyramid_first_pass``).
    threshold_small_px
        With ``scale_invariant``: a heat maximum whose winning view is h < this many pixels high needs only
        ``threshold`` x h / ``threshold_small_px`` (0: one threshold for every size). A product 20-25 px wide
        holds few descriptors whose 24 px window lies inside it, so its vote weight per descriptor is lower than
        a larger product's (the measurements: :mod:`.photo_preset`).
    """

    grid_step_px: int = 5
    frame_step_px: int = 7
    patch_px: float = 24.0
    min_contrast: float = 6.0
    frame_min_contrast: float = 10.0
    colour_weight: float = 1.0
    root_sift: bool = True
    white_level: int = 235
    template_height_px: float = 200.0
    scales: tuple[float, ...] = (1.0,)
    rotations_deg: tuple[float, ...] = (0.0,)
    aspects: tuple[float, ...] = (1.0,)
    descriptors_per_class: int = 2000
    vocabulary_size: int = 256
    dist_weight: float = 0.05
    method: Method = Method.LOCAL_NBNN
    backend: Backend = Backend.HNSW
    k: int = 10
    hnsw_m: int = 16
    hnsw_ef_construction: int = 100
    hnsw_ef: int = 16
    pca_dims: int = 0
    sigma_px: float = 16.0
    heat_cell_px: int = 4
    threshold: float = 29.4
    vote_floor: float = 0.25
    overlap: float = 0.6
    top_k: int = 5
    max_detections: int = 50
    seed: int = 0
    verify_top: int = 0
    verify_extra: int = 0
    verify_neighbours: int = 10
    verify_power: float = 1.0
    verify_ratio: float = 0.8
    verify_ransac_px: float = 5.0
    verify_margin: float = 0.25
    scale_invariant: bool = False
    pyramid: tuple[float, ...] = (1.0,)
    pyramid_first_pass: bool = False
    min_confidence: float = 0.0
    open_set: bool = False
    unknown_inliers: float = 8.0
    unknown_colour: float = 0.1
    unknown_colour_coarse: float = 0.25
    small_product_px: float = 110.0
    threshold_small_px: float = 0.0
    small_shelf_px: float = 100.0
    small_shelf_detections: int = 3

    def __post_init__(self) -> None:
        object.__setattr__(self, "method", Method(self.method))
        object.__setattr__(self, "backend", Backend(self.backend))
        object.__setattr__(self, "scales", tuple(float(s) for s in self.scales))
        object.__setattr__(self, "rotations_deg", tuple(float(r) for r in self.rotations_deg))
        object.__setattr__(self, "aspects", tuple(float(a) for a in self.aspects))
        object.__setattr__(self, "pyramid", tuple(float(f) for f in self.pyramid))
        check_params(self)

    def library_key(self) -> dict[str, Any]:
        """Return the fields that shape the template library (the cache key), as plain values."""
        names = (
            "grid_step_px",
            "patch_px",
            "min_contrast",
            "colour_weight",
            "root_sift",
            "white_level",
            "template_height_px",
            "scales",
            "rotations_deg",
            "aspects",
            "descriptors_per_class",
            "vocabulary_size",
            "dist_weight",
            "seed",
        )
        key = {f.name: getattr(self, f.name) for f in fields(self) if f.name in names}
        if self.verify_top > 0:  # only then are sparse template features built; old keys stay valid otherwise
            key["sparse_features"] = True
        if self.pca_dims > 0:  # likewise: keys of libraries without a projection stay valid
            key["pca_dims"] = self.pca_dims
        return key
