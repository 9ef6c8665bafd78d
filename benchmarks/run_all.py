"""Run every benchmark script in turn (each rewrites its own section of RESULTS.md). Takes tens of minutes."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
SCRIPTS = [
    "bench_solvers.py",
    "bench_shelves.py",
    "bench_routes.py",
    "upload_io.py",
    "bench_render.py",
    "bench_recognition.py",
    "bench_recognition_speed.py",
    "bench_pipeline.py",
    "bench_hostile.py",
]


def main() -> int:
    failed = []
    for name in SCRIPTS:
        print(f"== {name}", flush=True)
        if subprocess.run([sys.executable, str(HERE / name)], cwd=HERE).returncode != 0:
            failed.append(name)
    if failed:
        print("failed: " + ", ".join(failed))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
