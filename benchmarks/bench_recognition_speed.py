"""Recognition speed on the simulator's own catalogs (robot mode), NN recall, and growth to ~1,000 products.

Catalogs: the `model` store's (seed 0, 64 products), the `large` store's (seed 0, ~1,000 products) and a
250-product sub-catalog of the large one (the products of whole faces picked in a seeded order, filled up with
other products of the catalog as distractors; written with `save_catalog`). Frames: 640 x 480, rendered by
`FrameRenderer` with the robot 0.61 m in front of the store's own faces (for the sub-catalog, only the faces
whose products it holds), every 0.3 m along them, evenly sampled over the store, with photometric effects and
motion blur at 0.5 m/s; the true boxes come from `frame_truth.product_boxes` and `score_frame` scores them (a
detection counts when its centre is inside a fully visible true product of its label). The library is built
as the processing job does: `build_library(catalog, RecognitionParams(), pixels_per_metre=fx / 0.61)`.
Each catalog size runs in its own child process (peak RSS per size; it includes the generated store).

    python benchmarks/bench_recognition_speed.py [--no-write] [--frames 10]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from _results import machine, read_section, write_section

from retailmap.camera import CameraModel
from retailmap.catalog import Catalog, load_catalog
from retailmap.catalog_writer import save_catalog
from retailmap.recognition import RecognitionParams, build_library, recognize_frame
from retailmap.recognition.dense_sift import describe
from retailmap.recognition.nbnn import shared_index
from retailmap.recognition.nn import ExactIndex
from retailmap.recognition.scoring import Score, score_frame
from retailmap.sim import FrameRenderer, Store, generate_store, preset, write_store
from retailmap.sim.frame_truth import face_poses, product_boxes

OFFSET_M = 0.61
STEP_M = 0.3
SPEED_MPS = 0.5
SEED = 0
DEFAULT_FLOOR = RecognitionParams().vote_floor
TITLE = "Product recognition speed"
NOTES = "one-off tuning experiments (vote floor, frame mesh): docs/tuning_notes.md"


def sub_catalog(store: Store, full: Catalog, n: int, root: Path) -> tuple[Catalog, set[str]]:
    """Write an ``n``-product sub-catalog: whole faces in a seeded order, then distractors; return it + faces."""
    order = np.random.default_rng(SEED).permutation(len(store.faces))
    chosen: list[str] = []
    faces: set[str] = set()
    for i in order:
        f = store.faces[int(i)]
        ids = {pl.product_id for pl in store.face_placements(f.id)}
        new = ids - set(chosen)
        if ids and len(chosen) + len(new) <= n:
            chosen += sorted(new)
            faces.add(f.id)
    chosen += [p.id for p in full.products if p.id not in set(chosen)][: n - len(chosen)]
    keep = set(chosen)
    products = tuple(p for p in full.products if p.id in keep)
    used = {d for p in products for d in p.departments}
    save_catalog(Catalog(root, tuple(d for d in full.departments if d.id in used), products), root)
    for p in products:
        shutil.copytree(full.root / "templates" / p.id, root / "templates" / p.id)
    return load_catalog(root), faces


def run_size(
    store_name: str, subset: int, step: int, backend: str, ef: int, floors: list[float], n_frames: int, recall: bool
) -> list[dict[str, Any]]:
    store = generate_store(preset(store_name), SEED)
    camera = CameraModel()
    d = RecognitionParams()  # the threshold goes with the mesh density (RecognitionParams.threshold)
    base = RecognitionParams(
        frame_step_px=step, threshold=d.threshold * (d.frame_step_px / step) ** 2, backend=backend, hnsw_ef=ef
    )
    with tempfile.TemporaryDirectory() as tmp:
        t = time.perf_counter()
        catalog = load_catalog(write_store(store, Path(tmp) / "store").catalog)
        t_write = time.perf_counter() - t
        faces = {f.id for f in store.faces}
        if subset:
            catalog, faces = sub_catalog(store, catalog, subset, Path(tmp) / "sub")
        t = time.perf_counter()
        lib = build_library(catalog, base, pixels_per_metre=camera.fx / OFFSET_M, cache=False)
        t_lib = time.perf_counter() - t
        t = time.perf_counter()
        shared_index(lib, base)
        t_index = time.perf_counter() - t
    views = [
        (f, pose)
        for f in store.faces
        if f.id in faces and store.face_placements(f.id)
        for pose in face_poses(f, OFFSET_M, STEP_M)
    ]
    views = views[:: max(1, len(views) // n_frames)][:n_frames]
    renderer = FrameRenderer(store, camera)
    frames = [
        (renderer.render(pose, rng=SEED * 100_000 + i, speed_mps=SPEED_MPS), product_boxes(store, camera, pose, f))
        for i, (f, pose) in enumerate(views)
    ]
    variants = [dataclasses.replace(base, vote_floor=v) for v in floors]
    recognize_frame(frames[0][0], lib, base)  # warm-up
    timings: list[list[Any]] = [[] for _ in variants]
    maps: list[list[int]] = [[] for _ in variants]
    scores = [Score() for _ in variants]
    for i, (img, truth) in enumerate(frames):
        for j in range(len(variants)) if i % 2 == 0 else reversed(range(len(variants))):  # alternate the order
            r = recognize_frame(img, lib, variants[j])
            timings[j].append(r.timings)
            maps[j].append(len(r.maps.classes))
            scores[j] = scores[j] + score_frame(r.detections, truth)
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    rows = []
    for p, ts, ms, sc in zip(variants, timings, maps, scores, strict=True):
        rows.append(
            {
                "store": store_name if not subset else f"{store_name} subset",
                "products": len(catalog.products),
                "step": step,
                "backend": backend if backend == "exact" else f"hnsw ef={ef}",
                "floor": p.vote_floor,
                "descriptors": len(lib.labels),
                "frames": len(frames),
                "maps": statistics.median(ms),
                "sift": statistics.median(t.sift for t in ts),
                "search": statistics.median(t.search for t in ts),
                "voting": statistics.median(t.voting for t in ts),
                "total": statistics.median(t.total for t in ts),
                "precision": sc.precision,
                "recall": sc.recall,
                "accuracy": sc.accuracy,
                "true": sc.tp + sc.fn,
                "write_s": t_write,
                "build_s": t_lib,
                "index_s": t_index,
                "maxrss_mb": rss,
            }
        )
    if recall:
        p = base
        _, x = describe(
            frames[0][0], p.frame_step_px, p.patch_px, p.frame_min_contrast, p.colour_weight, root=p.root_sift
        )
        _, exact = ExactIndex.build(lib.descriptors).query(x, p.k + 1)
        _, approx = shared_index(lib, dataclasses.replace(p, backend="hnsw")).query(x, p.k + 1)
        rows[0]["recall_at_1"] = float((exact[:, 0] == approx[:, 0]).mean())
        rows[0]["recall_at_k"] = float(
            np.mean([len(set(a) & set(b)) / len(a) for a, b in zip(exact, approx, strict=True)])
        )
        rows[0]["queries"] = len(x)
    return rows


def _table(results: list[dict[str, Any]]) -> list[str]:
    lines = [
        "| catalog | products | frame step | backend | vote floor | descriptors | frames | maps | SIFT | search "
        "| voting | total | frames/s | precision | recall | label acc. | library build s | index build s "
        "| peak RSS MB |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in results:
        lines.append(
            f"| {r['store']} | {r['products']} | {r['step']} px | {r['backend']} | {r['floor']:g} "
            f"| {r['descriptors']} | {r['frames']} | {r['maps']:g} | {r['sift']:.3f} | {r['search']:.3f} "
            f"| {r['voting']:.3f} | {r['total']:.3f} | {1 / r['total']:.1f} | {r['precision']:.2f} "
            f"| {r['recall']:.2f} | {r['accuracy']:.2f} | {r['build_s']:.1f} | {r['index_s']:.1f} "
            f"| {r['maxrss_mb']:.0f} |"
        )
    return lines


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--no-write", action="store_true", help="print only, do not update RESULTS.md")
    ap.add_argument("--frames", type=int, default=10, help="frames per row (the exact-search row uses half)")
    ap.add_argument("--child", help=argparse.SUPPRESS)
    ap.add_argument(
        "--findings-only", action="store_true", help="rewrite the section in RESULTS.md without the moved one-off notes"
    )
    args = ap.parse_args()
    if args.findings_only:  # the findings are computed at measurement time; only the one-off notes move out
        measured = read_section(TITLE).split("\n\nChoice of the default vote floor", 1)[0].rstrip()
        body = measured.replace("aliasing below)", "aliasing, docs/tuning_notes.md)") + f"\n\nSee {NOTES}."
        print(body)
        if not args.no_write:
            write_section(TITLE, body)
        return
    if args.child:
        print(json.dumps(run_size(**json.loads(args.child))))
        return
    load_start = os.getloadavg()
    t_start = time.perf_counter()
    both = [DEFAULT_FLOOR, 0.0]
    n = args.frames
    ef = RecognitionParams().hnsw_ef  # the default query beam; ef=24 at 8 px shown beside it
    hn = dict(backend="hnsw", ef=ef, recall=False)
    d = RecognitionParams().frame_step_px  # the default frame mesh; 5 px (the paper's) shown beside it
    configs: list[dict[str, Any]] = [
        dict(store_name="model", subset=0, step=d, **{**hn, "recall": True}, floors=both, n_frames=n),
        dict(store_name="model", subset=0, step=5, **hn, floors=[DEFAULT_FLOOR], n_frames=n),
        dict(store_name="model", subset=0, step=8, **hn, floors=[DEFAULT_FLOOR], n_frames=n),
        dict(
            store_name="model", subset=0, step=8, **{**hn, "ef": 24, "recall": True}, floors=[DEFAULT_FLOOR], n_frames=n
        ),
        dict(
            store_name="model",
            subset=0,
            step=d,
            backend="exact",
            ef=ef,
            recall=False,
            floors=[DEFAULT_FLOOR],
            n_frames=max(2, n // 2),
        ),
        dict(store_name="large", subset=250, step=d, **hn, floors=both, n_frames=n),
        dict(store_name="large", subset=0, step=d, **hn, floors=both, n_frames=n),
        dict(store_name="large", subset=0, step=5, **hn, floors=[DEFAULT_FLOOR], n_frames=n),
    ]
    results = []
    for c in configs:
        out = subprocess.run(
            [sys.executable, __file__, "--child", json.dumps(c)], capture_output=True, text=True, check=True
        ).stdout
        rows = json.loads(out.strip().splitlines()[-1])
        for r in rows:
            print({k: round(v, 4) if isinstance(v, float) else v for k, v in r.items()}, flush=True)
        results += rows
    load_end = os.getloadavg()
    minutes = (time.perf_counter() - t_start) / 60
    by = {(r["store"], r["step"], r["backend"], r["floor"]): r for r in results}
    hn_name = f"hnsw ef={ef}"
    m_on, m_off = by[("model", d, hn_name, DEFAULT_FLOOR)], by[("model", d, hn_name, 0.0)]
    s_on = by[("large subset", d, hn_name, DEFAULT_FLOOR)]
    l_on, l_off = by[("large", d, hn_name, DEFAULT_FLOOR)], by[("large", d, hn_name, 0.0)]
    m5, l5 = by[("model", 5, hn_name, DEFAULT_FLOOR)], by[("large", 5, hn_name, DEFAULT_FLOOR)]
    m8 = by[("model", 8, hn_name, DEFAULT_FLOOR)]
    quality = ("precision", "recall", "accuracy")
    same = "the same" if all(a[q] == b[q] for a, b in ((m_on, m_off), (l_on, l_off)) for q in quality) else "changed"
    ratio = l_on["descriptors"] / m_on["descriptors"]
    growth = "sublinear" if l_on["search"] / m_on["search"] < ratio else "not sublinear"
    lines = [
        machine(),
        "",
        " ".join(__doc__.split("\n\n")[1].split()),
        "",
        "Robot-mode defaults (`RecognitionParams()`: one scale, no rotations, chroma + RootSIFT, K_w = "
        f"{RecognitionParams().descriptors_per_class}, Local NBNN k = 10, sigma 16 px, threshold "
        f"{RecognitionParams().threshold:g}, vote floor {DEFAULT_FLOOR:g}) unless a column says otherwise. "
        f"Seconds per frame are medians over the frames (after one warm-up; the exact-search row uses {max(2, n // 2)} "
        "frames); precision / recall / label accuracy over all the row's frames. `maps`: median number of "
        "per-class heat maps made per frame; `vote floor 0` = no pruning (every class with a vote gets a map). "
        "Pruning on and off run on the same frames in the same process, alternating. Memory = peak RSS of the "
        f"child process. Load average (1, 5, 15 min) at start {load_start[0]:.1f} / {load_start[1]:.1f} / "
        f"{load_start[2]:.1f}, at end {load_end[0]:.1f} / {load_end[1]:.1f} / {load_end[2]:.1f} on the 2 cores "
        f"(other jobs shared them); whole run {minutes:.1f} min.",
        "",
        *_table(results),
        "",
    ]
    for r in (r for r in results if "recall_at_1" in r):
        lines.append(
            f"{r['backend']} (M=16) against exact (faiss IndexFlatL2), one frame's {r['queries']} descriptors (step "
            f"{r['step']} px) against the {r['descriptors']}-descriptor model-store library: recall@1 "
            f"{r['recall_at_1']:.3f}, recall@11 {r['recall_at_k']:.3f}."
        )
    lines += [
        "",
        f"Findings: from {m_on['products']} to {l_on['products']} products ({ratio:.0f}x "
        f"the descriptors) search time grows {l_on['search'] / m_on['search']:.1f}x (HNSW, {growth}) and the whole "
        f"frame {l_on['total'] / m_on['total']:.1f}x ({1 / m_on['total']:.1f} -> {1 / l_on['total']:.1f} frames/s; "
        f"{s_on['products']} products: {1 / s_on['total']:.1f}). Vote pruning (classes whose summed vote weight is "
        f"below vote_floor x threshold get no heat map; they cannot reach the threshold) cuts voting at "
        f"{l_on['products']} products from {l_off['voting']:.3f} to {l_on['voting']:.3f} s/frame "
        f"({l_off['maps']:g} -> {l_on['maps']:g} maps) and at {m_on['products']} from {m_off['voting']:.3f} to "
        f"{m_on['voting']:.3f}, with {same} precision / recall / label accuracy "
        f"({l_on['precision']:.2f} / {l_on['recall']:.2f} / {l_on['accuracy']:.2f} vs {l_off['precision']:.2f} / "
        f"{l_off['recall']:.2f} / {l_off['accuracy']:.2f} at {l_on['products']}). The default {d} px frame mesh gives "
        f"{1 / m_on['total']:.1f} frames/s per process on the model store, the paper's 5 px {1 / m5['total']:.1f} "
        f"(precision / recall / label accuracy {m5['precision']:.2f} / {m5['recall']:.2f} / {m5['accuracy']:.2f}; at "
        f"{l5['products']} products {l5['precision']:.2f} / {l5['recall']:.2f} / {l5['accuracy']:.2f}: the mesh "
        f"aliasing, docs/tuning_notes.md), an 8 px mesh {1 / m8['total']:.1f}. Memory at "
        f"{l_on['products']} products: {l_on['maxrss_mb'] / 1024:.1f} GB peak RSS (target < 4 GB); building the "
        f"library takes {l_on['build_s']:.0f} s and its HNSW index {l_on['index_s']:.0f} s (both cached on disk by "
        "the processing job; this benchmark caches nothing). Detection quality by catalog size on these "
        f"frames: precision / recall {m_on['precision']:.2f} / {m_on['recall']:.2f} at {m_on['products']}, "
        f"{s_on['precision']:.2f} / {s_on['recall']:.2f} at {s_on['products']}, {l_on['precision']:.2f} / "
        f"{l_on['recall']:.2f} at {l_on['products']} products ({l_on['true']} true products in those frames); "
        f"HNSW recall@1 against exact search is {m_on['recall_at_1']:.2f} at the model store.",
    ]
    lines += ["", f"See {NOTES}."]
    body = "\n".join(lines)
    print(body)
    if not args.no_write:
        write_section(TITLE, body)


if __name__ == "__main__":
    main()
