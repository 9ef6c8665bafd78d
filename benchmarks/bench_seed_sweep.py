"""Seed sweep end to end: every model-store seed run exactly as the README says, under both pose-noise settings.

For each seed and pose-noise setting the script runs the three commands a new user runs, as subprocesses of the
installed CLI and with no extra processing flags::

    retailmap simulate --out S --preset model --seed N --no-bag [--pose-noise harsh]
    retailmap process S/upload --map S/map.yaml --catalog S/planogram_db --out S/run
    retailmap evaluate S/run --truth S/truth.json --json S/metrics.json

and collects department length error, worst department labelling error, classification accuracy, object
precision / recall, coverage (``report.json``), and the pose error of the recorded and of the scan-matched poses
against the true trajectory. Prints a table (median, 90th percentile and worst seed per metric and setting)
and rewrites section "Seed sweep end to end (model store)" of benchmarks/RESULTS.md after every run, so a
partial sweep records what it measured. Results are also appended to ``--log`` (JSON lines) and read back
with ``--resume``.

Usage: ``nice -n 10 python benchmarks/bench_seed_sweep.py [--seeds 947 6 ...] [--noise typical harsh]``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
from _results import machine, write_section

from retailmap.localization import pose_error
from retailmap.upload.records import PoseTrack

TITLE = "Seed sweep end to end (model store)"
DEFAULT_SEEDS = [947, 6, 12, 10, 0, 1, 2, 3, 4, 5, 7, 8]
#: Targets of issue 8, for the worst seed.
TARGETS = {"len_pct": 5.0, "label_max": 5.0, "cls": 95.0}


def _cli(*args: str) -> None:
    cmd = [sys.executable, "-m", "retailmap", *args]
    done = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd[2:])} exited {done.returncode}: {done.stderr.strip()[-400:]}")


def _track(path: Path) -> PoseTrack:
    a = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return PoseTrack(a[:, 0].copy(), a[:, 1:4].copy())


def one(seed: int, noise: str, root: Path) -> dict[str, Any]:
    """Simulate, process and evaluate one seed (steps whose output is already in ``root`` are kept)."""
    s = root / f"s{seed}_{noise}"
    t = time.perf_counter()
    if not (s / "upload" / "poses.csv").is_file():
        sim = ["simulate", "--out", str(s), "--preset", "model", "--seed", str(seed), "--no-bag"]
        _cli(*sim, *(["--pose-noise", noise] if noise != "typical" else []))
    sim_s = time.perf_counter() - t
    t = time.perf_counter()
    if not (s / "run" / "report.json").is_file():
        catalog = s / "planogram_db"
        _cli(
            "process",
            str(s / "upload"),
            "--map",
            str(s / "map.yaml"),
            "--catalog",
            str(catalog),
            "--out",
            str(s / "run"),
        )
    proc_s = time.perf_counter() - t
    _cli("evaluate", str(s / "run"), "--truth", str(s / "truth.json"), "--json", str(s / "metrics.json"))
    m = json.loads((s / "metrics.json").read_text(encoding="utf-8"))
    rep = json.loads((s / "run" / "report.json").read_text(encoding="utf-8"))
    truth = json.loads((s / "truth.json").read_text(encoding="utf-8"))
    traj = truth["run"]["trajectory"]
    true_track = PoseTrack(np.asarray(traj["stamps"], float), np.asarray(traj["poses"], float))
    before = pose_error(_track(s / "upload" / "poses.csv"), true_track).stats()
    corrected = s / "run" / "poses.csv"
    after = pose_error(_track(corrected), true_track).stats() if corrected.is_file() else before
    cov = rep.get("coverage", {})
    fractions = [float(p["filmed_fraction"]) for p in cov.get("per_side", [])]
    labels = [v for v in m["shelf_labelling_error_pct"].values() if v is not None]
    worst_dep = max(m["shelf_labelling_error_pct"].items(), key=lambda kv: -1 if kv[1] is None else kv[1])[0]
    return {
        "seed": seed,
        "noise": noise,
        "len_pct": m["department_length_error_pct"],
        "label_max": max(labels) if labels else math.nan,
        "label_worst_dep": worst_dep,
        "cls": m["classification_accuracy_pct"],
        "precision": m.get("object_precision_pct"),
        "recall": m.get("object_recall_pct"),
        "objects": m.get("objects_total"),
        "misplaced_m": m.get("misplaced_length_m"),
        "off_face_m": m.get("off_face_length_m"),
        "invented": m.get("invented_departments", []),
        "sides_filmed": cov.get("sides_filmed"),
        "sides_total": cov.get("sides_total"),
        "min_filmed": min(fractions) if fractions else math.nan,
        "warnings": len(rep.get("warnings", [])),
        "completed": truth["run"].get("completed"),
        "pose_before_m": before["mean_m"],
        "pose_after_m": after["mean_m"],
        "pose_before_p90_m": before["p90_m"],
        "pose_after_p90_m": after["p90_m"],
        "yaw_before_deg": before["yaw_mean_deg"],
        "yaw_after_deg": after["yaw_mean_deg"],
        "sim_s": round(sim_s, 1),
        "proc_s": round(proc_s, 1),
    }


#: column -> (header, digits, worst is the largest?)
COLUMNS: dict[str, tuple[str, int, bool]] = {
    "len_pct": ("length error %", 2, True),
    "label_max": ("worst dept labelling error %", 2, True),
    "cls": ("classification %", 2, False),
    "precision": ("object precision %", 2, False),
    "recall": ("object recall %", 2, False),
    "min_filmed": ("least-filmed side (fraction)", 3, False),
    "pose_before_m": ("pose error recorded m", 3, True),
    "pose_after_m": ("pose error scan-matched m", 3, True),
}


def _stats(vals: list[float], largest_worst: bool) -> tuple[float, float, float]:
    a = np.asarray([v for v in vals if v is not None and math.isfinite(v)], dtype=float)
    if a.size == 0:
        return (math.nan, math.nan, math.nan)
    p90 = float(np.percentile(a, 90 if largest_worst else 10))
    return float(np.median(a)), p90, float(a.max() if largest_worst else a.min())


def _worst_seed(rows: list[dict[str, Any]], key: str, largest_worst: bool) -> int:
    ok = [r for r in rows if r[key] is not None and math.isfinite(r[key])]
    pick = max if largest_worst else min
    return int(pick(ok, key=lambda r: r[key])["seed"]) if ok else -1


def findings(results: list[dict[str, Any]], noises: list[str]) -> list[str]:
    """Sentences computed from the results: targets met or missed for the worst seed, pose error reduction."""
    out = []
    for noise in noises:
        rows = [r for r in results if r["noise"] == noise]
        if not rows:
            continue
        misses = []
        for key, target in TARGETS.items():
            header, nd, largest = COLUMNS[key]
            worst = _stats([r[key] for r in rows], largest)[2]
            seed = _worst_seed(rows, key, largest)
            ok = worst < target if largest else worst > target
            if not ok:
                misses.append(f"{header} {worst:.{nd}f} (seed {seed}, target {'<' if largest else '>'} {target:g})")
        ratio = [r["pose_before_m"] / r["pose_after_m"] for r in rows if r["pose_after_m"] > 0]
        unfilmed = [r["seed"] for r in rows if r["sides_filmed"] is not None and r["sides_filmed"] < r["sides_total"]]
        verdict = "every target holds for the worst seed" if not misses else "worst seed misses: " + "; ".join(misses)
        out.append(
            f"- `{noise}` ({len(rows)} seeds): {verdict}. Scan matching reduces the mean pose error "
            f"{min(ratio):.1f}x-{max(ratio):.1f}x (worst seed {min(ratio):.1f}x). "
            + (f"Seeds with a side filmed under 90 %: {unfilmed}." if unfilmed else "Every side filmed on every seed.")
        )
    return out


def render(results: list[dict[str, Any]], noises: list[str], load: str, note: str = "") -> str:
    head = "| pose noise | seeds | " + " | ".join(h for h, _, _ in COLUMNS.values()) + " |"
    lines = [
        machine() + f" Load average while running: {load}.",
        "",
        "Each seed runs `simulate --preset model --seed N --no-bag [--pose-noise harsh]`, then `process` and "
        "`evaluate` with no extra flags (the README's commands), as subprocesses. Cells: median / 90th percentile "
        "/ worst seed (worst = largest error, smallest accuracy or coverage). Targets for the worst seed (issue 8): "
        "length error < 5 %, every department's labelling error < 5 %, classification > 95 %. Classification counts "
        "every reported object (unmatched and duplicate objects are errors); length error charges misplaced, "
        "off-face and invented departments.",
        "",
        head,
        "|---|---|" + "---|" * len(COLUMNS),
    ]
    for noise in noises:
        rows = [r for r in results if r["noise"] == noise]
        if not rows:
            continue
        cells = []
        for key, (_, nd, largest) in COLUMNS.items():
            med, p90, worst = _stats([r[key] for r in rows], largest)
            cells.append(f"{med:.{nd}f} / {p90:.{nd}f} / {worst:.{nd}f} (s{_worst_seed(rows, key, largest)})")
        lines.append(f"| {noise} | {len(rows)} | " + " | ".join(cells) + " |")
    lines += [
        "",
        "Per seed:",
        "",
        "| seed | noise | length % | worst dept % (which) | classification % | precision % | recall % | sides "
        "filmed | misplaced / off-face m | pose error m recorded -> matched | completed | sim s | process s |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in sorted(results, key=lambda r: (r["noise"], r["seed"])):
        lines.append(
            f"| {r['seed']} | {r['noise']} | {r['len_pct']:.2f} | {r['label_max']:.2f} ({r['label_worst_dep']}) | "
            f"{r['cls']:.2f} | {r['precision']:.2f} | {r['recall']:.2f} | {r['sides_filmed']}/{r['sides_total']} | "
            f"{r['misplaced_m']:.2f} / {r['off_face_m']:.2f} | {r['pose_before_m']:.3f} -> {r['pose_after_m']:.3f} | "
            f"{r['completed']} | {r['sim_s']:.0f} | {r['proc_s']:.0f} |"
        )
    if note:
        lines += ["", note]
    lines += ["", "Findings (generated from the table):", "", *findings(results, noises)]
    return "\n".join(lines)


def _load() -> str:
    return " ".join(f"{v:.1f}" for v in os.getloadavg())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=DEFAULT_SEEDS)
    ap.add_argument("--noise", nargs="+", default=["typical", "harsh"], choices=["typical", "harsh"])
    ap.add_argument("--log", type=Path, help="append each result as a JSON line")
    ap.add_argument("--resume", action="store_true", help="skip (seed, noise) pairs already in --log")
    ap.add_argument("--work", type=Path, help="keep every run in this folder (reused when present)")
    ap.add_argument("--report-only", action="store_true", help="only render --log (several logs: comma-separated)")
    ap.add_argument("--note", default="", help="a line on how the runs were made, printed under the table")
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args()
    results: list[dict[str, Any]] = []
    if (args.resume or args.report_only) and args.log:
        for log in str(args.log).split(","):
            if Path(log).is_file():
                lines = Path(log).read_text(encoding="utf-8").splitlines()
                results += [json.loads(line) for line in lines if line.strip()]
    if args.report_only:
        body = render(results, args.noise, _load(), args.note)
        print(body)
        if not args.no_write:
            write_section(TITLE, body)
        return
    done = {(r["seed"], r["noise"]) for r in results}
    loads = []
    # two seeds at a time under every setting, so a cut-short sweep still has both settings for the first seeds
    order = [(s, n) for i in range(0, len(args.seeds), 2) for n in args.noise for s in args.seeds[i : i + 2]]
    for seed, noise in order:
        if (seed, noise) in done:
            continue
        with tempfile.TemporaryDirectory() as tmp:
            try:
                r = one(seed, noise, args.work or Path(tmp))
            except RuntimeError as exc:
                print(f"seed {seed} {noise}: FAILED {exc}", flush=True)
                continue
        results.append(r)
        loads.append(_load())
        print(json.dumps(r), flush=True)
        if args.log:
            with args.log.open("a", encoding="utf-8") as fh:
                fh.write(json.dumps(r) + "\n")
        body = render(results, args.noise, loads[-1], args.note)
        if not args.no_write:
            write_section(TITLE, body)
    print(render(results, args.noise, loads[-1] if loads else _load(), args.note))


if __name__ == "__main__":
    main()
