"""``retailmap compliance RUN_DIR --planogram FILE --out DIR``: a processed run against the store's plan."""

from __future__ import annotations

import argparse
import csv
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

from ..catalog import load_catalog
from ..compliance import check_compliance, compliance_document
from ..maps import OccupancyGrid, load_map
from ..memory.run_docs import SideRecord, read_run
from ..out_paths import check_output_dir
from ..planogram import read_planogram
from ..render import save_image
from ..render.canvas import Canvas, Image, choose_scale

COLOURS = {
    "ok": (60, 170, 60),
    "missing": (0, 0, 230),
    "misplaced": (160, 0, 160),
    "wrong_department": (0, 140, 255),
    "not_filmed": (200, 200, 200),
}


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the ``compliance`` subcommand."""
    p = sub.add_parser(
        "compliance",
        help="planogram compliance of a processed run: missing, misplaced, wrong department, % per department",
        description=(
            "Check every planned facing of a planogram (planogram_db/<store>/planogram.csv) against RUN_DIR's "
            "recognized products: ok, missing (out of stock), misplaced (another product) or wrong department "
            "(a product the catalog does not allow there); compliance % per department. Writes "
            "DIR/compliance.json, DIR/compliance.csv and DIR/compliance.png."
        ),
    )
    p.add_argument("run_dir", type=Path, help="a folder written by `retailmap process`")
    p.add_argument("--planogram", required=True, type=Path, help="planogram.csv")
    p.add_argument("--out", required=True, type=Path, help="output folder (created)")
    p.add_argument("--catalog", type=Path, help="catalog folder (default: the one in RUN_DIR/report.json)")
    p.add_argument("--map", type=Path, help="map YAML for the picture (default: the one in RUN_DIR/report.json)")
    p.set_defaults(func=run)


def render_compliance(
    grid: OccupancyGrid, sides: tuple[SideRecord, ...], doc: dict[str, Any], checks: list[Any]
) -> Image:
    """Every planned facing as a dot in front of its shelf, coloured by what was found; legend per department."""
    canvas = Canvas(grid, choose_scale(grid))
    by_id = {s.side_id: s for s in sides}
    for s in sides:
        canvas.polyline(np.array([s.start, s.end]), (170, 170, 170), thickness=2)
    for c in checks:
        side = by_id[c.side_id]
        d = np.subtract(side.end, side.start)
        n = np.array([-d[1], d[0]]) / max(float(np.hypot(*d)), 1e-12)
        centre = np.array(c.position) + n * (0.1 + 0.14 * c.level)
        r = max(0.025, (c.end_m - c.start_m) / 2 - 0.005)
        u = d / max(float(np.hypot(*d)), 1e-12)
        quad = np.array([centre - u * r - n * 0.05, centre + u * r - n * 0.05, centre + u * r + n * 0.05,
                         centre - u * r + n * 0.05])  # fmt: skip
        canvas.polygon(quad, COLOURS[c.kind], fill_alpha=1.0, thickness=0)
    entries = [(f"{k.replace('_', ' ')}: {doc['summary'][k]}", COLOURS[k]) for k in COLOURS]
    entries += [(f"{d}: {v['compliance_pct']} %", (255, 255, 255)) for d, v in doc["departments"].items()]
    canvas.legend(entries, corner="outside")
    canvas.title(f"planogram compliance {doc['summary']['compliance_pct']} % of {doc['summary']['planned']} facings")
    return canvas.image


def run(args: argparse.Namespace) -> int:
    """Check, write JSON, CSV and picture, print the per-department table."""
    check_output_dir(args.out, [args.run_dir, args.planogram])
    docs = read_run(args.run_dir)
    rows = read_planogram(args.planogram)
    catalog_path = args.catalog or docs.catalog_path
    catalog = load_catalog(catalog_path, verify_images=False) if catalog_path else None
    checks, warnings = check_compliance(rows, docs.sides, docs.objects, catalog)
    if catalog is None:
        warnings.append("no catalog: wrong-department products counted as misplaced")
    doc = compliance_document(checks, warnings, run_dir=str(args.run_dir), planogram=str(args.planogram))
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "compliance.json").write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
    with (args.out / "compliance.csv").open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(["kind", "side_id", "level", "start_m", "end_m", "x", "y", "planned_product_id",
                    "found_product_id", "department_id"])  # fmt: skip
        for c in checks:
            w.writerow([c.kind, c.side_id, c.level, round(c.start_m, 4), round(c.end_m, 4), round(c.position[0], 4),
                        round(c.position[1], 4), c.planned, c.found or "", c.department_id])  # fmt: skip
    map_path = args.map or docs.map_path
    if map_path is not None:
        save_image(render_compliance(load_map(map_path), docs.sides, doc, checks), args.out / "compliance.png")
    print("| department | planned | not filmed | ok | missing | misplaced | wrong department | compliance % |")
    print("|---|---|---|---|---|---|---|---|")
    for d, v in [*doc["departments"].items(), ("all", doc["summary"])]:
        cells = [v[k] for k in ("planned", "not_filmed", "ok", "missing", "misplaced", "wrong_department")]
        print(f"| {d} | " + " | ".join(map(str, cells)) + f" | {v['compliance_pct']} |")
    if doc["summary"]["not_filmed"]:
        warnings.append(f"{doc['summary']['not_filmed']} planned facings lie outside what the run filmed: not checked")
    for wmsg in warnings:
        print(f"retailmap compliance: warning: {wmsg}", file=sys.stderr)
    return 0
