"""Process an uploaded run into a department map (SPEC.md sections 5-8): the product's main job.

upload (bundle folder or bag) -> recorded poses corrected by registering each laser scan to the map
(:mod:`retailmap.localization`) -> per frame: pose at its time, laser range along the camera bearing, the side
in view -> recognition (parallel) -> detections projected onto the side -> virtual map -> department
segmentation per side -> coverage of every side by the usable frames, unfilmed stretches cut out of the
departments and warned about -> ``RUN_DIR`` files and images (:mod:`retailmap.processing.run_files`) ->
metrics if truth is given.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import time
from collections import Counter
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from ..catalog import Catalog, load_catalog
from ..config import check
from ..errors import CatalogError, NothingUsableError
from ..geometry import Pose2D, transform_points
from ..localization import ScanMatchParams, correct_track
from ..mapping.coverage import CoverageParams, CoverageSide, OcclusionGrid, side_coverage
from ..mapping.departments import SegmentationParams, segment_sides
from ..mapping.filmed import coverage_entry, coverage_warnings, cut_spans, unfilmed_stretches
from ..mapping.placement import place_detections
from ..mapping.projection import FrameView, ProjectionParams, view_depth, view_of_frame
from ..mapping.records import DepartmentSpan, SoftObject
from ..mapping.virtual_map import PlacedDetection, VirtualMapParams, build_virtual_map, renumber
from ..maps import load_map
from ..recognition.library import build_library
from ..recognition.params import RecognitionParams
from ..recognition.rescale import ScaleWindow, to_library_scale
from ..render import save_image
from ..render.departments import render_department_map, render_virtual_map
from ..shelves import ShelfParams, extract_shelves, shelf_sides
from ..shelves.records import ShelfSide
from ..upload.any_upload import read_upload
from ..upload.ingest import IngestParams, iter_frames
from .evaluate import evaluate_run
from .frames import recognize_frames
from .run_files import (
    StagedDir,
    departments_dict,
    virtual_map_dict,
    write_departments_csv,
    write_json,
    write_poses_csv,
)

log = logging.getLogger(__name__)

#: Version of ``report.json``. 2: the metrics keys are spelled ``recognized_objects_ratio`` and
#: ``localization_error_m`` (version 1, unversioned, had ``recognised_`` / ``localisation_``).
REPORT_VERSION = 2

#: Called as ``progress(frames_done, frames_total)``.
FrameProgress = Callable[[int, int], None]


def _no_progress(done: int, total: int) -> None:
    return None


@dataclass(frozen=True, slots=True)
class ProcessParams:
    """Settings of the processing job (TOML table ``[process]``; the stages have their own tables).

    Attributes
    ----------
    edge_margin_frac
        Detections whose centre lies within this fraction of the recognized image's width of its left or right
        edge are dropped: the product is cut off and its centre unreliable; a neighbouring frame sees it whole.
    workers
        Worker processes for recognition (1 = in this process).
    rescale_tolerance
        A frame whose face depth differs from the shelf offset by more than this fraction is resized by
        depth / offset before recognition, so products show at the library's scale (a far frame's central
        window is enlarged, a near frame shrunk: :func:`~retailmap.recognition.rescale.to_library_scale`).
    max_rescale
        Frames that would need a larger factor (or smaller than its inverse) are skipped as ``off_scale``: too
        far for the products to be resolved, or too near to be seen whole.
    not_filmed_min_m
        Unfilmed stretches of a side at least this long are cut out of its departments and shown as "not
        filmed"; shorter gaps between views are bridged by the segmentation.
    """

    edge_margin_frac: float = 0.08
    workers: int = 2
    rescale_tolerance: float = 0.1
    max_rescale: float = 2.0
    not_filmed_min_m: float = 0.3

    def __post_init__(self) -> None:
        check(0 <= self.edge_margin_frac < 0.5, "edge_margin_frac must be in [0, 0.5)")
        check(self.workers >= 1, "workers must be >= 1")
        check(self.rescale_tolerance >= 0, "rescale_tolerance must be >= 0")
        check(self.max_rescale >= 1, "max_rescale must be >= 1")
        check(self.not_filmed_min_m >= 0, "not_filmed_min_m must be >= 0")


@dataclass(frozen=True, slots=True)
class StageParams:
    """Every stage's parameters, as one bundle for :func:`process_run`."""

    process: ProcessParams = field(default_factory=ProcessParams)
    ingest: IngestParams = field(default_factory=IngestParams)
    shelves: ShelfParams = field(default_factory=ShelfParams)
    recognition: RecognitionParams = field(default_factory=RecognitionParams)
    projection: ProjectionParams = field(default_factory=ProjectionParams)
    virtual_map: VirtualMapParams = field(default_factory=VirtualMapParams)
    segmentation: SegmentationParams = field(default_factory=SegmentationParams)
    scan_match: ScanMatchParams = field(default_factory=ScanMatchParams)
    coverage: CoverageParams = field(default_factory=CoverageParams)


