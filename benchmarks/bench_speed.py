"""Processing speed end to end: processing time / video duration, per stage, new code beside a baseline commit.

For each seed the model store is simulated (``retailmap simulate --out S --preset model --seed N --no-bag``)
and its upload processed with ``retailmap process`` exactly as the README says (plus ``--truth`` so the
accuracy comes with it), once by this checkout and once by the code of ``--baseline-ref`` (its files from
``git archive``, run with the same interpreter), alternating which goes first from seed to seed, so load on a
shared machine hits both alike. The template library and its search index are built into a fresh cache per
code before the timed runs (the issue's figures are "with the library cached"). Time is the wall time of the
whole ``process`` command, Python start included; CPU seconds and the memory of all its processes come with it.
``--large SEED`` adds the large store (1,000 products, about 30 minutes of video) once per code.

Prints a table and writes section "Processing speed (time / video duration)" of benchmarks/RESULTS.md; the
findings under it are computed from the rows.

Usage: ``python benchmarks/bench_speed.py [--seeds 0 3 5] [--baseline-ref REF] [--large SEED] [--work DIR]``.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from _results import REPO, machine, write_section

TITLE = "Processing speed (time / video duration)"
STAGES = (
    *("decode", "admission", "sift", "search", "voting", "verification", "placement", "segmentation"),
    *("rendering", "library", "localization", "coverage"),
)


#: Runs its arguments; prints (JSON, last line of stderr) the largest RSS of any one process it waited for, the
#: peak of the summed RSS of the whole process tree (sampled every 0.2 s: main process and workers together)
#: and the CPU seconds (user + system) of every process it waited for.
_WRAPPER = """
import json, resource, subprocess, sys, time
import psutil
child = subprocess.Popen(sys.argv[1:])
top = psutil.Process(child.pid)
peak = 0
while child.poll() is None:
    try:
        procs = [top, *top.children(recursive=True)]
        peak = max(peak, sum(p.memory_info().rss for p in procs if p.is_running()))
    except psutil.Error:
        pass
    time.sleep(0.2)
ru = resource.getrusage(resource.RUSAGE_CHILDREN)
out = {"maxrss_kb": ru.ru_maxrss, "tree_peak_b": peak, "cpu_s": ru.ru_utime + ru.ru_stime}
print(json.dumps(out), file=sys.stderr)
sys.exit(child.returncode)
"""


def _run(code: Path, args: list[str], env: dict[str, str]) -> dict[str, float]:
    """Run ``python -m retailmap ARGS`` from the code in ``code``.

    Returns ``wall_s``; ``peak_gb``, the largest resident set of one process of the command (the main process
    or a worker, whichever peaked higher); ``total_gb``, the peak of all its processes' resident sets summed
    (sampled; what the machine must hold); ``cpu_s``, user + system seconds of all its processes (less
    sensitive to a loaded machine than wall time).
    """
    t = time.perf_counter()
    # cwd = the code's own root: ``python -m`` puts the working folder first on sys.path, so run from another
    # checkout it would import that checkout's retailmap instead of ``code``'s
    done = subprocess.run(
        [sys.executable, "-c", _WRAPPER, sys.executable, "-m", "retailmap", *args],
        env={**env, "PYTHONPATH": str(code)},
        cwd=code,
        capture_output=True,
        text=True,
        check=False,
    )
    wall = time.perf_counter() - t
    if done.returncode != 0:
        raise RuntimeError(f"retailmap {args[0]} failed ({done.returncode}): {done.stderr.strip()[-400:]}")
    got = json.loads(done.stderr.strip().splitlines()[-1])
    return {
        "wall_s": wall,
        "peak_gb": got["maxrss_kb"] / 1e6,  # kB -> GB (Linux)
        "total_gb": got["tree_peak_b"] / 1e9,
        "cpu_s": got["cpu_s"],
    }


def _video_seconds(upload: Path) -> float:
    """Duration of the upload's video from its frame stamps (``frames.csv``)."""
    lines = (upload / "frames.csv").read_text(encoding="utf-8").split()[1:]
    stamps = [float(ln.split(",")[1]) for ln in lines]
    step = (stamps[-1] - stamps[0]) / max(len(stamps) - 1, 1)
    return stamps[-1] - stamps[0] + step


