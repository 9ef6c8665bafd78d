"""Recognition on rendered simulator frames with ground truth, voting recognizer and sparse baseline side by side.

The model store (seeds 0 and 1) is generated; the robot stands 0.61 m in front of every face that holds
products, every 0.3 m along it, driving along the face with the side camera looking at it. Frames are rendered
with the photometric effects (noise, vignetting, JPEG; motion blur at the given speed). The true product boxes
are the projected front rectangles of the face's placements; products fully in view are to be found. A detection
counts when its centre falls inside a true box with the right label (one per true product); a detection on a
partly visible product of its own label is ignored. Label accuracy: of the true products with a detection
centre inside, the share whose strongest such detection has the right label. The library is built from the
store's written catalog at ``pixels_per_metre = fx / 0.61`` (as the processing job does).

    python benchmarks/bench_recognition_sim.py [--seeds 0,1] [--step 0.3] [--speed 0.5] [--no-write]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from _results import machine, read_section, refreshed, table, without_findings, write_section

from retailmap.camera import CameraModel
from retailmap.catalog import load_catalog
from retailmap.recognition import RecognitionParams, build_library, recognize
from retailmap.recognition.baseline import build_baseline, recognize_baseline
from retailmap.recognition.scoring import Score, score_frame
from retailmap.sim import FrameRenderer, generate_store, preset, write_store
from retailmap.sim.frame_truth import face_poses, product_boxes

OFFSET_M = 0.61


def run_store(seed: int, step: float, speed: float, params: RecognitionParams, limit: int) -> dict:
    store = generate_store(preset("model"), seed)
    camera = CameraModel()
    renderer = FrameRenderer(store, camera)
    with tempfile.TemporaryDirectory() as tmp:
        paths = write_store(store, tmp)
        catalog = load_catalog(paths.catalog)
        t = time.perf_counter()
        library = build_library(catalog, params, pixels_per_metre=camera.fx / OFFSET_M, cache=False)
        t_lib = time.perf_counter() - t
        base = build_baseline(catalog)
    views = [(f, pose) for f in store.faces if store.face_placements(f.id) for pose in face_poses(f, OFFSET_M, step)]
    views = views[:: max(1, -(-len(views) // limit))] if limit else views
    out = {"voting": [Score(), []], "baseline": [Score(), []]}
    recognize(renderer.render(views[0][1], 0), library, params)  # warm-up (index build)
    for i, (face, pose) in enumerate(views):
        img = renderer.render(pose, rng=seed * 100_000 + i, speed_mps=speed)
        truth = product_boxes(store, camera, pose, face)
        for name, fn in (
            ("voting", lambda im: recognize(im, library, params)),
            ("baseline", lambda im: recognize_baseline(im, base)),
        ):
            t = time.perf_counter()
            found = fn(img)
            out[name][1].append(time.perf_counter() - t)
            out[name][0] = out[name][0] + score_frame(found, truth)
    print(f"seed {seed}: {len(views)} frames, {len(catalog.products)} products", flush=True)
    return {"frames": len(views), "products": len(catalog.products), "lib_s": t_lib, "runs": out}


TITLE = "Recognition on simulated frames"


def findings(body: str) -> str:
    """Findings computed from the section's table: each method's worst store seed and its totals."""
    rows = table(body, "| store seed |")
    lines = ["Findings (computed by the script from the table above):", ""]
    methods = dict.fromkeys(r[3] for r in rows)
    for m in methods:
        seeds = [r for r in rows if r[3] == m and r[0] != "all"]
        total = next((r for r in rows if r[3] == m and r[0] == "all"), None)
        worst = {k: min(float(r[i]) for r in seeds) for k, i in (("precision", 7), ("recall", 8), ("label", 9))}
        head = f"- {m}: worst seed precision {worst['precision']:.3f}, recall {worst['recall']:.3f}, label accuracy "
        head += f"{worst['label']:.3f}"
        if total is not None:
            head += f"; all frames {total[5]} of {total[4]} true products found, {total[6]} false detections"
        lines.append(head)
    voting = [r for r in rows if r[0] == "all" and r[3].startswith("dense")]
    base = [r for r in rows if r[0] == "all" and r[3].startswith("sparse")]
    if voting and base and float(base[0][8]) > 0:
        lines.append(
            f"- dense voting recall {float(voting[0][8]):.3f} against the sparse baseline's {float(base[0][8]):.3f} "
            f"({float(voting[0][8]) / float(base[0][8]):.1f}x)"
        )
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seeds", default="0,1")
    ap.add_argument("--step", type=float, default=0.3, help="metres between poses along a face")
    ap.add_argument("--speed", type=float, default=0.5, help="robot speed for motion blur (m/s)")
    ap.add_argument("--limit", type=int, default=0, help="at most this many frames per store (0: all)")
    ap.add_argument("--no-write", action="store_true")
    ap.add_argument("--findings-only", action="store_true", help="recompute the findings of the table in RESULTS.md")
    args = ap.parse_args()
    if args.findings_only:
        measured = without_findings(read_section(TITLE))
        body = f"{measured}\n\n{findings(measured)}\n{refreshed()}"
        print(body)
        if not args.no_write:
            write_section(TITLE, body)
        return
    params = RecognitionParams()
    rows = []
    for seed in (int(s) for s in args.seeds.split(",")):
        r = run_store(seed, args.step, args.speed, params, args.limit)
        for name, (score, secs) in r["runs"].items():
            label = "dense SIFT voting (Local NBNN, hnsw)" if name == "voting" else "sparse SIFT + RANSAC"
            rows.append((seed, r["frames"], r["products"], label, score, statistics.median(secs)))
            print(rows[-1], flush=True)
    totals = {}
    for _, _, _, label, score, _ in rows:
        totals[label] = totals.get(label, Score()) + score
    lines = [
        machine(),
        "",
        " ".join(__doc__.split("\n\n")[1].split()),
        "",
        f"Voting: robot-mode defaults (`RecognitionParams()`: one scale, step {params.frame_step_px} px, "
        f"K_w={params.descriptors_per_class}, threshold {params.threshold}); baseline: `BaselineParams()` "
        f"(ratio 0.75, >= 8 RANSAC inliers, one detection per product). Motion blur at {args.speed} m/s, poses "
        f"every {args.step} m. Seconds per frame: median recognition time (rendering excluded), loaded 2-core "
        "machine.",
        "",
        "| store seed | frames | products | method | true products | TP | FP | precision | recall "
        "| label accuracy | s / frame |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for seed, frames, products, label, s, sec in rows:
        lines.append(
            f"| {seed} | {frames} | {products} | {label} | {s.tp + s.fn} | {s.tp} | {s.fp} | {s.precision:.3f} "
            f"| {s.recall:.3f} | {s.accuracy:.3f} | {sec:.3f} |"
        )
    for label, s in totals.items():
        lines.append(
            f"| all | | | {label} | {s.tp + s.fn} | {s.tp} | {s.fp} | {s.precision:.3f} | {s.recall:.3f} "
            f"| {s.accuracy:.3f} | |"
        )
    body = "\n".join(lines)
    body += "\n\n" + findings(body)
    print(body)
    if not args.no_write:
        write_section(TITLE, body)


if __name__ == "__main__":
    main()
