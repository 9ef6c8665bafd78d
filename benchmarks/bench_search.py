"""Nearest-neighbour search on real robot frames: HNSW query beam and threads against exact search.

For one simulated store folder (``retailmap simulate --out S ...``; the sweep's stores work) the upload goes
through the processing job's admission (scan matching off: only the images matter here) and every
``--every``-th frame that would be recognized is kept, at the scale recognition sees it. Their dense SIFT
descriptors are searched in the store's template library, once exactly (faiss ``IndexFlatL2``) and once per HNSW
beam ``hnsw_ef`` and query thread count. Per setting: CPU seconds of the search per frame (process time, every
thread counted), recall of the exact k + 1 neighbours (Local NBNN's k and its background neighbour) and of the
exact nearest one, and the frame's detections against those made with exact search (same label within half a
box: recall and precision against exact).

Prints a table and writes section "Search beam and threads on robot frames" of benchmarks/RESULTS.md (unless
``--no-write``). With ``--pca D ...`` the same is measured for libraries whose descriptors are projected onto D
principal axes (``pca_dims``; recall still against exact search on the full descriptors). Usage:
``python benchmarks/bench_search.py STORE [--every 10] [--ef 48 32 24 16] [--threads 1 0] [--pca 64 48]
[--no-write]`` (threads 0: hnswlib's default, every core).
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import statistics
import time
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
from _results import machine, write_section

import retailmap.processing.job as job
from retailmap.catalog import load_catalog
from retailmap.errors import NothingUsableError
from retailmap.localization import ScanMatchParams
from retailmap.processing.frames import FrameResult
from retailmap.processing.job import process_run
from retailmap.processing.params import ProcessParams, StageParams
from retailmap.recognition.detect import recognize_frame
from retailmap.recognition.library import build_library
from retailmap.recognition.nbnn import shared_index
from retailmap.recognition.nn import ExactIndex, HnswIndex, hnsw
from retailmap.recognition.params import Backend, RecognitionParams
from retailmap.recognition.records import Detection
from retailmap.shelves import ShelfParams
from retailmap.upload.any_upload import read_upload

TITLE = "Search beam and threads on robot frames"
Image = npt.NDArray[np.uint8]


def capture(store: Path, every: int, work: Path) -> list[tuple[int, Image]]:
    """Every ``every``-th image the job would recognize in ``store``'s upload (the job's own admission)."""
    kept: list[tuple[int, Image]] = []
    real = job.recognize_frames

    def keeping(frames: Iterable[tuple[int, Image]], **kw: Any) -> Iterator[FrameResult]:
        for n, (index, image) in enumerate(frames):
            if n % every == 0:
                kept.append((index, image))
            yield FrameResult(index, ())

    job.recognize_frames = keeping  # type: ignore[assignment]
    try:
        process_run(
            store / "upload",
            store / "map.yaml",
            store / "planogram_db",
            work / "run",
            params=StageParams(process=ProcessParams(workers=1), scan_match=ScanMatchParams(enabled=False)),
        )
    except NothingUsableError:  # no detections by design: only the images were wanted
        pass
    finally:
        job.recognize_frames = real
    return kept


def _same(a: Detection, b: Detection) -> bool:
    ax, ay = a.centre
    bx, by = b.centre
    return a.label == b.label and abs(ax - bx) < 0.5 * max(a.w, b.w) and abs(ay - by) < 0.5 * max(a.h, b.h)


def _agreement(exact: list[list[Detection]], got: list[list[Detection]]) -> tuple[float, float]:
    """Detection recall and precision of ``got`` against ``exact``, pooled over the frames (percent)."""
    hit = sum(sum(any(_same(e, g) for g in gs) for e in es) for es, gs in zip(exact, got, strict=True))
    kept = sum(sum(any(_same(e, g) for e in es) for g in gs) for es, gs in zip(exact, got, strict=True))
    n_e, n_g = sum(map(len, exact)), sum(map(len, got))
    return 100.0 * hit / max(n_e, 1), 100.0 * kept / max(n_g, 1)


def bench(store: Path, every: int, efs: list[int], threads: list[int], pcas: list[int], work: Path) -> dict[str, Any]:
    frames = capture(store, every, work)
    catalog = load_catalog(store / "planogram_db")
    base = RecognitionParams()
    ppm = read_upload(store / "upload").camera.fx / ShelfParams().offset_m
    lib = build_library(catalog, base, pixels_per_metre=ppm)
    from retailmap.recognition.dense_sift import describe

    descs = [
        describe(
            im, base.frame_step_px, base.patch_px, base.frame_min_contrast, base.colour_weight, root=base.root_sift
        )[1]
        for _, im in frames
    ]
    k = base.k + 1
    exact = ExactIndex.build(lib.descriptors)
    truth = [exact.query(d, k)[1] for d in descs]
    exact_params = dataclasses.replace(base, backend=Backend.EXACT)
    exact_dets = [recognize_frame(im, lib, exact_params).detections for _, im in frames]
    rows = []
    full = lib
    for ef, dims in [(ef, 0) for ef in efs] + [(ef, d) for d in pcas for ef in efs]:
        params = dataclasses.replace(base, hnsw_ef=ef, pca_dims=dims)
        lib = build_library(catalog, params, pixels_per_metre=ppm) if dims else full
        index = shared_index(lib, params)
        assert isinstance(index, HnswIndex)
        index.index.set_ef(ef)
        det_rec = det_prec = float("nan")
        for n_th, th in enumerate(threads):
            hnsw.set_query_threads(th if th > 0 else -1)
            cpu, rec_k, rec_1 = [], [], []
            for d, t in zip(descs, truth, strict=True):
                c0 = time.process_time()
                _, idx = index.query(lib.projection.apply(d) if lib.projection else d, k)
                cpu.append(time.process_time() - c0)
                rec_k.append(np.mean([len(np.intersect1d(a, b)) / k for a, b in zip(idx, t, strict=True)]))
                rec_1.append(float(np.mean(idx[:, 0] == t[:, 0])))
            if n_th == 0:  # the threads change the time, not the neighbours
                dets = [recognize_frame(im, lib, params).detections for _, im in frames]
                det_rec, det_prec = _agreement(exact_dets, dets)
            rows.append(
                {
                    "ef": ef,
                    "pca": dims,
                    "kept_variance": lib.projection.kept_variance if lib.projection else 1.0,
                    "threads": th,
                    "cpu_ms": 1000 * statistics.mean(cpu),
                    "recall_k": 100 * statistics.mean(rec_k),
                    "recall_k_worst": 100 * min(rec_k),
                    "recall_1": 100 * statistics.mean(rec_1),
                    "det_recall": det_rec,
                    "det_precision": det_prec,
                }
            )
            print(rows[-1], flush=True)
    hnsw.set_query_threads(-1)
    return {
        "store": store.name,
        "frames": len(frames),
        "every": every,
        "descriptors": int(np.mean([len(d) for d in descs])),
        "library": len(lib.descriptors),
        "detections": sum(map(len, exact_dets)),
        "rows": rows,
    }


def _dims(r: dict[str, Any]) -> str:
    return f"{r['pca']} ({100 * r['kept_variance']:.0f} %)" if r.get("pca") else "off"


def render(res: dict[str, Any], load: str) -> str:
    lines = [
        "| pca_dims (variance kept) | hnsw_ef | query threads | search CPU ms / frame "
        "| recall@k+1 % (worst frame) | recall@1 % | detections kept % | detections exact % |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in res["rows"]:
        lines.append(
            f"| {_dims(r)} | {r['ef']} | {r['threads'] or 'all'} | {r['cpu_ms']:.0f} | "
            f"{r['recall_k']:.1f} ({r['recall_k_worst']:.1f}) "
            f"| {r['recall_1']:.1f} | {r['det_recall']:.1f} | {r['det_precision']:.1f} |"
        )
    ref = next((r for r in res["rows"] if r["ef"] == 48 and r["threads"] == 0), res["rows"][0])
    good = [r for r in res["rows"] if r["det_recall"] >= 99.0 and r["det_precision"] >= 99.0]
    best = min(good or res["rows"], key=lambda r: r["cpu_ms"])
    return "\n".join(
        [
            machine() + f" Load average at the start: {load}.",
            "",
            f"Store `{res['store']}`: {res['frames']} frames (the job's own "
            f"admission and scaling), {res['descriptors']} descriptors a frame on average, library of {res['library']} "
            f"descriptors, {res['detections']} detections with exact search. Recall: share of the exact k + 1 "
            "neighbours (or the nearest one) the HNSW search returns; detections kept: exact-search detections "
            "found again (same label, centre within half a box), detections exact: the setting's detections "
            "that exact search also made.",
            "",
            *lines,
            "",
            "Findings (computed by the script from the rows above):",
            "",
            f"- Cheapest setting that keeps >= 99 % of the exact-search detections (and makes >= 99 % of its own "
            f"exactly so): pca_dims {_dims(best)}, hnsw_ef {best['ef']} with {best['threads'] or 'all'} "
            "query thread(s), "
            f"{best['cpu_ms']:.0f} CPU ms a frame against {ref['cpu_ms']:.0f} for hnsw_ef {ref['ef']} on every "
            f"core ({ref['cpu_ms'] / best['cpu_ms']:.2f}x); recall@k+1 {best['recall_k']:.1f} % "
            f"(vs {ref['recall_k']:.1f} %), detections kept {best['det_recall']:.1f} % (vs {ref['det_recall']:.1f} %).",
        ]
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("store", type=Path)
    ap.add_argument("--every", type=int, default=10, help="keep every n-th recognized frame")
    ap.add_argument("--ef", nargs="+", type=int, default=[48, 32, 24, 16])
    ap.add_argument("--threads", nargs="+", type=int, default=[1, 0], help="query threads (0: every core)")
    ap.add_argument("--pca", nargs="*", type=int, default=[], help="also these pca_dims (each ef)")
    ap.add_argument("--work", type=Path, default=None, help="scratch folder (default: a temporary one)")
    ap.add_argument("--no-write", action="store_true", help="print only, leave RESULTS.md alone")
    a = ap.parse_args()
    load = "{:.2f} {:.2f} {:.2f}".format(*os.getloadavg())
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        res = bench(a.store, a.every, a.ef, a.threads, a.pca, a.work or Path(tmp))
    body = render(res, load)
    print(body)
    if not a.no_write:
        write_section(TITLE, body)


if __name__ == "__main__":
    main()
