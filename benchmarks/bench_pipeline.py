"""End to end on the model store: department and recognition metrics, speed and memory, several seeds.

Each case simulates the model store (preset ``model``) with a seed, drives and films it, processes the upload
with 2 workers and scores it against the truth. Cases: the full store (movable box + glass door), without the
box, and without the glass, so the hard cases show. Prints a table and writes section "End to end on the model
store (paper Tables II, III)" of benchmarks/RESULTS.md.

The findings under the tables are computed from the main table (worst case over every case and seed against
each target), never written by hand. ``--findings-only`` recomputes them for the table already in RESULTS.md
without running anything.

Usage: ``python benchmarks/bench_pipeline.py [--seeds 0 1 2] [--workers 2] [--findings-only]``.
"""

from __future__ import annotations

import argparse
import datetime
import resource
import statistics
import tempfile
import time
from pathlib import Path
from typing import Any

from _results import RESULTS, machine, write_section

from retailmap.catalog import load_catalog
from retailmap.documents.truth import read_truth
from retailmap.mapping.departments import SegmentationParams, segment_sides
from retailmap.mapping.virtual_map import renumber
from retailmap.processing.evaluate import evaluate_run
from retailmap.processing.job import process_run
from retailmap.processing.params import ProcessParams, StageParams
from retailmap.processing.run_files import departments_dict, virtual_map_dict
from retailmap.sim.params import preset
from retailmap.sim.run import RunParams, simulate_run
from retailmap.sim.store import generate_store
from retailmap.sim.write import write_store

CASES: dict[str, dict[str, Any]] = {
    "full (box + glass)": {},
    "no box": {"obstacle": False},
    "no glass": {"glass_sections": 0},
}


def one(case: dict[str, Any], seed: int, workers: int, root: Path) -> dict[str, Any]:
    store = generate_store(preset("model", **case), seed)
    paths = write_store(store, root / "store")
    t = time.perf_counter()
    run = simulate_run(store, paths.truth, paths.root, params=RunParams(fps=4.0), rng=seed)
    sim_s = time.perf_counter() - t
    res = process_run(
        run.bundle,
        paths.map_yaml,
        paths.catalog,
        root / "run",
        params=StageParams(process=ProcessParams(workers=workers)),
        truth_path=paths.truth,
    )
    rep = res.report
    m = rep.metrics or {}
    snapped = _snapped_metrics(res, paths.catalog, paths.truth)
    return {
        "snap_len_pct": snapped["department_length_error_pct"],
        "snap_label_max": max(snapped["shelf_labelling_error_pct"].values()),
        "len_pct": m["department_length_error_pct"],
        "len_cm": m["department_length_error_cm"],
        "label_max": max(m["shelf_labelling_error_pct"].values()),
        "label_by": m["shelf_labelling_error_pct"],
        "cls": m["classification_accuracy_pct"],
        "ratio": m["recognized_objects_ratio"],
        "loc": m["localization_error_m"],
        "fps": rep.frames_per_second,
        "frames": rep.frames.total,
        "drive_s": run.duration_s,
        "sim_s": sim_s,
        "proc_s": rep.seconds,
    }


def _snapped_metrics(res: Any, catalog_path: Path, truth_path: Path) -> dict[str, Any]:
    """Re-segment the run's virtual map with boundaries snapped to the store's standard section width."""
    truth = read_truth(truth_path)
    catalog = load_catalog(catalog_path)
    params = SegmentationParams(section_width_m=float(truth["section_width_m"]))
    spans, objs = segment_sides(res.virtual_objects, res.sides, catalog, params)
    vm = virtual_map_dict(renumber(objs), catalog)
    return evaluate_run(departments_dict(spans, res.sides, catalog), vm["objects"], truth)


def fmt(vals: list[float], nd: int = 2) -> str:
    if len(vals) == 1:
        return f"{vals[0]:.{nd}f}"
    return f"{statistics.median(vals):.{nd}f} ({min(vals):.{nd}f}-{max(vals):.{nd}f})"


