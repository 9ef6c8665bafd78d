"""Frame descriptors against CPU: the frame mesh step and contrast floor on real robot frames, side by side.

For one simulated store folder (``retailmap simulate --out S ...``; the sweep's stores work) every ``--every``-th
frame the job would recognize is kept at the scale recognition sees it (``bench_search.capture``). Each frame is
recognized under every setting in turn, on one thread: dense SIFT, the search and the voting, timed in thread
CPU seconds (``time.thread_time``: another job on the machine does not count, contention still does). Per
setting: descriptors per frame and their share of the previous defaults' (6 px mesh, contrast 6, threshold 40),
CPU ms per stage and frame, total CPU against the previous defaults, and the previous defaults' detections found
again (same label within half a box) and the detections' count ratio.

Prints a table and writes section "Frame descriptors and CPU per robot frame" of benchmarks/RESULTS.md (unless
``--no-write``). Usage: ``python benchmarks/bench_frame_descriptors.py STORE [--every 16] [--no-write]``.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import tempfile
import time
from pathlib import Path
from typing import Any

import cv2
import numpy as np
from _results import machine, write_section
from bench_search import Image, _agreement, capture

from retailmap.catalog import load_catalog
from retailmap.recognition.dense_sift import describe
from retailmap.recognition.library import build_library
from retailmap.recognition.nbnn import match, shared_index
from retailmap.recognition.nn import hnsw
from retailmap.recognition.params import RecognitionParams
from retailmap.recognition.records import Detection
from retailmap.recognition.voting import detections, heat_maps
from retailmap.shelves import ShelfParams
from retailmap.upload.any_upload import read_upload

TITLE = "Frame descriptors and CPU per robot frame"

#: name -> overrides of RecognitionParams(); the first is the reference the others are compared with
SETTINGS: dict[str, dict[str, Any]] = {
    "6 px, contrast 6, threshold 40 (before)": {"frame_step_px": 6, "frame_min_contrast": 6.0, "threshold": 40.0},
    "6 px, frame_min_contrast 10": {"frame_step_px": 6, "frame_min_contrast": 10.0, "threshold": 40.0},
    "7 px, threshold 29.4, contrast 6": {"frame_step_px": 7, "frame_min_contrast": 6.0, "threshold": 29.4},
    "defaults (7 px, frame_min_contrast 10, threshold 29.4)": {},
}


def _one(image: Image, lib: Any, p: RecognitionParams) -> tuple[int, float, float, float, list[Detection]]:
    t0 = time.thread_time()
    pos, desc = describe(image, p.frame_step_px, p.patch_px, p.frame_min_contrast, p.colour_weight, root=p.root_sift)
    t1 = time.thread_time()
    m = match(desc, lib, p)
    t2 = time.thread_time()
    found = detections(heat_maps(pos, m, lib, image.shape, p), lib, p)
    return len(pos), t1 - t0, t2 - t1, time.thread_time() - t2, found


def bench(store: Path, every: int, work: Path) -> dict[str, Any]:
    frames = capture(store, every, work)
    catalog = load_catalog(store / "planogram_db")
    base = RecognitionParams()
    ppm = read_upload(store / "upload").camera.fx / ShelfParams().offset_m
    lib = build_library(catalog, base, pixels_per_metre=ppm)
    shared_index(lib, base)
    cv2.setNumThreads(1)
    hnsw.set_query_threads(1)
    params = {name: dataclasses.replace(base, **over) for name, over in SETTINGS.items()}
    runs: dict[str, list[tuple[int, float, float, float, list[Detection]]]] = {name: [] for name in SETTINGS}
    for _, image in frames:  # settings interleaved per frame, so load drifts hit them alike
        for name, p in params.items():
            runs[name].append(_one(image, lib, p))
    ref = runs[next(iter(SETTINGS))]
    n_ref = sum(r[0] for r in ref)
    cpu_ref = sum(sum(r[1:4]) for r in ref)
    rows = []
    for name, rs in runs.items():
        recall, _ = _agreement([r[4] for r in ref], [r[4] for r in rs])
        rows.append(
            {
                "setting": name,
                "descriptors": sum(r[0] for r in rs) / len(rs),
                "share": 100.0 * sum(r[0] for r in rs) / max(n_ref, 1),
                "sift_ms": 1000.0 * float(np.mean([r[1] for r in rs])),
                "search_ms": 1000.0 * float(np.mean([r[2] for r in rs])),
                "voting_ms": 1000.0 * float(np.mean([r[3] for r in rs])),
                "cpu_ratio": sum(sum(r[1:4]) for r in rs) / max(cpu_ref, 1e-9),
                "kept": recall,
                "count_ratio": sum(len(r[4]) for r in rs) / max(sum(len(r[4]) for r in ref), 1),
            }
        )
    return {"store": store.name, "frames": len(frames), "every": every, "rows": rows}


def render(res: dict[str, Any], load: str) -> str:
    lines = [
        f"{machine()} Load average at start {load}. Store `{res['store']}`: {res['frames']} frames (every "
        f"{res['every']}th the job recognizes, at its scale), one thread, thread CPU per frame.",
        "",
        "| frame setting | descriptors / frame | share | SIFT ms | search ms | voting ms | CPU vs before "
        "| detections of before kept | detections count |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in res["rows"]:
        lines.append(
            f"| {r['setting']} | {r['descriptors']:,.0f} | {r['share']:.1f} % | {r['sift_ms']:.1f} "
            f"| {r['search_ms']:.1f} | {r['voting_ms']:.1f} | {r['cpu_ratio']:.3f} | {r['kept']:.1f} % "
            f"| {r['count_ratio']:.3f}x |"
        )
    default = res["rows"][-1]
    lines += [
        "",
        f"- The defaults cost {default['cpu_ratio']:.3f}x the CPU per frame of the previous ones "
        f"({default['share']:.1f} % of the descriptors) and find {default['kept']:.1f} % of their detections "
        "again; the run accuracy is checked on whole runs (docs/design.md section 5).",
        "- Worst setting by detections kept: "
        + min(res["rows"][1:], key=lambda r: r["kept"])["setting"]
        + f" ({min(r['kept'] for r in res['rows'][1:]):.1f} %).",
    ]
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("store", type=Path, help="a simulated store folder (map.yaml, planogram_db, upload)")
    ap.add_argument("--every", type=int, default=16, help="keep every n-th frame the job would recognize")
    ap.add_argument("--no-write", action="store_true", help="print only, leave RESULTS.md alone")
    a = ap.parse_args()
    load = "{:.2f} {:.2f} {:.2f}".format(*os.getloadavg())
    with tempfile.TemporaryDirectory() as tmp:
        res = bench(a.store, a.every, Path(tmp))
    body = render(res, load)
    print(body)
    if not a.no_write:
        write_section(TITLE, body)


if __name__ == "__main__":
    main()