@dataclass(frozen=True, slots=True, eq=False)
class RunResult:
    """What :func:`process_run` produced (the files are in ``out``)."""

    out: Path
    objects: tuple[SoftObject, ...]
    spans: tuple[DepartmentSpan, ...]
    report: dict[str, Any]
    virtual_objects: tuple[SoftObject, ...] = ()
    """The virtual map before segmentation and relabelling (to re-segment with other parameters)."""
    sides: tuple[ShelfSide, ...] = ()
    """The shelf sides the objects refer to."""


def _scale_factor(ratio: float, params: ProcessParams) -> float | None:
    """Resize factor for a frame whose face lies at ``ratio`` x the shelf offset (None: off scale)."""
    if not math.isfinite(ratio) or ratio > params.max_rescale or ratio < 1.0 / params.max_rescale:
        return None
    return 1.0 if abs(ratio - 1.0) <= params.rescale_tolerance else ratio


def process_run(
    upload_path: str | Path,
    map_path: str | Path,
    catalog_path: str | Path,
    out: str | Path,
    *,
    params: StageParams | None = None,
    truth_path: str | Path | None = None,
    progress: FrameProgress = _no_progress,
) -> RunResult:
    """Process one uploaded run into ``out`` (``RUN_DIR``).

    Parameters
    ----------
    upload_path
        Bundle folder or bag file.
    map_path
        The store's map_server YAML (the shelves are extracted from it, as for planning).
    catalog_path
        The planogram catalog folder.
    out
        Output folder; replaced as a whole only when processing succeeds.
    params
        Stage parameters.
    truth_path
        Optional ground truth (``truth.json``); metrics go into the report.
    progress
        Called after each frame.

    Raises
    ------
    UploadError, MapFormatError, CatalogError
        Bad inputs, with the file named.
    """
    t_start = time.perf_counter()
    p = params or StageParams()
    grid = load_map(map_path)
    catalog = load_catalog(catalog_path)
    truth = _load_truth(truth_path, catalog)
    upload = read_upload(upload_path)
    localization: dict[str, Any] = {"scan_matching": False}
    if p.scan_match.enabled:
        fix = correct_track(upload.poses, upload.scans, grid, p.scan_match)
        upload = dataclasses.replace(upload, poses=fix.poses)
        localization = fix.summary()
    extraction = extract_shelves(grid, p.shelves)
    sides = shelf_sides(extraction.shelves, grid, p.shelves).sides
    camera = upload.camera
    ppm = camera.fx / p.shelves.offset_m
    t_lib = time.perf_counter()
    library = build_library(catalog, p.recognition, pixels_per_metre=ppm)
    lib_seconds = time.perf_counter() - t_lib
    index = {prod.id: i for i, prod in enumerate(catalog.products)}
    skipped: Counter[str] = Counter()
    views: dict[int, tuple[Pose2D, FrameView, ScaleWindow]] = {}
    laser_on_base = np.array([upload.scans.mount.x, upload.scans.mount.y])

    def admitted() -> Iterator[tuple[int, npt.NDArray[np.uint8]]]:
        for item in iter_frames(upload, params=p.ingest):
            index = item.frame.index
            if item.skip is not None or item.pose is None:
                skipped[item.skip.value if item.skip is not None else "outside_pose_span"] += 1
                progress(index + 1, upload.frame_count)
                continue
            laser_xy = transform_points(item.pose, laser_on_base)
            view, why = view_of_frame(camera, item.pose, sides, item.range_m, laser_xy, p.projection)
            if view is None:
                skipped[why] += 1
                progress(index + 1, upload.frame_count)
                continue
            factor = _scale_factor(view_depth(camera, item.pose, view) / p.shelves.offset_m, p.process)
            if factor is None:
                skipped["off_scale"] += 1
                progress(index + 1, upload.frame_count)
                continue
            image, window = to_library_scale(item.frame.image, factor)
            views[index] = (item.pose, view, window)
            yield index, image

    placed: list[PlacedDetection] = []
    used_poses: list[tuple[float, float, float]] = []
    used_sides: list[int | None] = []
    used = rescaled = 0
    t_frames = time.perf_counter()
    for res in recognize_frames(
        admitted(),
        catalog_root=catalog.root,
        library=library,
        params=p.recognition,
        pixels_per_metre=ppm,
        workers=p.process.workers,
    ):
        pose, view, window = views.pop(res.index)
        used += 1
        used_poses.append((pose.x, pose.y, pose.yaw))
        used_sides.append(view.side.id)
        rescaled += window.factor != 1.0
        dets = window.unscale(res.detections, p.process.edge_margin_frac)
        placed.extend(place_detections(dets, camera, pose, view, res.index, index, p.projection))
        progress(res.index + 1, upload.frame_count)
    frame_seconds = time.perf_counter() - t_frames

    objects = build_virtual_map(placed, catalog, p.virtual_map)
    spans, final = segment_sides(objects, sides, catalog, p.segmentation)
    # coverage from the upload itself: what the usable frames saw of the side each was assigned to
    coverage = side_coverage(
        camera,
        np.asarray(used_poses, dtype=np.float64).reshape(-1, 3),
        [CoverageSide.from_shelf_side(s) for s in sides],
        p.coverage,
        occlusion=OcclusionGrid.from_grid(grid),
        frame_sides=used_sides,
    )
    unfilmed = {c.side_id: unfilmed_stretches(c, p.process.not_filmed_min_m) for c in coverage}
    spans = cut_spans(spans, unfilmed)
    final = renumber(final)
    dept_of = _object_departments(final, spans)

    total = upload.frame_count
    report: dict[str, Any] = {
        "version": REPORT_VERSION,
        "inputs": {
            "upload": str(upload_path),
            "map": str(map_path),
            "catalog": str(catalog_path),
            "truth": None if truth_path is None else str(truth_path),
        },
        "frames": {"total": total, "used": used, "skipped": dict(sorted(skipped.items())), "rescaled": rescaled},
        "detections": len(placed),
        "objects": len(final),
        "sides_with_departments": len({s.side_id for s in spans}),
        "sides_total": len(sides),
        "timings_s": {"library": round(lib_seconds, 3), "frames": round(frame_seconds, 3)},
        "frames_per_second": round(used / frame_seconds, 3) if frame_seconds > 0 else None,
        "workers": p.process.workers,
        "localization": localization,
        "coverage": coverage_entry(coverage, p.coverage.filmed_fraction),
    }
    warnings = coverage_warnings(coverage, p.coverage.filmed_fraction)
    if used and not placed:
        warnings.append(
            f"no product of catalog {catalog.root} was recognized in {used} usable frames: "
            "is it the catalog of this store?"
        )
    if not used:
        warnings.append("no frame could be used (see frames.skipped): check the map and the upload belong together")
    if not used or not final:
        # an empty result must not replace an earlier RUN_DIR: that would lose the last good map
        skipped_text = ", ".join(f"{n} {k}" for k, n in sorted(skipped.items())) or "none"
        why = warnings[-1] if warnings else "no product could be placed on a shelf side"
        raise NothingUsableError(
            f"{upload_path}: nothing usable: {why} (of {total} frames skipped: {skipped_text}); {out} not written"
        )
    for w in warnings:
        log.warning(w)
    report["warnings"] = warnings
    vm_doc = virtual_map_dict(final, catalog)
    dep_doc = departments_dict(
        spans,
        sides,
        catalog,
        filmed_fraction={c.side_id: c.filmed_fraction for c in coverage},
        not_filmed=unfilmed,
    )
    if truth is not None:
        report["metrics"] = evaluate_run(dep_doc, vm_doc["objects"], truth)
    with StagedDir(out) as stage:
        write_json(stage / "virtual_map.json", vm_doc)
        write_json(stage / "departments.json", dep_doc)
        write_departments_csv(stage / "departments.csv", dep_doc)
        write_poses_csv(stage / "poses.csv", upload.poses)
        save_image(
            render_department_map(grid, extraction.shelves, sides, spans, catalog, not_filmed=unfilmed),
            stage / "department_map.png",
        )
        save_image(
            render_virtual_map(grid, extraction.shelves, sides, final, catalog, dept_of, not_filmed=unfilmed),
            stage / "virtual_map.png",
        )
        report["seconds"] = round(time.perf_counter() - t_start, 3)
        write_json(stage / "report.json", report)
    log.info("processed %s: %d/%d frames used, %d objects", upload_path, used, total, len(final))
    return RunResult(Path(out), tuple(final), tuple(spans), report, tuple(objects), tuple(sides))


def _store_name(map_path: Path) -> str:
    """A name for titles: the map's stem, or its folder's name when the stem says nothing (``map.yaml``)."""
    return map_path.parent.name if map_path.stem in {"map", "store"} and map_path.parent.name else map_path.stem


def _object_departments(objects: list[SoftObject], spans: list[DepartmentSpan]) -> dict[int, str]:
    """Department id of the span each object's centre falls in."""
    out: dict[int, str] = {}
    for o in objects:
        for s in spans:
            if s.side_id == o.side_id and s.start_m <= o.along_m <= s.end_m:
                out[o.id] = s.department_id
                break
    return out


def _load_truth(path: str | Path | None, catalog: Catalog) -> dict[str, Any] | None:
    """Read a truth file and check its departments exist in the catalog (a mismatched pair is an input error)."""
    if path is None:
        return None
    from ..documents.truth import read_truth

    doc = read_truth(path)
    known = {d.id for d in catalog.departments}
    unknown = sorted({d["department_id"] for s in doc["sides"] for d in s["departments"]} - known)
    if unknown:
        raise CatalogError(f"{path}: departments {', '.join(unknown)} are not in catalog {catalog.root}")
    return doc
