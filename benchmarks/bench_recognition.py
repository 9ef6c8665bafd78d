"""Product recognition accuracy on real photos (Grocery Store Dataset, 31 packaged classes).

Whole-image classification: the label of the strongest detection (or of the strongest class when nothing
passes the threshold); top-5 from the strongest detection's probabilities, then the class heat maxima.
Runs the voting recognizer (Local NBNN, NBNN) with the iconic templates alone and with the two extra
training photos per class added as templates, and the sparse SIFT + RANSAC baseline, in one run.

    python benchmarks/bench_recognition.py [--every N] [--no-write]
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import sys
import time
from collections import defaultdict
from pathlib import Path

import cv2

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from _results import SHARED, machine, write_section

from retailmap.catalog import Catalog, load_catalog
from retailmap.recognition import RecognitionParams, build_library, rank_classes, recognize_frame
from retailmap.recognition.baseline import build_baseline, rank_baseline
from retailmap.recognition.params import UNKNOWN_SCALE

GROCERY = SHARED / "products" / "grocery_store"

# General settings for photos of unknown scale and pose (chosen on templates_extra_train, see RESULTS.md):
# three template scales a factor ~1.4 apart, +-15 degree in-plane rotations (defaults: chroma, RootSIFT).
PHOTO_PARAMS = RecognitionParams(**UNKNOWN_SCALE)


def with_extra(cat: Catalog) -> Catalog:
    prods = []
    for p in cat.products:
        extra = tuple(sorted((GROCERY / "templates_extra_train" / p.id).glob("*.jpg")))
        prods.append(dataclasses.replace(p, templates=p.templates + extra))
    return dataclasses.replace(cat, products=tuple(prods))


def photos(every: int) -> list[tuple[Path, str]]:
    files = sorted((GROCERY / "photos").glob("*/*.jpg"))[::every]
    return [(f, f.parent.name) for f in files]


def evaluate(name, rank_fn, items):
    per = defaultdict(lambda: [0, 0, 0])
    secs = []
    held = [0, 0]
    for i, (path, truth) in enumerate(items):
        img = cv2.imread(str(path))
        t = time.perf_counter()
        ranked = rank_fn(img)
        secs.append(time.perf_counter() - t)
        c = per[truth]
        c[0] += 1
        c[1] += bool(ranked) and ranked[0] == truth
        c[2] += truth in ranked[:5]
        if i % 4 != 1:  # not in the tuning quarter
            held[0] += 1
            held[1] += bool(ranked) and ranked[0] == truth
    n = sum(c[0] for c in per.values())
    top1 = sum(c[1] for c in per.values()) / n
    top5 = sum(c[2] for c in per.values()) / n
    print(f"{name}: top1 {top1:.3f} top5 {top5:.3f} median {statistics.median(secs):.3f} s/img", flush=True)
    return {
        "name": name,
        "top1": top1,
        "top5": top5,
        "held": held[1] / max(1, held[0]),
        "sec": statistics.median(secs),
        "per": dict(per),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--every", type=int, default=1, help="use every N-th photo (quick runs)")
    ap.add_argument("--no-write", action="store_true", help="print only, do not update RESULTS.md")
    ap.add_argument("--skip-nbnn", action="store_true", help="skip the (slow) per-class NBNN runs")
    args = ap.parse_args()
    items = photos(args.every)
    iconic = load_catalog(GROCERY)
    runs = []
    for cname, cat in (("iconic", iconic), ("iconic + extra", with_extra(iconic))):
        for method, backend in (("local_nbnn", "hnsw"), ("nbnn", "exact")):
            if method == "nbnn" and args.skip_nbnn:
                continue
            params = dataclasses.replace(PHOTO_PARAMS, method=method, backend=backend)
            lib = build_library(cat, params)

            def rank(img, lib=lib, params=params):
                return rank_classes(recognize_frame(img, lib, params), lib)

            runs.append(evaluate(f"{method} ({backend}), {cname}", rank, items))
        base = build_baseline(cat)
        runs.append(evaluate(f"sparse SIFT + RANSAC, {cname}", lambda img, base=base: rank_baseline(img, base), items))

    n = len(items)
    lines = [
        machine(),
        "",
        f"Real photos: `products/grocery_store/photos`, {n} photos of 31 classes (chance 3 %). Whole-image label =",
        "strongest detection. Reference: naive single-scale dense-SIFT Local NBNN summing distances ~49 %; sparse",
        "SIFT + ratio + RANSAC ~80 % on a sample.",
        "",
        f"Voting parameters (both catalogs): `{PHOTO_PARAMS.scales=}`, `{PHOTO_PARAMS.rotations_deg=}`, "
        f"K_w={PHOTO_PARAMS.descriptors_per_class}, sigma={PHOTO_PARAMS.sigma_px} px, colour_weight="
        f"{PHOTO_PARAMS.colour_weight}, patch {PHOTO_PARAMS.patch_px} px, step {PHOTO_PARAMS.grid_step_px} px, "
        f"k={PHOTO_PARAMS.k}, threshold {PHOTO_PARAMS.threshold}, sparse SIFT + RANSAC verification of the top "
        f"{PHOTO_PARAMS.verify_top} classes per detection (ratio {PHOTO_PARAMS.verify_ratio}); chosen on the 62 "
        "`templates_extra_train` photos with the iconic catalog, then "
        "checked on a tuning quarter of `photos/` (search below; the column without that quarter is untouched data).",
        "",
        "| method, catalog | top-1 | top-5 | top-1 without the tuning quarter | s / image (median) |",
        "|---|---|---|---|---|",
    ]
    lines += [
        f"| {r['name']} | {100 * r['top1']:.1f} % | {100 * r['top5']:.1f} % | {100 * r['held']:.1f} % "
        f"| {r['sec']:.3f} |"
        for r in runs
    ]
    heads = [r for r in runs if "iconic," in r["name"] + "," and "extra" not in r["name"]]
    lines += ["", "Per class, iconic templates only (top-1 / top-5, %):", ""]
    lines.append("| class | n | " + " | ".join(r["name"].split(",")[0] for r in heads) + " |")
    lines.append("|---|---|" + "---|" * len(heads))
    for cls in sorted(heads[0]["per"]):
        cells = []
        for r in heads:
            c = r["per"][cls]
            cells.append(f"{100 * c[1] / c[0]:.0f} / {100 * c[2] / c[0]:.0f}")
        lines.append(f"| {cls} | {heads[0]['per'][cls][0]} | " + " | ".join(cells) + " |")
    body = "\n".join(lines)
    print(body)
    if not args.no_write and args.every == 1:
        write_section("Product recognition", body + "\n\n" + PARAM_SEARCH)


PARAM_SEARCH = "\n".join(
    [
        "Parameter search (Local NBNN, hnsw, iconic catalog, evaluated on the 62 `templates_extra_train` photos only):",
        "",
        "| change from the previous row | top-1 | top-5 |",
        "|---|---|---|",
        "| single native scale, K_w=1000, sigma 8 px, grey SIFT | 29.0 % | 51.6 % |",
        "| scales (1, 1.4, 2) | 50.0 % | 74.2 % |",
        "| K_w=3000 | 56.5 % | 77.4 % |",
        "| sigma 16 px | 62.9 % | 79.0 % |",
        "| scales (1.2, 1.7, 2.4) | 48.4 % | 74.2 % |",
        "| rotations (-15, 0, 15) deg | 75.8 % | 90.3 % |",
        "| chroma features, weight 1.0 | 82.3 % | 93.5 % |",
        "| per-template share of K_w, crops normalized to 200 px high (needed for photo templates) | 74.2 % | 93.5 % |",
        "| RootSIFT (the defaults below) | 82.3 % | 96.8 % |",
        "| (alternatives: 5 rotations +-20 deg: 83.9 %; 4 scales (1, 1.4, 2, 2.8): 79.0 %) | | |",
        "| (alternatives before RootSIFT: colour weight 0.5 / 1.5: 77.4 %; sigma 24: 82.3 %; k=20: 82.3 %; "
        "4 scales x 5 rotations: 82.3 %; dist_weight 0.2: 80.6 %; patch 16 / 32 px at the K_w=3000 row: "
        "51.6 / 54.8 %) | | |",
        "",
        "Then on a tuning quarter of `photos/` (every 4th photo from the 2nd, 100 photos; the table above also "
        "reports the other 299 alone): the defaults 83.0 % / 96.0 %; 5 rotations +-20 deg 84.0 %; sigma 24 px "
        "82.0 %; extra views squashed to 0.7 width (turned packages) 81.0 %; K_w=6000 82.0 %. All within one or "
        "two photos of each other, so the simpler defaults were kept.",
        "",
        "Verification stage (later; Local NBNN, hnsw, iconic, on the 162 photos of `templates_extra_train` + the "
        "tuning quarter; before it 81.5 % top-1, right class in the top 3 for 91.4 %): each detection's top 3 "
        "classes re-weighted p (1 + homography inliers) with sparse SIFT in the box enlarged 25 % per side, ratio "
        "0.8: 84.0 %; top 5: 84.6 %; ratio 0.75: 84.6 %; plus threshold 40 -> 15 (a detection in more photos, so "
        "more get verified): 85.8 % (the preset); top 5 with threshold 15: 85.8 %; threshold 5: 84.6 %. Tried and "
        "not kept: a dense re-score of the top 3 (mean capped NN distance of the box descriptors to the class's "
        "descriptors at the same place in the template, radius 6-16 px): 76-83 %; fraction of a class's votes in "
        "its peak: 73 %; convex-hull template masks (white package areas described too): 82.1 %; extra template "
        "scales 0.6 / 0.85: 82.1 %.",
        "",
        "Extra candidates (later still; same 162 tuning photos, scored offline from one pass that stored each "
        "photo's detections and the inliers of every class in the strongest box; the preset then 85.8 %): the "
        "right class was outside the strongest detection's top 3 in 8 % of photos, so candidates were added from "
        "the box's sparse SIFT features (one exact search against all templates' keypoints, a keypoint votes for "
        "the class of its nearest template keypoint when that beats the nearest of any other class by ratio "
        "0.8; true class first for 73 %, in the top 3 for 87 %). Top 3 + 1 such class, weight (1 + n): 85.8 %; "
        "weight (1 + n)^1.5 or ^2: 87.0 % (^2 kept); + 2 classes ^2: 87.0 %; + 3: 87.7 % (1 kept: each extra "
        "class costs a homography per detection); ratio 0.9 + 1 class: 88.3 "
        "% (not kept: the same ratio as the verification keeps one setting); verifying the top 5 without extras "
        "^2: 86.4 %; the top 3 of every class by inliers (a full baseline pass per box, does not scale to large "
        "catalogs): 85.8 %.",
        "",
    ]
)


if __name__ == "__main__":
    main()
