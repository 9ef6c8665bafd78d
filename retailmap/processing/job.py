"""Process an uploaded run into a department map (docs/design.md sections 1 and 6-9): the product's main job.

upload (bundle folder or bag) -> recorded poses corrected by registering each laser scan to the map
(:mod:`retailmap.localization`) -> per frame: pose at its time, laser range along the camera bearing, the side
in view -> recognition (parallel) -> detections projected onto the side -> virtual map -> department
segmentation per side -> coverage of every side by the usable frames, unfilmed stretches cut out of the
departments and warned about -> ``RUN_DIR`` files and images (:mod:`retailmap.processing.run_files`) ->
metrics if truth is given.
"""

from __future__ import annotations

import dataclasses
import functools
import logging
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..catalog import Catalog, load_catalog
from ..documents.report import FrameCounts, ReportInputs, RunReport, StageTimings, write_report
from ..documents.truth import TruthDocument, read_truth
from ..errors import CatalogError, NothingUsableError
from ..localization import correct_track
from ..mapping.coverage import CoverageSide, OcclusionGrid, side_coverage
from ..mapping.departments import segment_sides
from ..mapping.filmed import coverage_entry, coverage_warnings, cut_spans, unfilmed_stretches
from ..mapping.records import DepartmentSpan, SoftObject
from ..mapping.virtual_map import build_virtual_map, renumber
from ..maps import load_map
from ..recognition.library import build_library
from ..render import save_image
from ..render.departments import render_department_map, render_virtual_map
from ..shelves import extract_shelves, shelf_sides
from ..shelves.records import ShelfSide
from ..upload.any_upload import read_upload
from .admission import admit_frames, recognize_in_order, rescale_frames
from .evaluate import evaluate_run
from .frames import recognize_frames
from .params import StageParams
from .placing import FrameProgress, place_frames
from .run_files import (
    StagedDir,
    departments_dict,
    virtual_map_dict,
    write_departments_csv,
    write_json,
    write_poses_csv,
)
from .selection import select_frames
from .stage_clock import StageClock

log = logging.getLogger(__name__)


def _no_progress(done: int, total: int) -> None:
    return None