def _process(code: Path, store: Path, out: Path, workers: int, env: dict[str, str]) -> dict[str, Any]:
    args = ["process", str(store / "upload"), "--map", str(store / "map.yaml")]
    args += ["--catalog", str(store / "planogram_db"), "--out", str(out), "--truth", str(store / "truth.json")]
    ran = _run(code, [*args, "--workers", str(workers)], env)
    rep = json.loads((out / "report.json").read_text(encoding="utf-8"))
    m = rep["metrics"]
    fr = rep["frames"]
    return {
        **ran,
        "workers": workers,
        "used": fr["used"],
        "recognized": fr.get("recognized", fr["used"]),
        "stages": rep.get("stages_s"),
        "len_pct": m["department_length_error_pct"],
        "dept_pct": max(m["shelf_labelling_error_pct"].values()),
        "cls_pct": m["classification_accuracy_pct"],
    }


def _checkout(ref: str, root: Path) -> Path:
    """The files of commit ``ref`` in ``root / "baseline"`` (``git archive``: no worktree metadata to clean up)."""
    path = root / "baseline"
    if path.exists():  # a --work folder used before: its baseline may be another commit's
        shutil.rmtree(path)
    path.mkdir()
    tar = subprocess.run(["git", "-C", str(REPO), "archive", ref], check=True, capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(path)], input=tar, check=True)
    return path


#: Builds the library ``process`` would build for a store (same scale) and its search index, so the timed runs
#: find both cached.
_WARM = (
    "import sys; from retailmap.catalog import load_catalog; from retailmap.recognition.library import build_library; "
    "from retailmap.recognition.params import RecognitionParams; from retailmap.shelves import ShelfParams; "
    "from retailmap.recognition.nbnn import shared_index; "
    "from retailmap.upload.any_upload import read_upload; cam = read_upload(sys.argv[2]).camera; "
    "p = RecognitionParams(); "
    "lib = build_library(load_catalog(sys.argv[1]), p, pixels_per_metre=cam.fx / ShelfParams().offset_m); "
    "shared_index(lib, p)"
)


def _warm_library(code: Path, store: Path, env: dict[str, str]) -> None:
    args = [sys.executable, "-c", _WARM, str(store / "planogram_db"), str(store / "upload")]
    subprocess.run(args, env={**env, "PYTHONPATH": str(code)}, cwd=code, check=True, capture_output=True)


def _load() -> str:
    return "{:.2f} {:.2f} {:.2f}".format(*os.getloadavg())


def _head() -> str:
    """This checkout's commit (short), ``+dirty`` when its tracked files differ from it."""
    rev = subprocess.run(["git", "-C", str(REPO), "rev-parse", "--short", "HEAD"], capture_output=True, text=True)
    dirty = subprocess.run(["git", "-C", str(REPO), "diff", "--quiet", "HEAD"]).returncode != 0
    return rev.stdout.strip() + ("+dirty" if dirty else "")