TITLE = "End to end on the model store (paper Tables II, III)"
KEYS = (
    *("len_pct", "len_cm", "label_max", "snap_len_pct", "snap_label_max"),
    *("cls", "ratio", "loc", "fps", "frames", "drive_s", "sim_s", "proc_s"),
)


#: (what, table column, worst is the "max" or the "min", comparison, threshold, unit); columns of ``render``'s table.
TARGETS = (
    ("department length error", 1, "max", "<", 5.0, " %"),
    ("worst department labelling error", 3, "max", "<", 5.0, " %"),
    ("classification accuracy", 5, "min", ">", 95.0, " %"),
    ("processing speed", 8, "min", ">=", 4.0, " frames/s"),
)


def _cell(text: str) -> tuple[float, float, float]:
    """``median (min-max)`` or a single value -> (median, min, max)."""
    text = text.strip()
    if "(" not in text:
        v = float(text)
        return v, v, v
    med, rng = text.split("(", 1)
    lo, hi = rng.rstrip(")").split("-")
    return float(med), float(lo), float(hi)


def findings(table_rows: list[str]) -> str:
    """Findings computed from the main table's rows: each target's worst case, snapping, the hard cases."""
    cases = [[c.strip() for c in row.strip().strip("|").split("|")] for row in table_rows]
    lines = ["Findings (computed by the script from the table above; worst case over every case and seed):", ""]
    missed = []
    for what, col, worst, op, limit, unit in TARGETS:
        vals = [(_cell(c[col])[2 if worst == "max" else 1], c[0]) for c in cases]
        value, case = (max if worst == "max" else min)(vals, key=lambda v: v[0])
        ok = {"<": value < limit, ">": value > limit, ">=": value >= limit}[op]
        failing = [n for v, n in vals if not {"<": v < limit, ">": v > limit, ">=": v >= limit}[op]]
        lines.append(
            f"- {what}: worst {value:g}{unit} ({case}); target {op} {limit:g}{unit}: "
            + ("met in every case" if ok else f"NOT met in {', '.join(failing)}")
        )
        if not ok:
            missed.append(what)
    lines += [
        "",
        f"{len(TARGETS) - len(missed)} of {len(TARGETS)} targets met in every case on every seed"
        + (f"; not met: {', '.join(missed)}." if missed else "."),
    ]
    snap = [(c[0], _cell(c[1]), *(_cell(x) for x in c[4].split("/"))) for c in cases]
    lower = sum(s_len[0] < base[0] for _, base, s_len, _ in snap)
    label_up = sum(s_lab[2] > _cell(c[3])[2] for c, (_, _, _, s_lab) in zip(cases, snap, strict=True))
    lines.append(
        f"Boundaries snapped to the store's sections: median length error lower in {lower} of {len(snap)} cases, "
        f"worst labelling error higher in {label_up} of {len(snap)}."
    )
    full = next((c for c in cases if c[0].startswith("full")), None)
    if full is not None:
        for c in cases:
            if c is full:
                continue
            d_len = _cell(c[1])[0] - _cell(full[1])[0]
            d_cls = _cell(c[5])[0] - _cell(full[5])[0]
            lines.append(
                f"{c[0]} against {full[0]} (medians): length error {d_len:+.2f} points, classification "
                f"{d_cls:+.2f} points."
            )
    return "\n".join(lines)


def _row(name: str, results: list[dict[str, Any]]) -> str:
    col = {k: [float(r[k]) for r in results] for k in KEYS}
    return (
        f"| {name} | {fmt(col['len_pct'])} | {fmt(col['len_cm'], 1)} | {fmt(col['label_max'])} | "
        f"{fmt(col['snap_len_pct'])} / {fmt(col['snap_label_max'])} | "
        f"{fmt(col['cls'])} | {fmt(col['ratio'], 3)} | {fmt(col['loc'], 3)} | {fmt(col['fps'])} | "
        f"{fmt([s / d for s, d in zip(col['sim_s'], col['drive_s'], strict=True)], 2)} |"
    )


