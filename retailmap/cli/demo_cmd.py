"""``retailmap demo [--out DIR]``: the whole story on the simulated model store (what ``make demo`` runs)."""

from __future__ import annotations

import argparse
from pathlib import Path

from tqdm import tqdm

from ..demo import run_demo
from ..processing.params import ProcessParams
from .args import non_negative_int, positive_int
from .process_cmd import cap_workers


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the ``demo`` subcommand."""
    p = sub.add_parser(
        "demo",
        help="simulate the paper's model store, plan, drive, process and evaluate it (what `make demo` runs)",
        description=(
            "Generate the paper's lab model store (six departments, >60 products, a glass section, a movable "
            "box), plan the proven-shortest route over every shelf side, drive it with the simulated robot and "
            "film it, process the upload into a department map, and score it against the ground truth. Writes "
            "everything to DIR and prints where the images are."
        ),
    )
    p.add_argument("--out", type=Path, default=Path("demo_out"), help="output folder (default: demo_out)")
    p.add_argument("--seed", type=non_negative_int, default=0, help="seed of the simulated store and run (default: 0)")
    p.add_argument("--workers", type=positive_int, default=2, help="recognition worker processes (default: 2)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the demo with progress bars and print a summary."""
    bars: dict[str, tqdm] = {}

    def frames(what: str, done: int, total: int) -> None:
        if what not in bars:
            for bar in bars.values():
                bar.close()
            bars[what] = tqdm(total=total, desc=what, unit="frame")
        bars[what].update(max(0, done - bars[what].n))

    workers = cap_workers(ProcessParams(workers=args.workers)).workers
    try:
        res = run_demo(
            args.out,
            seed=args.seed,
            workers=workers,
            stage=lambda msg: tqdm.write(f"... {msg}"),
            frames=frames,
        )
    finally:
        for bar in bars.values():
            bar.close()
    rep = res.result.report
    m = rep.metrics or {}
    print(f"frames: {rep.frames.used} of {rep.frames.total} used, {rep.frames_per_second} frames/s processed")
    print(
        f"departments: length error {m['department_length_error_pct']} % ({m['department_length_error_cm']} cm), "
        f"worst shelf labelling error {max(m['shelf_labelling_error_pct'].values()):.2f} %, "
        f"classification accuracy {m['classification_accuracy_pct']} % "
        f"(paper: 12.25 %, 7.65-35 %, 86.84 %)"
    )
    print(f"store and upload: {res.store.root}")
    print(f"processed run:    {res.result.out}")
    for name, path in res.images.items():
        print(f"image: {path}  ({name.replace('_', ' ')})")
    return 0
