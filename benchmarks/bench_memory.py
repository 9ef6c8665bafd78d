"""Store memory across runs: change reports between two runs of a store, against the simulator's truth.

Per seed: simulate a small store (3 shelving units, 11 sides, 6 departments, 64 products, the movable box and
a glass door), process its run; simulate it again after seeded changes (``simulate --revisit``: one department
swap and one resize by a whole section, two product exchanges, four facings emptied), process that run; record
both with ``history add`` and score ``changes --truth``. For the unchanged-store check, the store is simulated
again with no changes (a new run seed; the box moves) and the change report must be empty.

Goals (issue 11): department changes of >= one section precision and recall >= 95 %, gaps of >= one facing
precision and recall >= 90 %, worst seed; no change reported between two runs of an unchanged store. Prints
the table and writes section "Store memory: changes between runs" of benchmarks/RESULTS.md.

Seeds 21 and 22 were looked at while the gap and move rules were made (``--tuned-on``); the others are held
back and reported separately, and ``--fresh`` seeds (never looked at before this scoring) apart again, with the
worst of held back and fresh together. Every seed also gets the unchanged-store check. Products moved have no
goal; they are scored as confirmed moves and with the possible (unconfirmed) ones added. Every emptied facing the
report missed (:func:`missed_gaps`), gap reported where none was emptied (:func:`false_gaps`), department change
reported wrong or missed (:func:`department_misses`) and item reported on an unchanged store
(:func:`unchanged_items`) is diagnosed from the runs (`memory_diagnosis.py`).

Usage: ``python benchmarks/bench_memory.py [--seeds 21 ... 29] [--unchanged-seeds ...] [--tuned-on 21 22]
[--fresh ...] [--jobs 2] [--work DIR]`` (``--work`` keeps the simulated and processed runs, and reuses them when
run again).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

from _results import machine, write_section
from memory_diagnosis import department_misses, false_gaps, missed_gaps, unchanged_items
from memory_table import changes_reported, goal_lines, mm, table, worst

from retailmap.memory.shelf_view import ViewParams

VIEWS = ViewParams()

FPS = 2.0
SMALL_STORE = """[store]
floor_width_m = 8.0
floor_depth_m = 7.5
unit_rows = 2
unit_cols = 1
perimeter_walls = ["top"]
perimeter_sections = 4
"""
UNCHANGED = """[revisit]
department_swaps = 0
department_resizes = 0
product_swaps = 0
facings_emptied = 0
"""


def _cli(*args: str, log: Path) -> None:
    with log.open("a") as fh:
        fh.write(f"$ retailmap {' '.join(args)}\n")
        fh.flush()
        subprocess.run([sys.executable, "-m", "retailmap", *args], check=True, stdout=fh, stderr=subprocess.STDOUT)


FRESH_RUNS: list[str] = []  # runs simulated or processed by this invocation (the others were reused)


def _store(root: Path, seed: int, config: Path, log: Path, revisit_of: Path | None = None) -> Path:
    if not (root / "upload" / "frames.csv").exists():
        FRESH_RUNS.append(str(root))
        extra = [] if revisit_of is None else ["--revisit", str(revisit_of)]
        _cli("simulate", "--out", str(root), "--seed", str(seed), "--config", str(config), "--fps", str(FPS),
             "--no-bag", *extra, log=log)  # fmt: skip
    run = root.with_name(root.name + "_run")
    if not (run / "departments.json").exists():
        FRESH_RUNS.append(str(run))
        _cli("process", str(root / "upload"), "--map", str(root / "map.yaml"), "--catalog",
             str(root / "planogram_db"), "--out", str(run), "--section-width", "0.9", log=log)  # fmt: skip
    return run


REUSE_CHANGES = False


def _changes(work: Path, name: str, runs: list[Path], truth: Path | None, log: Path) -> dict[str, Any]:
    db = work / f"{name}.db"
    out = work / f"{name}_changes"
    done = (out / "changes.json").exists() and (truth is None or (out / "metrics.json").exists())
    if not (REUSE_CHANGES and done):
        db.unlink(missing_ok=True)
        for r in runs:
            _cli("history", "add", str(r), "--db", str(db), "--store", name, log=log)
        _cli("changes", "--db", str(db), "--store", name, "--out", str(out),
             *([] if truth is None else ["--truth", str(truth)]), log=log)  # fmt: skip
    doc = json.loads((out / "changes.json").read_text())
    metrics = json.loads((out / "metrics.json").read_text()) if truth is not None else {}
    run_doc = json.loads((runs[-1] / "departments.json").read_text())
    filmed = sum(1 for sd in run_doc["sides"] if sd["departments"])
    return {"summary": doc["summary"], "metrics": metrics, "tolerance": doc["gap_tolerance"],
            "not_filmed": len(doc["not_filmed"]), "sides": f"{filmed}/{len(run_doc['sides'])}"}  # fmt: skip


def one_seed(seed: int, work: Path, unchanged: bool) -> dict[str, Any]:
    """Simulate, process and compare one seed's runs."""
    w = work / f"seed{seed}"
    w.mkdir(parents=True, exist_ok=True)
    cfg, cfg_same = w / "store.toml", w / "unchanged.toml"
    cfg.write_text(SMALL_STORE)
    cfg_same.write_text(SMALL_STORE + UNCHANGED)
    log = w / "log.txt"
    t = time.perf_counter()
    base = _store(w / "base", seed, cfg, log)
    changed = _store(w / "changed", seed + 1000, cfg, log, revisit_of=w / "base")
    truth = w / "changed" / "truth.json"
    res: dict[str, Any] = {"seed": seed, **_changes(w, "changed", [base, changed], truth, log)}
    res["missed_gaps"] = missed_gaps(truth, w / "changed_changes", base, changed)
    res["false_gaps"] = false_gaps(truth, w / "changed_changes", changed)
    res["department_misses"] = department_misses(truth, w / "changed_changes", base, changed)
    if unchanged:
        same = _store(w / "same", seed + 2000, cfg_same, log, revisit_of=w / "base")
        res["unchanged"] = _changes(w, "same", [base, same], None, log)["summary"]
        res["unchanged_items"] = unchanged_items(w / "same_changes", base)
    res["seconds"] = round(time.perf_counter() - t)
    return res