def render(args: argparse.Namespace, rows: list[str], per_dep: dict[str, list[dict[str, Any]]]) -> str:
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    child_mb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    deps = sorted(next(iter(per_dep.values()))[0]["label_by"])
    dep_rows = [
        f"| {name} | " + " | ".join(fmt([r["label_by"][d] for r in results]) for d in deps) + " |"
        for name, results in per_dep.items()
    ]
    return "\n".join(
        [
            machine(),
            "",
            f"Seeds {args.seeds}, {args.workers} recognition workers, 4 frames/s at 640 x 480, robot at 0.5 m/s. "
            "Cells: median (min-max) over seeds. Targets (docs/design.md section 12): department length error < 5 %, "
            "every department's shelf labelling error < 5 %, classification accuracy > 95 %, >= 4 frames/s. "
            "Paper: 12.25 % (13.3 cm), 7.65-35 %, 86.84 %.",
            "",
            "| case | dept length error % | cm | worst dept labelling error % | snapped to sections: length / worst "
            "labelling % | classification % | recognized ratio | localization m | frames/s processed | simulated "
            "run time / drive time |",
            "|---|---|---|---|---|---|---|---|---|---|",
            *rows,
            "",
            "Shelf labelling error per department, % of its true shelf length labelled otherwise (paper Table III):",
            "",
            "| case | " + " | ".join(deps) + " |",
            "|---|" + "---|" * len(deps),
            *dep_rows,
            "",
            "Snapped to sections: the same run's virtual map segmented again with department boundaries snapped to "
            "the store's standard section width (`SegmentationParams.section_width_m`, the truth file's "
            "`section_width_m`, off by default), scored the same way.",
            "",
            f"Peak memory: main process {peak_mb:.0f} MB"
            + (f", largest worker process {child_mb:.0f} MB" if child_mb else " (the workers are its threads)")
            + " (max RSS). Frames are streamed (at most 2 x workers in flight), so memory does not grow with the "
            "video's length.",
            "",
            findings(rows),
        ]
    )


def refresh_findings() -> str:
    """Recompute the findings of the section already in RESULTS.md from its own table (nothing is run)."""
    text = RESULTS.read_text(encoding="utf-8")
    head = f"## {TITLE}"
    start = text.index(head) + len(head)
    end = text.find("\n## ", start)
    body = text[start : end if end >= 0 else len(text)].strip()
    measured = body.split("\nFindings", 1)[0].rstrip()
    lines = measured.splitlines()
    first = next(i for i, ln in enumerate(lines) if ln.startswith("| case | dept length"))
    rows = [ln for ln in lines[first + 2 :] if ln.startswith("| ")]
    rows = rows[: next((i for i, ln in enumerate(rows) if ln.startswith("| case")), len(rows))]
    stamp = datetime.datetime.now().strftime("%Y-%m-%d %H:%M")
    return f"{measured}\n\n{findings(rows)}\n(Findings recomputed from this table on {stamp} by `--findings-only`.)"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--cases", nargs="+", default=list(CASES))
    ap.add_argument("--no-write", action="store_true")
    ap.add_argument("--findings-only", action="store_true", help="recompute the findings of the table in RESULTS.md")
    args = ap.parse_args()
    if args.findings_only:
        body = refresh_findings()
        print(body)
        if not args.no_write:
            write_section(TITLE, body)
        return
    rows: list[str] = []
    per_dep: dict[str, list[dict[str, Any]]] = {}
    for name in args.cases:
        results = []
        for seed in args.seeds:
            with tempfile.TemporaryDirectory() as tmp:
                r = one(CASES[name], seed, args.workers, Path(tmp))
            results.append(r)
            print(name, seed, {k: v for k, v in r.items() if k != "label_by"}, flush=True)
        per_dep[name] = results
        rows.append(_row(name, results))
        body = render(args, rows, per_dep)
        print(body)
        if not args.no_write:  # after every case, so a partial run still records what it measured
            write_section(TITLE, body)


if __name__ == "__main__":
    main()
