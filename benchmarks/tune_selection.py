"""Frame selection (``[process] min_views``): accuracy and recognized frames against recognizing every frame.

For each simulated store folder (``retailmap simulate --out S --preset model --seed N --no-bag``) the upload is
processed once with every usable frame recognized (``min_views = 0``, the previous behaviour) while each frame's
recognition result is kept; then again for each ``min_views`` value with the kept results replayed, so every
setting sees exactly the same per-frame detections and only the selection differs. Recognition of one frame does
not depend on any other frame, so a replayed run is the run that setting would make. Prints one row per store
and setting: frames recognized, length error, worst department, classification, filmed fraction.

Usage: ``python benchmarks/tune_selection.py S0 S1 ... [--views 0 1 1.5 2] [--workers 2] [--keep DIR] [--json OUT]``.
"""

from __future__ import annotations

import argparse
import json
import pickle
import tempfile
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

import retailmap.processing.job as job
from retailmap.processing.frames import FrameResult
from retailmap.processing.job import process_run
from retailmap.processing.params import ProcessParams, StageParams


def _row(store: Path, views: int, rep: Any) -> dict[str, Any]:
    m = rep.metrics
    fr = rep.frames
    per_side = rep.coverage["per_side"] if rep.coverage else []
    return {
        "store": store.name,
        "min_views": views,
        "used": fr.used,
        "recognized": fr.recognized,
        "length_error_pct": m["department_length_error_pct"],
        "worst_department_pct": max(m["shelf_labelling_error_pct"].values()),
        "classification_pct": m["classification_accuracy_pct"],
        "recall_pct": m["object_recall_pct"],
        "precision_pct": m["object_precision_pct"],
        "min_filmed_fraction": min((p["filmed_fraction"] for p in per_side), default=None),
        "seconds": rep.seconds,
    }


def tune(store: Path, views: list[float], workers: int, out: Path, keep: Path | None) -> list[dict[str, Any]]:
    """Every ``views`` setting on one store, recognition done once (its results kept in ``keep`` if given)."""
    kept: dict[int, FrameResult] = {}
    real = job.recognize_frames
    saved = None if keep is None else keep / f"{store.name}_frames.pickle"
    if saved is not None and saved.is_file():
        kept.update(pickle.loads(saved.read_bytes()))

    def recording(frames: Iterable[tuple[int, npt.NDArray[np.uint8]]], **kw: Any) -> Iterator[FrameResult]:
        for res in real(frames, **kw):
            kept[res.index] = res
            yield res

    def replaying(frames: Iterable[tuple[int, npt.NDArray[np.uint8]]], **kw: Any) -> Iterator[FrameResult]:
        for index, _ in frames:
            yield kept[index]

    rows = []
    for i, v in enumerate([0.0, *[v for v in views if v != 0]]):
        job.recognize_frames = replaying if kept else recording  # type: ignore[assignment]
        try:
            res = process_run(
                store / "upload",
                store / "map.yaml",
                store / "planogram_db",
                out / f"{store.name}_{v}",
                params=StageParams(process=ProcessParams(workers=workers, min_views=v)),
                truth_path=store / "truth.json",
            )
        finally:
            job.recognize_frames = real
        if i == 0 and saved is not None and not saved.is_file():
            saved.write_bytes(pickle.dumps(kept))
        rows.append(_row(store, v, res.report))
        print(json.dumps(rows[-1]), flush=True)
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("stores", nargs="+", type=Path)
    ap.add_argument("--views", nargs="+", type=float, default=[0.0, 1.0, 1.5, 2.0])
    ap.add_argument("--keep", type=Path, help="folder to keep / reuse each store's recognition results in")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--json", type=Path)
    a = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for s in a.stores:
            rows.extend(tune(s, a.views, a.workers, Path(tmp), a.keep))
    print(
        "| store | min_views | recognized / used | length err % | worst dept % | classif. % | recall % | min filmed |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(
            f"| {r['store']} | {r['min_views']} | {r['recognized']} / {r['used']} | {r['length_error_pct']} | "
            f"{r['worst_department_pct']} | {r['classification_pct']} | {r['recall_pct']} | "
            f"{r['min_filmed_fraction']} |"
        )
    if a.json:
        a.json.write_text(json.dumps(rows, indent=1) + "\n")


if __name__ == "__main__":
    main()