def _one_seed_or_failure(seed: int, work: Path, unchanged: bool) -> dict[str, Any]:
    """:func:`one_seed`, or ``{"seed", "failed"}`` with the failing command's last output line: one seed whose
    simulation or processing fails is reported, not allowed to lose every other seed's result."""
    try:
        return one_seed(seed, work, unchanged)
    except subprocess.CalledProcessError as exc:
        lines = (work / f"seed{seed}" / "log.txt").read_text(errors="replace").strip().splitlines()
        return {"seed": seed, "failed": f"`{' '.join(exc.cmd[3:5])}` exited {exc.returncode}: {lines[-1][:300]}"}


def main() -> None:
    """Run every seed, print the table, update RESULTS.md."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=list(range(21, 30)))
    ap.add_argument("--unchanged-seeds", type=int, nargs="*", help="seeds with the unchanged-store check (all)")
    ap.add_argument("--jobs", type=int, default=2, help="seeds processed at once")
    ap.add_argument("--work", type=Path, help="keep (and reuse) runs here")
    ap.add_argument("--no-write", action="store_true", help="do not update RESULTS.md")
    ap.add_argument("--tuned-on", type=int, nargs="*", default=[21, 22], help="seeds looked at while tuning")
    ap.add_argument("--fresh", type=int, nargs="*", default=[], help="seeds never looked at before this scoring")
    ap.add_argument("--reuse-changes", action="store_true", help="reuse change reports already in --work")
    ap.add_argument("--note", default="", help="a sentence on where the runs in --work came from (in the section)")
    args = ap.parse_args()
    global REUSE_CHANGES
    REUSE_CHANGES = args.reuse_changes
    if args.unchanged_seeds is None:
        args.unchanged_seeds = args.seeds
    work = args.work or Path(tempfile.mkdtemp(prefix="bench_memory_"))
    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        results = list(pool.map(lambda s: _one_seed_or_failure(s, work, s in args.unchanged_seeds), args.seeds))
    rows = [r for r in results if "failed" not in r]
    failed = [r for r in results if "failed" in r]
    lines = table(rows, args.tuned_on, args.fresh)
    held = [r for r in rows if r["seed"] not in args.tuned_on and r["seed"] not in args.fresh]
    wm_p, wm_r = worst("product_move_precision_pct", rows), worst("product_move_recall_pct", rows)
    wa_p, wa_r = worst("any_move_precision_pct", rows), worst("any_move_recall_pct", rows)
    hm_p, hm_r = worst("product_move_precision_pct", held), worst("product_move_recall_pct", held)

    def total(key: str) -> int:
        return sum(int(r["metrics"][key]) for r in rows)

    same_items = [changes_reported(r["unchanged"]) for r in rows if "unchanged" in r]
    same_check_n = [int(r["unchanged"].get("not_seen_facings", 0)) for r in rows if "unchanged" in r]
    held_same = [changes_reported(r["unchanged"]) for r in held if "unchanged" in r]
    tols = [r["tolerance"]["tolerance_m"] for r in rows if r["tolerance"]["tolerance_m"] is not None]
    span = f"{min(r['seconds'] for r in rows)}-{max(r['seconds'] for r in rows)} s"
    if args.reuse_changes:
        timing = "- Change reports reused from --work (not timed)."
    elif not FRESH_RUNS:
        timing = "- Every run reused from --work (their timing is in the note above, if given); history adds and "
        timing += f"change reports {span} per seed."
    else:
        timing = f"- Wall time per seed {span} ({args.jobs} seeds at once, {FPS:g} frames/s runs; runs already in "
        timing += "--work are reused, not timed)."

    findings = [f"- Seed {r['seed']} left out of every figure, its runs failed: {r['failed']}" for r in failed]
    findings += goal_lines(rows, args.tuned_on, args.fresh)
    never = [(r["seed"], r["metrics"]["department_changes_true_never_seen"]) for r in rows]
    findings += [
        "- Department recall in these worst figures is over the true changes an earlier run could see: "
        f"{sum(n for _s, n in never)} true change(s) lie on stretches no earlier run confirmed a department on "
        f"(seeds {', '.join(str(s) for s, n in never if n) or 'none'}; column 'true dept changes on never-seen "
        "stretches'; the report lists them as first seen, never as changes). Counting them as missed, worst "
        f"department recall {worst('department_change_recall_pct', rows):.1f} % (column 'dept recall %').",
        f"- A gap needs the latest run's frames to show the shelf back there (a clear laser view in >= "
        f"{VIEWS.min_clear_views} frames within {VIEWS.max_view_m:g} m, at most {100 * VIEWS.max_edge_fraction:g} % "
        f"of the facing's pixels on print edges and a neutral colour, mean chroma <= {VIEWS.max_chroma:g}) and the "
        "frames of the run that confirmed the facing not to (bare "
        "there too: never stocked, a phantom detection; listed as bare before); facings the latest run detected (as "
        "their own product or another) are looked at too, a gap where its frames show the shelf back and the "
        "confirming run's the pack. A new product is not reported where the part of it no other object covers "
        "shows the shelf back (a phantom). Candidates "
        "the frames do not show emptied are listed as not seen (to check), never as gaps. True gaps listed not seen "
        "instead: "
        f"{total('true_gaps_listed_hidden')} hidden from the camera or never in view within {VIEWS.max_view_m:g} m, "
        f"{total('true_gaps_listed_stocked')} with print or colour "
        f"seen there, of {total('gaps_true')}; they count as missed in the recall above. Facings listed to check: "
        f"{total('not_seen_facings_reported')} on the revisits, {sum(same_check_n)} on the unchanged stores.",
        f"- Products moved (no goal): a move is confirmed only when the run corroborates it where the product came "
        f"from (the replaced product seen there: an exchange); the rest are listed as possible "
        f"moves, not counted as changes. Confirmed moves, worst seed: precision {wm_p:.1f} %, recall {wm_r:.1f} %"
        + (f" (held back: {hm_p:.1f} % / {hm_r:.1f} %); " if held else "; ")
        + f"all seeds {total('products_moved_true')} true moves, "
        f"{total('products_moved_reported')} confirmed ({total('products_moved_right')} right), "
        f"{total('possible_moves_reported')} possible ({total('possible_moves_right')} right). "
        f"Counting possible moves too, worst precision {wa_p:.1f} %, recall {wa_r:.1f} %: a possible move is a hint "
        "to look at, not a fact (the recognizer often reads a moved facing as its new neighbours' family).",
        f"- Unchanged store ({len(same_items)} seed(s), held back {len(held_same)}): {sum(same_items)} items reported "
        f"in total, worst seed {max(same_items, default=0)} (goal 0: "
        f"{'met' if same_items and sum(same_items) == 0 else 'NOT met'}).",
        f"- Gap tolerance from each run's measured position noise (3 x robust sd of matched edge residuals): "
        f"{mm(min(tols, default=None))}-{mm(max(tols, default=None))} mm.",
        timing,
    ]
    dept = [(r["seed"], m) for r in rows for m in r["department_misses"]]
    if dept:
        findings.append("- Department changes reported wrong or missed, and why (from the runs: `department_misses`):")
        findings.extend(f"  - seed {seed}: {m}" for seed, m in dept)
    same_why = [(r["seed"], m) for r in rows for m in r.get("unchanged_items", [])]
    if same_why:
        findings.append("- Items reported on the unchanged stores, and why (`unchanged_items`):")
        findings.extend(f"  - seed {seed}: {m}" for seed, m in same_why)
    missed = [(r["seed"], m) for r in rows for m in r["missed_gaps"]]
    if missed:
        findings.append("- Emptied facings not reported, and why (from the runs: `missed_gaps`):")
        findings.extend(f"  - seed {seed}: {m}" for seed, m in missed)
    wrong = [(r["seed"], m) for r in rows for m in r["false_gaps"]]
    if wrong:
        findings.append("- Gaps reported where no facing was emptied, and what the shelf held (`false_gaps`):")
        findings.extend(f"  - seed {seed}: {m}" for seed, m in wrong)
    load = os.getloadavg()
    body = "\n".join([
        machine() + f" Load average at the end {load[0]:.1f} / {load[1]:.1f} / {load[2]:.1f} (2 CPUs shared with"
        " other jobs: timings pessimistic).",
        "",
        "Small store (3 units, 11 sides, 6 departments, 64 products, box + glass), runs filmed at "
        f"{FPS:g} frames/s and processed with `--section-width 0.9`; the revisit changes: 1 department swap, 1 resize "
        "by one section, 2 product exchanges, 4 facings emptied; DIR1's planogram is the plan. "
        "`python benchmarks/bench_memory.py`."
        + (f" {args.note}" if args.note else ""),
        "",
        *lines,
        "",
        *findings,
    ])  # fmt: skip
    print(body)
    if not args.no_write:
        write_section("Store memory: changes between runs", body)


if __name__ == "__main__":
    main()
