"""``retailmap evaluate RUN_DIR --truth truth.json``: the paper's tables for a processed run."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from ..documents.schema import DEPARTMENTS, VIRTUAL_MAP, check_doc
from ..documents.truth import read_truth
from ..errors import InputError
from ..inputs import load_json
from ..out_paths import check_output_file
from ..processing.evaluate import evaluate_run


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the ``evaluate`` subcommand."""
    p = sub.add_parser(
        "evaluate",
        help="score a processed run against ground truth (department lengths, labelling, classification)",
        description=(
            "Compare RUN_DIR's departments and virtual objects with a truth file: per department the true and "
            "measured shelf length and its error (paper Table II) and the share of its shelf labelled otherwise "
            "(Table III); classification accuracy, recognized-objects ratio and object localization error."
        ),
    )
    p.add_argument("run_dir", type=Path, help="a folder written by `retailmap process`")
    p.add_argument("--truth", required=True, type=Path, help="truth.json")
    p.add_argument("--json", type=Path, help="also write the metrics as JSON here")
    p.set_defaults(func=run)


def _load(path: Path, schema: Any) -> Any:
    if not path.exists():
        raise InputError(f"{path}: not found (is this a RUN_DIR written by `retailmap process`?)")
    doc = load_json(path)
    check_doc(doc, schema, path)
    return doc


def run(args: argparse.Namespace) -> int:
    """Evaluate, print the tables, optionally write JSON."""
    if args.json:
        check_output_file(args.json, option="--json")
    if not args.run_dir.is_dir():
        raise InputError(f"{args.run_dir}: RUN_DIR not found (or not a folder)")
    deps = _load(args.run_dir / "departments.json", DEPARTMENTS)
    objs = _load(args.run_dir / "virtual_map.json", VIRTUAL_MAP)["objects"]
    truth = read_truth(args.truth)
    m = evaluate_run(deps, objs, truth)
    names = {k: v["name"] for k, v in deps.get("totals", {}).items()}
    print(
        "| department | true m | measured m | misplaced m | off-face m | length error % | length error cm "
        "| labelling error % |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for dep, row in m["per_department"].items():
        extra = " (not in the truth)" if dep in m["invented_departments"] else ""
        cells = [f"{names.get(dep, dep)}{extra}", f"{row['true_m']:.2f}", f"{row['measured_m']:.2f}"]
        cells += [f"{row['misplaced_m']:.2f}", f"{row['off_face_m']:.2f}", str(row["length_error_pct"])]
        cells += [str(row["length_error_cm"]), str(row["labelling_error_pct"])]
        print("| " + " | ".join(cells) + " |")
    print(f"mean department length error: {m['department_length_error_pct']} % ({m['department_length_error_cm']} cm)")
    print(
        f"length in the wrong place: {m['misplaced_length_m']} m on faces without that department, "
        f"{m['off_face_length_m']} m off every true face"
    )
    print(
        f"classification accuracy: {m['classification_accuracy_pct']} % of {m['objects_total']} objects  "
        f"object precision: {m['object_precision_pct']} %  recall: {m['object_recall_pct']} % "
        f"({m['objects_unmatched']} near no product, {m['objects_duplicate']} duplicates)  "
        f"recognized objects ratio: {m['recognized_objects_ratio']}  "
        f"localization error: {m['localization_error_m']} m"
    )
    if args.json:
        args.json.write_text(json.dumps(m, indent=1) + "\n", encoding="utf-8")
        print(f"wrote {args.json}")
    return 0
