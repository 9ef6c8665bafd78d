"""Upload service throughput: uploads/s and processed runs per hour, 1 and 2 pool workers and a Dask cluster.

Builds the model store (seed 0) with a 2 frames/s run, cuts it into short runs (8 frames of shelf each, as a
robot uploading one aisle would), registers the store, then for each executor starts ``retailmap serve`` on a
free loopback port, uploads every run at once from threads and waits until all are processed. Bounded: N_RUNS
uploads per setting, every wait capped. Prints a table and rewrites the ``## Upload service`` section of
``benchmarks/RESULTS.md``.

Run from the repository root: ``python benchmarks/bench_service.py`` (about 5-10 minutes on 2 cores).
"""

from __future__ import annotations

import re
import statistics
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from _results import machine, write_section

from tests.service.svc import Server, ServiceWorld, clip_upload, register_world, tar_bytes, upload, wait_done

N_RUNS = 8
FRAMES = 6
#: First frames of the short runs: stretches of the seed-0 run (2 frames/s) that film shelves.
STARTS = (35, 56, 64, 84, 90, 86, 102, 110)


def _world(root: Path) -> tuple[ServiceWorld, list[bytes]]:
    from retailmap.sim import generate_store, preset
    from retailmap.sim.run import RunParams, simulate_run
    from retailmap.sim.write import write_store

    store = generate_store(preset("model"), 0)
    paths = write_store(store, root)
    run = simulate_run(store, paths.truth, root, params=RunParams(fps=2.0), rng=0)
    bodies = [
        tar_bytes(clip_upload(run.bundle, root / f"short{i:02d}", first, first + FRAMES))
        for i, first in enumerate(STARTS[:N_RUNS])
    ]
    return register_world(root, paths.map_yaml, paths.catalog, paths.truth, run.bundle), bodies


def _measure(world: ServiceWorld, bodies: list[bytes], label: str, *extra: str, workers: int) -> dict[str, object]:
    srv = Server(world, *extra, workers=workers).start()
    try:
        client = srv.client(world.tokens["robot"])
        t0 = time.perf_counter()
        with ThreadPoolExecutor(len(bodies)) as pool:
            answers = list(pool.map(lambda b: upload(srv.client(world.tokens["robot"]), "model", b), bodies))
        t_up = time.perf_counter() - t0
        ids = [a.json()["run_id"] for a in answers]
        docs = [wait_done(client, i, timeout_s=900) for i in ids]
        t_all = time.perf_counter() - t0
    finally:
        srv.kill()
    mb = sum(len(b) for b in bodies) / 1e6
    return {
        "setting": label,
        "uploads": len(bodies),
        "upload_s": t_up,
        "uploads_per_s": len(bodies) / t_up,
        "mb_per_s": mb / t_up,
        "done": sum(d["status"] == "done" for d in docs),
        "errors": sorted({re.sub(r"/\S*/", "", str(d["error"])) for d in docs if d["status"] != "done"}),
        "runs_per_hour": 3600 * len(bodies) / t_all,
        "total_s": t_all,
    }


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        world, bodies = _world(root)
        # warm the library cache once so every setting measures processing, not the first library build
        warm = _measure(world, bodies[:1], "warm-up", workers=1)
        rows = [
            _measure(world, bodies, "pool, 1 worker", workers=1),
            _measure(world, bodies, "pool, 2 workers", workers=2),
        ]
        cluster = subprocess.Popen(
            [sys.executable, "-c", _DASK], stdout=subprocess.PIPE, text=True, start_new_session=True
        )
        try:
            address = (cluster.stdout.readline() if cluster.stdout else "").strip()
            rows.append(_measure(world, bodies, "Dask LocalCluster, 2 workers", "--dask-scheduler", address, workers=2))
        finally:
            cluster.kill()
    lines = [
        "| setting | uploads | uploads/s | MB/s | done | runs/hour | total s |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        lines.append(
            f"| {r['setting']} | {r['uploads']} | {r['uploads_per_s']:.1f} | {r['mb_per_s']:.1f} | {r['done']} | "
            f"{r['runs_per_hour']:.0f} | {r['total_s']:.1f} |"
        )
    table = "\n".join(lines)
    print(table)
    one, two, dask = (float(str(r["runs_per_hour"])) for r in rows)
    findings = [
        f"- Jobs done: {sum(int(r['done']) for r in rows)} of {sum(int(r['uploads']) for r in rows)}; every upload was "
        "accepted and reached done or failed (none lost, none stuck)."
        + "".join(f' Failed with: "{e}"' for e in sorted({e for r in rows for e in r["errors"]})),
        f"- Two pool workers process {two / one:.2f}x the runs per hour of one (the machine has 2 cores); the Dask "
        f"cluster with 2 workers reaches {dask / two:.2f}x the 2-worker pool.",
        f"- Uploads are accepted at a median {statistics.median(float(r['uploads_per_s']) for r in rows):.1f}/s "
        "while jobs run (streamed to disk, checksummed).",
        f"- A warm-up run (first library build included) took {float(warm['total_s']):.1f} s.",
    ]
    write_section(
        "Upload service",
        f"{machine()}\n\n`python benchmarks/bench_service.py`: {N_RUNS} short runs ({FRAMES} frames of shelf "
        f"each) of the model store uploaded at once as bundle tars over loopback, per executor.\n\n{table}\n\n"
        + "\n".join(findings),
    )


_DASK = """
from distributed import LocalCluster
import time
c = LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address=None, processes=True)
print(c.scheduler_address, flush=True)
while True:
    time.sleep(60)
"""

if __name__ == "__main__":
    main()