def bench(seeds: list[int], ref: str, workers: int, work: Path, large: int | None) -> list[dict[str, Any]]:
    # one cache per code: the cache keeps one library per catalog, so codes whose settings give different
    # libraries (e.g. pca_dims) would otherwise delete each other's and rebuild it inside the timed runs
    envs = {name: {**os.environ, "RETAILMAP_CACHE_DIR": str(work / f"cache_{name}")} for name in ("new", "old")}
    env = envs["new"]
    base = _checkout(ref, work)
    rows = []
    cases = [("model", s) for s in seeds] + ([("large", large)] if large is not None else [])
    for n, (preset, seed) in enumerate(cases):
        store = work / f"{preset}{seed}"
        if not (store / "truth.json").is_file():
            _run(REPO, ["simulate", "--out", str(store), "--preset", preset, "--seed", str(seed), "--no-bag"], env)
        for name, code in (("new", REPO), ("old", base)):
            _warm_library(code, store, envs[name])
        video = _video_seconds(store / "upload")
        order = [("new", REPO), ("old", base)] if n % 2 == 0 else [("old", base), ("new", REPO)]
        got = {
            name: _process(code, store, work / f"run_{name}_{preset}{seed}", workers, envs[name])
            for name, code in order
        }
        when = {"date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), "load": _load(), "code": _head()}
        rows.append({"store": preset, "seed": seed, "video_s": video, **got, "measured": {**when, "ref": ref}})
        print(json.dumps(rows[-1]), flush=True)
    return rows


def render(rows: list[dict[str, Any]], ref: str, workers: int, load: str) -> str:
    head = (
        "| store | seed | video s | frames used / recognized | old s | new s | old / video | new / video "
        "| speed-up | CPU s old -> new | length err % old -> new | worst dept % old -> new | classif. % old -> new "
        "| memory GB old -> new |"
    )
    lines = [head, "|" + "---|" * 14]
    for r in rows:
        o, n = r["old"], r["new"]
        lines.append(
            f"| {r['store']} | {r['seed']} | {r['video_s']:.0f} | {n['used']} / {n['recognized']} | "
            f"{o['wall_s']:.1f} | {n['wall_s']:.1f} | {o['wall_s'] / r['video_s']:.3f} | "
            f"{n['wall_s'] / r['video_s']:.3f} | {o['wall_s'] / n['wall_s']:.2f}x | "
            f"{o['cpu_s']:.0f} -> {n['cpu_s']:.0f} | {o['len_pct']} -> {n['len_pct']} | "
            f"{o['dept_pct']} -> {n['dept_pct']} | {o['cls_pct']} -> {n['cls_pct']} | "
            f"{o['total_gb']:.2f} -> {n['total_gb']:.2f} |"
        )
    stage_head = "| store | seed | wall | " + " | ".join(STAGES) + " |"
    stage_lines = [stage_head, "|" + "---|" * (len(STAGES) + 3)]
    for r in rows:
        st = r["new"]["stages"] or {}
        stage_lines.append(
            f"| {r['store']} | {r['seed']} | {st.get('wall', 0):.1f} | "
            + " | ".join(f"{st.get(k, 0):.1f}" for k in STAGES)
            + " |"
        )
    other = [r for r in rows if r.get("measured", {}).get("code") not in (None, _head())]
    notes = [
        f"Row {r['store']} seed {r['seed']} comes from an earlier run (`--rows-from`): code `{m['code']}` beside "
        f"baseline `{m['ref']}`, {m['date']}, load average {m['load']} when it finished."
        for r in other
        for m in [r["measured"]]
    ]
    return "\n".join(
        [
            machine() + f" Load average at the start: {load}. Baseline: `{ref}`; {workers} workers.",
            *(["", *notes] if notes else []),
            "",
            "Each row: one simulated store processed by the README's `process` command (plus `--truth`), by the "
            "baseline commit and by this code, alternating which runs first; seconds are the whole command's wall "
            "time with the template library cached; CPU s is user + system time of all its processes (workers "
            "included; less sensitive to load than wall time); memory is the peak of the resident sets of all its "
            "processes summed (sampled every 0.2 s).",
            "",
            *lines,
            "",
            "Seconds per stage of the new code (`report.json` `stages_s`; recognition stages summed over the "
            "workers, so they may exceed the wall time):",
            "",
            *stage_lines,
            "",
            findings(rows),
        ]
    )


def findings(rows: list[dict[str, Any]]) -> str:
    """Worst cases against the issue's goals, computed from the rows."""
    out = ["Findings (computed by the script from the rows above):", ""]
    for store, goal in (("model", 0.25), ("large", 0.5)):
        rs = [r for r in rows if r["store"] == store]
        if not rs:
            continue
        new = [r["new"]["wall_s"] / r["video_s"] for r in rs]
        old = [r["old"]["wall_s"] / r["video_s"] for r in rs]
        speed = [r["old"]["wall_s"] / r["new"]["wall_s"] for r in rs]
        worst = max(new)
        out.append(
            f"- {store} store: processing time / video duration median {statistics.median(new):.3f}, worst "
            f"{worst:.3f} (baseline median {statistics.median(old):.3f}); goal <= {goal}: "
            + ("met on every seed" if worst <= goal else "NOT met on this machine and load")
            + f"; speed-up median {statistics.median(speed):.2f}x, worst {min(speed):.2f}x."
        )
        d_len = max(r["new"]["len_pct"] - r["old"]["len_pct"] for r in rs)
        d_cls = min(r["new"]["cls_pct"] - r["old"]["cls_pct"] for r in rs)
        worst_len = max(r["new"]["len_pct"] for r in rs)
        worst_dept = max(r["new"]["dept_pct"] for r in rs)
        worst_cls = min(r["new"]["cls_pct"] for r in rs)
        ok = worst_len < 5 and worst_dept < 5 and worst_cls > 95
        out.append(
            f"- {store} store accuracy (new): worst length error {worst_len} %, worst department {worst_dept} %, "
            f"worst classification {worst_cls} % ("
            + ("every target met" if ok else "a target NOT met")
            + f"); against the baseline length error at most {d_len:+.2f} points, classification at worst "
            f"{d_cls:+.2f} points."
        )
        total = max(r["new"]["total_gb"] for r in rs)
        total_old = max(r["old"]["total_gb"] for r in rs)
        cpu = [r["new"]["cpu_s"] / r["video_s"] / r["new"]["workers"] for r in rs]
        out.append(
            f"- {store} store memory, all processes of `process` together: worst {total:.2f} GB "
            f"(baseline {total_old:.2f} GB)"
            + ((" goal < 4 GB: " + ("met" if total < 4 else "NOT met")) if store == "large" else "")
            + f"; CPU seconds / (video s x workers), the time / video ratio a quiet machine would reach at best: "
            f"worst {max(cpu):.3f}."
        )
    return "\n".join(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", nargs="*", type=int, default=[0, 3, 5])
    ap.add_argument("--baseline-ref", default="main")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--large", type=int, help="also the large store of this seed (about 30 min per code)")
    ap.add_argument("--work", type=Path, help="folder for the stores and runs (default: a temporary one)")
    ap.add_argument("--no-write", action="store_true", help="print only, leave RESULTS.md alone")
    ap.add_argument("--rows-out", type=Path, help="also save the rows measured here (JSON lines)")
    ap.add_argument(
        "--rows-from", type=Path, nargs="*", default=[], help="add rows an earlier run saved with --rows-out"
    )
    a = ap.parse_args()
    load = _load()
    with tempfile.TemporaryDirectory() as tmp:
        work = (a.work or Path(tmp)).resolve()  # the commands run from each code's own folder
        work.mkdir(parents=True, exist_ok=True)
        rows = bench(a.seeds, a.baseline_ref, a.workers, work, a.large)
    if a.rows_out:
        a.rows_out.write_text("".join(json.dumps(r) + "\n" for r in rows), encoding="utf-8")
    for path in a.rows_from:  # e.g. the large store, too long to run beside the model store on a quiet machine
        rows += [json.loads(ln) for ln in path.read_text(encoding="utf-8").splitlines() if ln.strip()]
    if not rows:
        sys.exit("bench_speed: no rows (give --seeds, --large or --rows-from)")
    body = render(rows, a.baseline_ref, a.workers, load)
    print(body)
    if not a.no_write:
        write_section(TITLE, body)


if __name__ == "__main__":
    main()