@dataclass(frozen=True, slots=True, eq=False)
class RunResult:
    """What :func:`process_run` produced (the files are in ``out``)."""

    out: Path
    objects: tuple[SoftObject, ...]
    spans: tuple[DepartmentSpan, ...]
    report: RunReport
    virtual_objects: tuple[SoftObject, ...] = ()
    """The virtual map before segmentation and relabelling (to re-segment with other parameters)."""
    sides: tuple[ShelfSide, ...] = ()
    """The shelf sides the objects refer to."""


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
    clock = StageClock()
    p = params or StageParams()
    grid = load_map(map_path)
    catalog = load_catalog(catalog_path)
    truth = _load_truth(truth_path, catalog)
    upload = read_upload(upload_path)
    localization: dict[str, Any] = {"scan_matching": False}
    if p.scan_match.enabled:
        with clock.stage("localization"):
            fix = correct_track(upload.poses, upload.scans, grid, p.scan_match)
        upload = dataclasses.replace(upload, poses=fix.poses)
        localization = fix.summary()
    extraction = extract_shelves(grid, p.shelves)
    sides = shelf_sides(extraction.shelves, grid, p.shelves).sides
    ppm = upload.camera.fx / p.shelves.offset_m
    t_lib = time.perf_counter()
    with clock.stage("library"):
        library = build_library(catalog, p.recognition, pixels_per_metre=ppm)
    lib_seconds = time.perf_counter() - t_lib
    recognizer = functools.partial(
        recognize_frames,
        catalog_root=catalog.root,
        library=library,
        params=p.recognition,
        pixels_per_metre=ppm,
        workers=p.process.workers,
        pool=p.process.pool,
    )
    frames = upload.frames
    admitted = admit_frames(
        dataclasses.replace(upload, frames=lambda: clock.timed(frames(), "decode")),
        sides,
        p.shelves.offset_m,
        ingest=p.ingest,
        projection=p.projection,
        rescale_tolerance=p.process.rescale_tolerance,
        max_rescale=p.process.max_rescale,
    )
    selected = select_frames(
        clock.timed(admitted, "admission"),
        upload.camera,
        min_views=p.process.min_views,
        edge_margin_frac=p.process.edge_margin_frac,
        projection=p.projection,
    )
    scaled = clock.timed(rescale_frames(clock.timed(selected, "admission")), "admission")
    t_frames = time.perf_counter()
    placed, counts, used_views = place_frames(
        recognize_in_order(scaled, recognizer), upload, catalog, p, progress, clock
    )
    frame_seconds = time.perf_counter() - t_frames

    with clock.stage("segmentation"):
        objects = build_virtual_map(placed, catalog, p.virtual_map, face_lengths={s.id: s.face_length for s in sides})
        spans, final = segment_sides(objects, sides, catalog, p.segmentation)
    # coverage from the upload itself: what the usable frames saw of the side each was assigned to
    with clock.stage("coverage"):
        coverage = side_coverage(
            upload.camera,
            np.asarray([pose for pose, _ in used_views], dtype=np.float64).reshape(-1, 3),
            [CoverageSide.from_shelf_side(s) for s in sides],
            p.coverage,
            occlusion=OcclusionGrid.from_grid(grid),
            frame_sides=[side_id for _, side_id in used_views],
        )
        unfilmed = {c.side_id: unfilmed_stretches(c, p.process.not_filmed_min_m) for c in coverage}
    spans = cut_spans(spans, unfilmed)
    final = renumber(final)
    dept_of = _object_departments(final, spans)
    warnings = (*coverage_warnings(coverage, p.coverage.filmed_fraction), *_warnings(counts, len(placed), catalog))
    if not counts.used or not final:
        # an empty result must not replace an earlier RUN_DIR: that would lose the last good map
        skipped_text = ", ".join(f"{n} {k}" for k, n in sorted(counts.skipped.items())) or "none"
        why = warnings[-1] if warnings else "no product could be placed on a shelf side"
        raise NothingUsableError(
            f"{upload_path}: nothing usable: {why} (of {counts.total} frames skipped: {skipped_text}); "
            f"{out} not written"
        )
    for w in warnings:
        log.warning(w)
    vm_doc = virtual_map_dict(final, catalog)
    dep_doc = departments_dict(
        spans,
        sides,
        catalog,
        filmed_fraction={c.side_id: c.filmed_fraction for c in coverage},
        not_filmed=unfilmed,
    )
    report = RunReport(
        inputs=ReportInputs(str(upload_path), str(map_path), str(catalog_path), _str_or_none(truth_path)),
        frames=counts,
        detections=len(placed),
        objects=len(final),
        sides_with_departments=len({s.side_id for s in spans}),
        sides_total=len(sides),
        timings_s={"library": round(lib_seconds, 3), "frames": round(frame_seconds, 3)},
        frames_per_second=round(counts.used / frame_seconds, 3) if frame_seconds > 0 else None,
        workers=p.process.workers,
        localization=localization,
        coverage=coverage_entry(coverage, p.coverage.filmed_fraction),
        warnings=warnings,
        metrics=None if truth is None else evaluate_run(dep_doc, vm_doc["objects"], truth),
    )
    with StagedDir(out) as stage:
        with clock.stage("rendering"):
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
        wall = time.perf_counter() - t_start
        stages = StageTimings(**clock.seconds(), wall=wall)
        report = dataclasses.replace(report, seconds=round(wall, 3), stages_s=stages)
        write_report(report, stage / "report.json")
    log.info("processed %s: %d/%d frames used, %d objects", upload_path, counts.used, counts.total, len(final))
    return RunResult(Path(out), tuple(final), tuple(spans), report, tuple(objects), tuple(sides))


def _warnings(counts: FrameCounts, detections: int, catalog: Catalog) -> tuple[str, ...]:
    """What a person must know about a degraded run."""
    out = []
    if counts.used and not detections:
        out.append(
            f"no product of catalog {catalog.root} was recognized in {counts.used} usable frames: "
            "is it the catalog of this store?"
        )
    if not counts.used:
        out.append("no frame could be used (see frames.skipped): check the map and the upload belong together")
    return tuple(out)


def _str_or_none(path: str | Path | None) -> str | None:
    return None if path is None else str(path)


def _object_departments(objects: list[SoftObject], spans: list[DepartmentSpan]) -> dict[int, str]:
    """Department id of the span each object's centre falls in."""
    out: dict[int, str] = {}
    for o in objects:
        for s in spans:
            if s.side_id == o.side_id and s.start_m <= o.along_m <= s.end_m:
                out[o.id] = s.department_id
                break
    return out


def _load_truth(path: str | Path | None, catalog: Catalog) -> TruthDocument | None:
    """Read a truth file and check its departments exist in the catalog (a mismatched pair is an input error)."""
    if path is None:
        return None
    doc = read_truth(path)
    known = {d.id for d in catalog.departments}
    unknown = sorted({d["department_id"] for s in doc["sides"] for d in s["departments"]} - known)
    if unknown:
        raise CatalogError(f"{path}: departments {', '.join(unknown)} are not in catalog {catalog.root}")
    return doc
