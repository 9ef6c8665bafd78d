"""Recognition on shelf photos of unknown scale: products 60-470 px, facings, products outside the catalog.

Seeded shelf scenes (``retailmap.recognition.scenes``) composite the Grocery Store iconic images on shelves
with photo effects. Products are split in halves (``split_products``): the tuning half's scenes (seeds 0-99)
were the only ones looked at while choosing settings; this script reports the held-out half's scenes (seeds
1000+, other products) with the shipped defaults for photos (``PHOTO_PRESET``), the same without the enlarged
pyramid level for shelves of small products, the previous photo preset and the sparse SIFT + RANSAC baseline side
by side, then times a 30-product catalog.

    python benchmarks/bench_recognition_shelves.py [--scenes N] [--no-write] [--no-old]
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import statistics
import sys
import time
from pathlib import Path

import cv2

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from _results import SHARED, machine, write_section

from retailmap.catalog import load_catalog
from retailmap.recognition import RecognitionParams, build_library, recognize_frame
from retailmap.recognition.baseline import build_baseline, recognize_baseline
from retailmap.recognition.photo_preset import PHOTO_PRESET
from retailmap.recognition.scene_score import BANDS_PX, OpenSetScore
from retailmap.recognition.scenes import shelf_scene, split_products
from retailmap.render.detections import draw_detections

GROCERY = SHARED / "products" / "grocery_store"
IMAGES = Path(__file__).resolve().parent / "images"
GOAL_S = 2.0
"""Time per 640 x 480 photo with a 30-product catalog (issue 10), CPU seconds."""
SIZES = {"wide": (480, 640), "medium": (480, 640), "close": (600, 800)}
# The photo preset before issue 10 (single image scale, template heights 240-480 px, absolute threshold).
OLD = {
    "frame_step_px": 5,
    "scales": (1.2, 1.7, 2.4),
    "rotations_deg": (-15.0, 0.0, 15.0),
    "descriptors_per_class": 3000,
    "threshold": 15.0,
    "verify_top": 3,
    "verify_extra": 1,
    "verify_power": 2.0,
}


# The defaults before the enlarged pyramid level for shelves of small products (this session's change).
PREVIOUS_PYRAMID = tuple(f for f in PHOTO_PRESET["pyramid"] if f <= 1.0)
WITHOUT_ENLARGED = RecognitionParams(**{**PHOTO_PRESET, "pyramid": PREVIOUS_PYRAMID})


def scenes(faces, split, n):
    out = []
    for kind in SIZES:
        for s in range(n):
            out.append(shelf_scene(faces, split.held_catalog, split.held_others, kind, 1000 + s, size=SIZES[kind]))
    return out


def run(name, fn, items):
    per = {k: OpenSetScore() for k in SIZES}
    total = OpenSetScore()
    unseen = OpenSetScore()
    secs, walls = [], []
    for sc in items:
        t, w = time.process_time(), time.perf_counter()
        found = fn(sc.image)
        secs.append(time.process_time() - t)
        walls.append(time.perf_counter() - w)
        per[sc.kind].add(found, sc.boxes)
        total.add(found, sc.boxes)
        if sc.seed >= 1000 + LOOKED_AT:
            unseen.add(found, sc.boxes)
    print(
        f"{name}: P {total.precision:.3f} R {total.recall:.3f} median {statistics.median(secs):.2f} CPU s", flush=True
    )
    return {"name": name, "per": per, "total": total, "unseen": unseen, "secs": secs, "walls": walls}


def pct(x):
    return f"{100 * x:.1f} %"


LOOKED_AT = 3
"""Held-out seeds 1000-1002 of each kind were in the previous run, whose 3 out-of-catalog failures were looked
at (their crops) before ``unknown_colour_coarse`` was chosen on the tuning scenes; the seeds after are unseen."""


def wilson(k, n, z=1.96):
    """95 % Wilson score interval of a rate k / n."""
    if n == 0:
        return 0.0, 1.0
    p = k / n
    c = (p + z * z / (2 * n)) / (1 + z * z / n)
    h = z * ((p * (1 - p) / n + z * z / (4 * n * n)) ** 0.5) / (1 + z * z / n)
    return max(0.0, c - h), min(1.0, c + h)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--scenes", type=int, default=12, help="held-out scenes per kind")
    ap.add_argument("--no-write", action="store_true")
    ap.add_argument("--no-old", action="store_true", help="skip the previous photo preset")
    ap.add_argument("--no-30", action="store_true", help="time the evaluation catalog instead of a 30-product one")
    args = ap.parse_args()
    full = load_catalog(GROCERY)
    faces = {p.id: cv2.imread(str(p.templates[0])) for p in full.products}
    split = split_products(faces)
    cat = dataclasses.replace(full, products=tuple(p for p in full.products if p.id in split.catalog))
    items = scenes(faces, split, args.scenes)
    warm = shelf_scene(faces, split.held_catalog, split.held_others, "medium", 999)
    runs = []
    configs = [("defaults (PHOTO_PRESET)", RecognitionParams(**PHOTO_PRESET))]
    if not args.no_old:  # the same library: only the per-photo pyramid differs
        configs.append((f"defaults without the enlarged level (pyramid {PREVIOUS_PYRAMID})", WITHOUT_ENLARGED))
    if not args.no_old:
        configs.append(("previous photo preset", RecognitionParams(**OLD)))
    names = {p.id: p.name.replace("-", " ") for p in cat.products}
    for name, params in configs:
        lib = build_library(cat, params)
        recognize_frame(warm.image, lib)  # index load / build outside the timing
        if name.startswith("defaults"):
            for kind in ("wide", "close"):  # one annotated held-out example per kind, to look at
                sc = next(x for x in items if x.kind == kind)
                img = draw_detections(sc.image, recognize_frame(sc.image, lib).detections, names=names)
                cv2.imwrite(str(IMAGES / f"shelf_scene_{kind}.png"), img)

        timings = []

        def fn(img, lib=lib, timings=timings, params=params):
            r = recognize_frame(img, lib, params)
            timings.append(r.timings)
            return r.detections

        runs.append({**run(name, fn, items), "timings": timings})
    base = build_baseline(cat)
    runs.append(run("sparse SIFT + RANSAC baseline", lambda img: recognize_baseline(img, base), items))

    # Time with a 30-product catalog (all but one product) on the wide and medium 640 x 480 scenes.
    cat30 = cat if args.no_30 else dataclasses.replace(full, products=full.products[:30])
    t30, w30, stages, kinds30 = [], [], [], []
    if args.no_30:  # the defaults' run above already timed these photos
        t30 = [t for t, it in zip(runs[0]["secs"], items, strict=True) if it.kind != "close"]
        kinds30 = [it.kind for it in items if it.kind != "close"]
        w30 = [t for t, it in zip(runs[0]["walls"], items, strict=True) if it.kind != "close"]
        stages = [t for t, it in zip(runs[0]["timings"], items, strict=True) if it.kind != "close"]
    else:
        lib30 = build_library(cat30, RecognitionParams(**PHOTO_PRESET))
        recognize_frame(warm.image, lib30)
        for sc in items:
            if sc.kind == "close":
                continue
            t, w = time.process_time(), time.perf_counter()
            r = recognize_frame(sc.image, lib30)
            t30.append(time.process_time() - t)
            w30.append(time.perf_counter() - w)
            stages.append(r.timings)
            kinds30.append(sc.kind)
    load = os.getloadavg()

    lines = [
        machine(),
        "",
        f"Held-out shelf scenes: {len(items)} photos ({args.scenes} per kind, seeds 1000-{999 + args.scenes}), "
        f"products {', '.join(split.held_catalog)} in the catalog and {', '.join(split.held_others)} outside it; the "
        f"catalog has {len(cat.products)} products (the tuning half's too). Wide: 640 x 480, 3 shelves of "
        "60-110 px products (~40 boxes); medium: 640 x 480, 120-240 px; close: 800 x 600, 390-470 px. Every "
        "facing is tilted, turned, recoloured and lit differently from its template; the photo gets perspective, "
        "uneven light, blur, noise and JPEG. A detection is right when its centre is on a fully visible catalog "
        "product of its label; labelled detections on products outside the catalog are wrong.",
        "",
        "| settings | scenes | precision | recall | label accuracy | outside catalog labelled | catalog called "
        "unknown | CPU s / photo (median, max) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in runs:
        for kind, sc in [*r["per"].items(), ("all", r["total"])]:
            loc = sum(b.located for b in sc.bands)
            acc = sum(b.labelled_right for b in sc.bands) / loc if loc else 1.0
            sec = r["secs"] if kind == "all" else [s for s, it in zip(r["secs"], items, strict=True) if it.kind == kind]
            lines.append(
                f"| {r['name']} | {kind} | {sc.precision:.3f} | {sc.recall:.3f} | {pct(acc)} | "
                f"{sc.others_labelled} / {sc.others} ({pct(sc.others_labelled_rate)}) | "
                f"{pct(sc.called_unknown_rate)} | {statistics.median(sec):.2f}, {max(sec):.2f} |"
            )
    d0 = runs[0]
    lines += ["", "Open set with the defaults, 95 % Wilson intervals (a rate of a few in 50 is mostly noise):", ""]
    for label, sc in (
        ("all held-out scenes", d0["total"]),
        (f"seeds {1000 + LOOKED_AT}+ only (never looked at)", d0["unseen"]),
    ):
        n_cat = sum(b.products for b in sc.bands)
        k_unk = sum(b.called_unknown for b in sc.bands)
        lo, hi = wilson(sc.others_labelled, sc.others)
        ulo, uhi = wilson(k_unk, n_cat)
        lines.append(
            f"- {label}: outside catalog labelled {sc.others_labelled} / {sc.others} ({pct(sc.others_labelled_rate)}, "
            f"{pct(lo)}-{pct(hi)}; goal < 5 %: {'met' if sc.others_labelled_rate < 0.05 else 'NOT met'}), catalog "
            f"called unknown {k_unk} / {n_cat} ({pct(sc.called_unknown_rate)}, {pct(ulo)}-{pct(uhi)}; goal < 5 %: "
            f"{'met' if sc.called_unknown_rate < 0.05 else 'NOT met'})"
        )
    lines += ["", "Per product height band, all held-out scenes (found / products, label accuracy of located):", ""]
    lines.append("| settings | " + " | ".join(f"{int(lo)}-{int(hi)} px" for lo, hi in BANDS_PX) + " |")
    lines.append("|---|" + "---|" * len(BANDS_PX))
    for r in runs:
        cells = []
        for b in r["total"].bands:
            acc = b.labelled_right / b.located if b.located else 1.0
            cells.append(f"{b.found} / {b.products} ({pct(b.found / b.products if b.products else 1)}), acc {pct(acc)}")
        lines.append(f"| {r['name']} | " + " | ".join(cells) + " |")
    med = statistics.median(t30)
    wide30 = [t for t, k in zip(t30, kinds30, strict=True) if k == "wide"]
    med30 = [t for t, k in zip(t30, kinds30, strict=True) if k == "medium"]
    st = {k: statistics.median(getattr(s, k) for s in stages) for k in ("sift", "search", "voting", "verify")}
    share = {k: v / max(sum(st.values()), 1e-9) for k, v in st.items()}
    verdict = "met" if med <= GOAL_S else "NOT met"
    lines += [
        "",
        f"Time with a {len(cat30.products)}-product catalog, {len(t30)} photos of 640 x 480 (wide + medium), "
        f"defaults, one process: CPU time (all threads, `time.process_time`) median {med:.2f} s, max "
        f"{max(t30):.2f} s: goal <= {GOAL_S:g} s median {verdict}; wide shots alone (the enlarged level) median "
        f"{statistics.median(wide30):.2f} s, max {max(wide30):.2f} s, medium shots median "
        f"{statistics.median(med30):.2f} s. Share of the stages (wall clock): dense SIFT "
        f"{pct(share['sift'])}, search {pct(share['search'])}, voting {pct(share['voting'])}, verification "
        f"{pct(share['verify'])}. Wall clock median {statistics.median(w30):.2f} s at load average "
        f"{load[0]:.1f} / {load[1]:.1f} on {os.cpu_count()} CPUs (shared machine, run niced: wall time there "
        "measures the load, the CPU time the work).",
    ]
    lines += ["", "Annotated held-out examples: `benchmarks/images/shelf_scene_wide.png`, `shelf_scene_close.png`."]
    body = "\n".join(lines)
    print(body)
    if not args.no_write:
        write_section("Recognition on shelf scenes (unknown scale, open set)", body)


if __name__ == "__main__":
    main()
