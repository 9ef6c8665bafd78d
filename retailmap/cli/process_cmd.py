"""``retailmap process UPLOAD --map MAP.yaml --catalog CATALOG --out RUN_DIR``: the department map of a run."""

from __future__ import annotations

import argparse
import dataclasses
import logging
import os
import sys
from pathlib import Path

from tqdm import tqdm

from ..config import params_from_config
from ..documents.report import RunReport
from ..localization import ScanMatchParams
from ..mapping.coverage import CoverageParams
from ..mapping.departments import SegmentationParams
from ..mapping.projection import ProjectionParams
from ..mapping.virtual_map import VirtualMapParams
from ..out_paths import check_output_dir
from ..processing.job import process_run
from ..processing.params import ProcessParams, StageParams
from ..recognition.params import RecognitionParams
from ..shelves.params import ShelfParams
from ..upload.ingest import IngestParams
from .args import positive_float, positive_int
from .catalog_cmd import add_cache_option, use_cache_option

log = logging.getLogger(__name__)


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the ``process`` subcommand."""
    p = sub.add_parser(
        "process",
        help="process an uploaded run into a department map (images, tables, report)",
        description=(
            "Read an uploaded run (bundle folder or rosbag2/ROS1 bag), recognize the products in every frame "
            "against the catalog, place them on the shelf sides of the map, build the virtual map, segment each "
            "side into departments, and write RUN_DIR: department_map.png, virtual_map.png, departments.json/"
            ".csv, virtual_map.json, report.json. RUN_DIR is replaced only when processing succeeds."
        ),
    )
    p.add_argument("upload", type=Path, help="bundle folder or bag")
    p.add_argument("--map", required=True, type=Path, help="the store's map_server YAML")
    p.add_argument("--catalog", required=True, type=Path, help="planogram catalog folder")
    p.add_argument("--out", required=True, type=Path, help="RUN_DIR to write")
    p.add_argument("--truth", type=Path, help="ground truth (truth.json) to evaluate against")
    p.add_argument(
        "--workers",
        type=positive_int,
        help=f"recognition worker processes (default: {min(2, cpu_count())}; at most the machine's cores)",
    )
    p.add_argument(
        "--section-width",
        type=positive_float,
        metavar="M",
        help="the store's standard shelf section width in metres (e.g. 1.22 for 4 ft gondolas): department "
        "boundaries snap to its multiples along each side; default off (or [segmentation] section_width_m)",
    )
    p.add_argument(
        "--config",
        type=Path,
        help="TOML with tables [process] [ingest] [shelves] [recognition] [projection] [virtual_map] [segmentation]",
    )
    add_cache_option(p)
    p.set_defaults(func=run)


def cpu_count() -> int:
    """The cores this process may run on (its affinity mask where the platform has one)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def cap_workers(params: ProcessParams) -> ProcessParams:
    """``params`` with ``workers`` capped at the machine's cores (saying so on standard error)."""
    cores = cpu_count()
    if params.workers <= cores:
        return params
    print(f"retailmap: {params.workers} workers capped at this machine's {cores} cores", file=sys.stderr)
    return dataclasses.replace(params, workers=cores)


def stage_params(config: Path | None, workers: int | None, section_width: float | None = None) -> StageParams:
    """All stage parameters from ``--config``, with ``--workers`` and ``--section-width`` applied."""
    default_workers = ProcessParams(workers=min(2, cpu_count()))
    return StageParams(
        process=params_from_config(ProcessParams, config, "process", {"workers": workers}, base=default_workers),
        ingest=params_from_config(IngestParams, config, "ingest"),
        shelves=params_from_config(ShelfParams, config, "shelves"),
        recognition=params_from_config(RecognitionParams, config, "recognition"),
        projection=params_from_config(ProjectionParams, config, "projection"),
        virtual_map=params_from_config(VirtualMapParams, config, "virtual_map"),
        segmentation=params_from_config(SegmentationParams, config, "segmentation", {"section_width_m": section_width}),
        scan_match=params_from_config(ScanMatchParams, config, "scan_match"),
        coverage=params_from_config(CoverageParams, config, "coverage"),
    )


def run(args: argparse.Namespace) -> int:
    """Process with a progress bar, then print the summary and the metrics if truth was given."""
    use_cache_option(args)
    check_output_dir(args.out, (args.upload, args.map, args.catalog, args.truth, args.config), marker="report.json")
    params = stage_params(args.config, args.workers, args.section_width)
    params = dataclasses.replace(params, process=cap_workers(params.process))
    bars: list[tqdm] = []  # opened at the first frame, so input errors before it stay one line

    def tick(done: int, total: int) -> None:
        if not bars:
            bars.append(tqdm(total=total, desc="frames", unit="frame"))
        bars[0].update(max(0, done - bars[0].n))

    try:
        res = process_run(
            args.upload,
            args.map,
            args.catalog,
            args.out,
            params=params,
            truth_path=args.truth,
            progress=tick,
        )
    finally:
        for bar in bars:
            bar.close()
    print_summary(res.report, args.out)
    return 0


def print_summary(report: RunReport, out: Path) -> None:
    """A few lines a person reads after a run."""
    fr = report.frames
    skipped = ", ".join(f"{n} {k}" for k, n in fr.skipped.items()) or "none"
    print(
        f"frames: {fr.used} of {fr.total} used (skipped: {skipped}; {fr.rescaled} brought to the "
        f"library's scale); {report.frames_per_second} frames/s"
    )
    if fr.recognized is not None and fr.recognized < fr.used:
        print(f"frames recognized: {fr.recognized} of {fr.used} (the others' shelf is seen by enough of them)")
    if report.stages_s is not None:
        st = report.stages_s.to_json()
        wall = st.pop("wall")
        parts = ", ".join(f"{k} {v:.1f}" for k, v in st.items())
        print(f"seconds: {wall:.1f} in all; per stage {parts} (recognition summed over {report.workers} workers)")
    print(f"objects: {report.objects}; sides with departments: {report.sides_with_departments} of {report.sides_total}")
    cov = report.coverage
    if cov:
        print(f"sides filmed (>= 90 % of their length): {cov['sides_filmed']} of {cov['sides_total']}")
    loc = report.localization
    if loc and loc.get("scan_matching"):
        rejected = sum(loc["scans_rejected"].values())
        print(
            f"poses: {loc['poses_corrected']} of {loc['poses_total']} corrected by scan matching "
            f"({loc['scans_matched']} scans matched, {rejected} rejected; median shift {loc['median_shift_m']} m)"
        )
    m = report.metrics
    if m is not None:
        print(
            f"department length error {m['department_length_error_pct']} % ({m['department_length_error_cm']} cm), "
            f"classification accuracy {m['classification_accuracy_pct']} % of {m['objects_total']} objects "
            f"(precision {m['object_precision_pct']} %, recall {m['object_recall_pct']} %), "
            f"recognized objects {m['recognized_objects_ratio']}"
        )
    for w in report.warnings:
        print(f"warning: {w}", file=sys.stderr)
    for name in ("department_map.png", "virtual_map.png", "departments.csv", "poses.csv", "report.json"):
        print(f"wrote {out / name}")
