"""Recognition speed at 640 x 480 (robot mode: known camera scale), NN recall, and growth to ~1,000 products.

Catalogs are synthesised from the 31 grocery iconic templates (the simulator's catalogs are not available
yet): variant i of a template is its hue rotated by a multiple of 360 / n degrees, mirrored for odd i, so a
60-product catalog is 31 originals + 29 variants and a 1,000-product one has 32 variants per template. Frames:
a grey noisy shelf back with 8 products pasted at the camera scale (fx = 525 px at 0.61 m: 860 px/m, products
0.20 m high, width from the template's aspect), so detection precision/recall can be measured too (a detection
counts when its centre falls in a true box with the right label).

    python benchmarks/bench_recognition_speed.py [--no-write] [--sizes 60,250,1000]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from _results import SHARED, machine, write_section

from retailmap.catalog import Catalog, Department, Product, load_catalog, save_catalog
from retailmap.recognition import RecognitionParams, build_library, recognize_frame
from retailmap.recognition.nbnn import shared_index
from retailmap.recognition.nn import ExactIndex
from retailmap.recognition.templates import crop_to_product

PPM = 525.0 / 0.61
SIZE_M = (0.07, 0.20)  # height is used; width follows each template
FRAME = (480, 640)


def variant(img: np.ndarray, i: int, n: int) -> np.ndarray:
    hsv = cv2.cvtColor(img, cv2.COLOR_BGR2HSV)
    hsv[:, :, 0] = ((hsv[:, :, 0].astype(int) + (i * 180) // n) % 180).astype(np.uint8)
    out = cv2.cvtColor(hsv, cv2.COLOR_HSV2BGR)
    return out[:, ::-1].copy() if i % 2 else out


def synth_catalog(root: Path, n: int) -> Catalog:
    base = load_catalog(SHARED / "products" / "grocery_store")
    per = -(-n // len(base.products))
    prods = []
    for k in range(n):
        src, i = base.products[k % len(base.products)], k // len(base.products)
        pid = src.id if i == 0 else f"{src.id}~v{i}"
        folder = root / "templates" / pid
        folder.mkdir(parents=True, exist_ok=True)
        img = cv2.imread(str(src.templates[0]))
        cv2.imwrite(str(folder / "front.png"), img if i == 0 else variant(img, i, per))
        crop, _ = crop_to_product(img, 235)
        width_m = SIZE_M[1] * crop.shape[1] / crop.shape[0]  # catalog size consistent with the template's aspect
        prods.append(Product(pid, pid, "", width_m, SIZE_M[1], ("all",)))
    save_catalog(Catalog(root, (Department("all", "All", "#808080"),), tuple(prods)), root)
    return load_catalog(root)


def frames(cat: Catalog, count: int, seed: int = 0) -> list[tuple[np.ndarray, list[tuple[str, tuple[float, ...]]]]]:
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(count):
        img = np.clip(110 + rng.normal(0, 10, (*FRAME, 3)), 0, 255).astype(np.uint8)
        truth = []
        for slot in range(8):
            p = cat.products[int(rng.integers(len(cat.products)))]
            crop, _ = crop_to_product(cv2.imread(str(p.templates[0])), 235)
            h = round(SIZE_M[1] * PPM)
            w = round(p.width_m * PPM)
            face = cv2.resize(crop, (w, h), interpolation=cv2.INTER_AREA)
            x0 = 10 + (slot % 4) * 158 + int(rng.integers(0, max(1, 150 - w)))
            y0 = 20 + (slot // 4) * 230 + int(rng.integers(0, 20))
            y1, x1 = min(FRAME[0], y0 + h), min(FRAME[1], x0 + w)
            img[y0:y1, x0:x1] = face[: y1 - y0, : x1 - x0]
            truth.append((p.id, (x0, y0, x1, y1)))
        out.append((img, truth))
    return out


def run_size(n: int, kw: int, step: int, backend: str, n_frames: int, recall: bool, ef: int = 48) -> dict:
    params = RecognitionParams(descriptors_per_class=kw, frame_step_px=step, backend=backend, hnsw_ef=ef)
    with tempfile.TemporaryDirectory() as tmp:
        cat = synth_catalog(Path(tmp) / "cat", n)
        t = time.perf_counter()
        lib = build_library(cat, params, pixels_per_metre=PPM, cache=False)
        t_lib = time.perf_counter() - t
        t = time.perf_counter()
        shared_index(lib, params)
        t_index = time.perf_counter() - t
        test = frames(cat, n_frames)
        recognize_frame(test[0][0], lib, params)  # warm-up
        rows, tp, fp, fn, right = [], 0, 0, 0, 0
        for img, truth in test:
            r = recognize_frame(img, lib, params)
            rows.append(r.timings)
            hit = set()
            for d in r.detections:
                cx, cy = d.centre
                ok = [j for j, (pid, (x0, y0, x1, y1)) in enumerate(truth) if x0 <= cx < x1 and y0 <= cy < y1]
                if ok and truth[ok[0]][0] == d.label and ok[0] not in hit:
                    tp += 1
                    hit.add(ok[0])
                else:
                    fp += 1
                right += bool(ok) and truth[ok[0]][0] == d.label
            fn += len(truth) - len(hit)
        res = {
            "products": n,
            "K_w": kw,
            "step": step,
            "backend": backend if backend == "exact" else f"hnsw ef={ef}",
            "descriptors": len(lib.labels),
            "build_s": t_lib,
            "index_s": t_index,
            "sift": statistics.median(t.sift for t in rows),
            "search": statistics.median(t.search for t in rows),
            "voting": statistics.median(t.voting for t in rows),
            "total": statistics.median(t.total for t in rows),
            "precision": tp / max(1, tp + fp),
            "recall": tp / max(1, tp + fn),
            "maxrss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        }
        if recall:
            from retailmap.recognition.dense_sift import describe

            p = params
            _, x = describe(test[0][0], p.frame_step_px, p.patch_px, p.min_contrast, p.colour_weight, root=p.root_sift)
            _, ex = ExactIndex.build(lib.descriptors).query(x, p.k + 1)
            hn = shared_index(lib, dataclasses.replace(params, backend="hnsw"))
            t = time.perf_counter()
            _, ap = hn.query(x, p.k + 1)
            res["hnsw_query_s"] = time.perf_counter() - t
            res["recall_at_1"] = float((ex[:, 0] == ap[:, 0]).mean())
            res["recall_at_k"] = float(np.mean([len(set(a) & set(b)) / len(a) for a, b in zip(ex, ap, strict=True)]))
        return res


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--no-write", action="store_true")
    ap.add_argument("--sizes", default="60,250,1000")
    ap.add_argument("--frames", type=int, default=8)
    ap.add_argument("--child", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        print(json.dumps(run_size(**json.loads(args.child))))
        return
    configs = [
        dict(n=60, kw=2000, step=5, backend="hnsw", recall=True),
        dict(n=60, kw=2000, step=8, backend="hnsw", recall=False),
        dict(n=60, kw=2000, step=8, backend="hnsw", recall=True, ef=24),
        dict(n=60, kw=2000, step=5, backend="exact", recall=False),
    ]
    configs += [dict(n=int(s), kw=600, step=8, backend="hnsw", recall=False) for s in args.sizes.split(",")]
    results = []
    for c in configs:
        c = {**c, "n_frames": args.frames}
        out = subprocess.run(
            [sys.executable, __file__, "--child", json.dumps(c)], capture_output=True, text=True, check=True
        ).stdout
        r = json.loads(out.strip().splitlines()[-1])
        print(r, flush=True)
        results.append(r)
    lines = [
        machine(),
        "",
        __doc__.split("\n\n")[1].replace("\n", " "),
        "",
        "Robot-mode defaults (one scale, no rotations, chroma + RootSIFT, k=10, sigma 16 px). Load from other "
        "jobs on the 2 shared cores was high (load average 3-5) while this ran. Medians over "
        f"{args.frames} frames (after one warm-up), seconds per frame; memory = peak RSS of the process.",
        "",
        "| products | K_w | frame step | backend | descriptors | SIFT | search | voting | total | frames/s "
        "| precision | recall | library build s | index build s | peak RSS MB |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in results:
        lines.append(
            f"| {r['products']} | {r['K_w']} | {r['step']} px | {r['backend']} | {r['descriptors']} | {r['sift']:.3f} "
            f"| {r['search']:.3f} | {r['voting']:.3f} | {r['total']:.3f} | {1 / r['total']:.1f} "
            f"| {r['precision']:.2f} | {r['recall']:.2f} | {r['build_s']:.1f} | {r['index_s']:.1f} "
            f"| {r['maxrss_mb']:.0f} |"
        )
    lines.append("")
    for rec in (r for r in results if "recall_at_1" in r):
        lines.append(
            f"{rec['backend']} (M=16) against exact (faiss IndexFlatL2), one frame's descriptors against the "
            f"{rec['descriptors']}-descriptor library: recall@1 {rec['recall_at_1']:.3f}, recall@11 "
            f"{rec['recall_at_k']:.3f}."
        )
    body = "\n".join(lines)
    print(body)
    if not args.no_write:
        write_section("Product recognition speed", body)


if __name__ == "__main__":
    main()
