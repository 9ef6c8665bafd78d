"""Memory of the recognition pool: worker processes (one library and index each) against threads sharing one.

For one catalog (e.g. a ``--preset large --store-only`` store's ``planogram_db``: 1,000 products) the library is
built as the processing job builds it (``pixels_per_metre = fx / shelf offset`` of the default camera) and its
HNSW graph cached; then, per pool, a fresh child process loads it the way ``process`` does and recognizes
``--frames`` textured 640 x 480 frames with ``--workers`` workers
(:func:`~retailmap.processing.frames.recognize_frames`), while the summed resident set of the child and all its
workers is sampled every 0.1 s. Prints a table and writes section "Recognition pool memory" of
benchmarks/RESULTS.md (unless ``--no-write``).

Usage: ``python benchmarks/bench_pool_memory.py CATALOG [--workers 2] [--frames 6] [--pca D] [--no-write]``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import psutil
from _results import REPO, machine, write_section

TITLE = "Recognition pool memory"

_CHILD = """
import json, sys, time, dataclasses
import numpy as np
from retailmap.camera import CameraModel
from retailmap.catalog import load_catalog
from retailmap.processing.frames import recognize_frames
from retailmap.recognition.library import build_library
from retailmap.recognition.params import RecognitionParams
from retailmap.shelves import ShelfParams
catalog_dir, pool, workers, frames, pca = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5])
params = RecognitionParams(pca_dims=pca)
catalog = load_catalog(catalog_dir)
lib = build_library(catalog, params, pixels_per_metre=CameraModel().fx / ShelfParams().offset_m)
rng = np.random.default_rng(0)
imgs = [(i, rng.integers(0, 255, (480, 640, 3), dtype=np.uint8)) for i in range(frames)]
imgs = [(i, np.repeat(np.repeat(im[::8, ::8], 8, 0), 8, 1)) for i, im in imgs]  # blocky texture: SIFT finds edges
t = time.process_time()
n = sum(1 for _ in recognize_frames(iter(imgs), catalog_root=catalog.root, library=lib, params=params,
                                    pixels_per_metre=None, workers=workers, pool=pool))
print(json.dumps({"frames": n, "descriptors": len(lib.descriptors), "dims": int(lib.descriptors.shape[1])}))
"""


def _measure(catalog: Path, pool: str, workers: int, frames: int, pca: int) -> dict[str, Any]:
    """Run one pool in a fresh child process; peak summed RSS of its process tree and its CPU seconds."""
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    args = [sys.executable, "-c", _CHILD, str(catalog), pool, str(workers), str(frames), str(pca)]
    t0 = time.perf_counter()
    child = subprocess.Popen(args, env=env, stdout=subprocess.PIPE, text=True)
    top = psutil.Process(child.pid)
    peak = 0
    cpu: dict[int, float] = {}
    while child.poll() is None:
        try:
            procs = [top, *top.children(recursive=True)]
            peak = max(peak, sum(p.memory_info().rss for p in procs))
            for p in procs:
                c = p.cpu_times()
                cpu[p.pid] = c.user + c.system
        except psutil.Error:
            pass
        time.sleep(0.1)
    out = child.stdout.read() if child.stdout else ""
    if child.returncode != 0:
        raise RuntimeError(f"pool {pool} failed ({child.returncode})")
    got = json.loads(out.strip().splitlines()[-1])
    return {
        "pool": pool,
        "workers": workers,
        "peak_gb": peak / 1e9,
        "cpu_s": sum(cpu.values()),
        "wall_s": time.perf_counter() - t0,
        **got,
    }


def render(rows: list[dict[str, Any]], catalog: Path, load: str) -> str:
    lines = [
        "| pool | workers | descriptors x dims | peak memory GB (all processes) | CPU s | wall s |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['pool']} | {r['workers']} | {r['descriptors']} x {r['dims']} | {r['peak_gb']:.2f} | "
            f"{r['cpu_s']:.0f} | {r['wall_s']:.0f} |"
        )
    by = {r["pool"]: r for r in rows}
    find = ""
    if "processes" in by and "threads" in by:
        p, t = by["processes"], by["threads"]
        find = (
            f"- Threads sharing one library and index: {t['peak_gb']:.2f} GB against {p['peak_gb']:.2f} GB for "
            f"{p['workers']} worker processes ({t['peak_gb'] / p['peak_gb']:.2f}x); goal < 4 GB: "
            + ("met" if t["peak_gb"] < 4 else "NOT met")
            + " with threads, "
            + ("met" if p["peak_gb"] < 4 else "NOT met")
            + " with processes."
        )
    return "\n".join(
        [
            machine() + f" Load average at the start: {load}.",
            "",
            f"Catalog `{catalog.parent.name}/{catalog.name}` ({rows[0]['descriptors']} library descriptors); each row "
            f"one fresh process loading the cached library and recognizing {rows[0]['frames']} textured frames; CPU s "
            "includes loading (library and graph) and the frames.",
            "",
            *lines,
            "",
            "Findings (computed by the script from the rows above):",
            "",
            find,
        ]
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("catalog", type=Path)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--frames", type=int, default=6)
    ap.add_argument("--pca", type=int, default=0, help="pca_dims of the library (0: full descriptors)")
    ap.add_argument("--pools", nargs="+", default=["processes", "threads"])
    ap.add_argument("--no-write", action="store_true")
    a = ap.parse_args()
    load = "{:.2f} {:.2f} {:.2f}".format(*os.getloadavg())
    # build (or find) the library and its graph first, so both pools only load them
    _measure(a.catalog, "threads", 1, 1, a.pca)
    rows = [_measure(a.catalog, pool, a.workers, a.frames, a.pca) for pool in a.pools]
    for r in rows:
        print(json.dumps(r))
    body = render(rows, a.catalog, load)
    print(body)
    if not a.no_write:
        write_section(TITLE, body)


if __name__ == "__main__":
    main()
