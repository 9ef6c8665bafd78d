"""Product recognition accuracy on real photos (Grocery Store Dataset, 31 packaged classes).

Whole-image classification (``rank_classes``): the label of the strongest detection (when nothing passes the
threshold, the classes with most vote weight over the image, verified on the whole image); top-5 from the
strongest detection's probabilities, then the class heat maxima.
Runs the voting recognizer (Local NBNN, NBNN) with the iconic templates alone and with the two extra
training photos per class added as templates, and the sparse SIFT + RANSAC baseline, in one run.

    python benchmarks/bench_recognition.py [--every N] [--no-write]
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import statistics
import sys
import time
from collections import defaultdict
from pathlib import Path

import cv2

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from _results import SHARED, machine, read_section, refreshed, table, without_findings, write_section

from retailmap.catalog import Catalog, load_catalog
from retailmap.recognition import RecognitionParams, build_library, rank_classes, recognize_frame
from retailmap.recognition.baseline import build_baseline, rank_baseline
from retailmap.recognition.photo_preset import PHOTO_PRESET

GROCERY = SHARED / "products" / "grocery_store"

# The shipped settings for photos of unknown scale and pose (recognition.params.PHOTO_PRESET, as `recognize`
# without --pixels-per-metre uses them).
PHOTO_PRESET_PARAMS = RecognitionParams(**PHOTO_PRESET)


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


TITLE = "Product recognition"
TARGET_TOP1 = 85.0
"""Top-1 target on the real photos with iconic templates (docs/design.md section 12)."""


def _pct(cell: str) -> float:
    return float(cell.rstrip(" %"))


def findings(body: str) -> str:
    """Findings computed from the section's tables: the top-1 target, voting against the baseline, templates."""
    rows = {r[0]: r for r in table(body, "| method, catalog |")}
    iconic = {k: v for k, v in rows.items() if k.endswith(", iconic")}
    voting = {k: v for k, v in iconic.items() if not k.startswith("sparse")}
    lines = [f"Findings (computed by the script from the tables above; target top-1 >= {TARGET_TOP1:g} %):", ""]
    for name, r in voting.items():
        top1, held = _pct(r[1]), _pct(r[3])
        worst = min(top1, held)
        verdict = "met" if worst >= TARGET_TOP1 else "NOT met"
        lines.append(
            f"- {name}: top-1 {top1:.1f} % ({held:.1f} % without the tuning quarter), top-5 {_pct(r[2]):.1f} %; "
            f"target {verdict} on both"
            if verdict == "met"
            else f"- {name}: top-1 {top1:.1f} % ({held:.1f} % without the tuning quarter), top-5 "
            f"{_pct(r[2]):.1f} %; target NOT met (worst {worst:.1f} %)"
        )
    base = next((v for k, v in iconic.items() if k.startswith("sparse")), None)
    if base is not None and voting:
        best_name, best = max(voting.items(), key=lambda kv: _pct(kv[1][1]))
        lines.append(
            f"- best voting rule ({best_name}) against the sparse SIFT + RANSAC baseline: "
            f"{_pct(best[1]) - _pct(base[1]):+.1f} points top-1"
        )
    for name, r in iconic.items():
        extra = rows.get(name.replace(", iconic", ", iconic + extra"))
        if extra is not None:
            lines.append(f"- {name.split(',')[0]} with the extra training photos as templates: "
                         f"{_pct(extra[1]) - _pct(r[1]):+.1f} points top-1")  # fmt: skip
    per = table(body, "| class | n |")
    if per:
        first = [(float(r[2].split("/")[0]), r[0]) for r in per]
        weakest = ", ".join(f"{c} {v:.0f} %" for v, c in sorted(first)[:3])
        lines.append(f"- weakest classes (first voting rule, top-1): {weakest}")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--every", type=int, default=1, help="use every N-th photo (quick runs)")
    ap.add_argument("--no-write", action="store_true", help="print only, do not update RESULTS.md")
    ap.add_argument("--skip-nbnn", action="store_true", help="skip the (slow) per-class NBNN runs")
    ap.add_argument(
        "--iconic-only", action="store_true", help="skip the catalog with the extra training photos (a loaded machine)"
    )
    ap.add_argument("--findings-only", action="store_true", help="recompute the findings of the table in RESULTS.md")
    args = ap.parse_args()
    if args.findings_only:
        measured = without_findings(read_section(TITLE))
        measured = measured.split("\nParameter search (", 1)[0].rstrip()  # one-off notes: docs/tuning_notes.md
        # what this script no longer writes: one-off reference figures and the pointer to the search (both moved)
        measured = measured.replace(
            " Reference: naive single-scale dense-SIFT Local NBNN summing distances ~49 %; sparse\n"
            "SIFT + ratio + RANSAC ~80 % on a sample.",
            "",
        ).replace("(search below;", "(the search: docs/tuning_notes.md;")
        body = f"{measured}\n\n{findings(measured)}\n{refreshed()}"
        print(body)
        if not args.no_write:
            write_section(TITLE, body)
        return
    items = photos(args.every)
    iconic = load_catalog(GROCERY)
    runs = []
    catalogs = [("iconic", iconic)] + ([] if args.iconic_only else [("iconic + extra", with_extra(iconic))])
    for cname, cat in catalogs:
        for method, backend in (("local_nbnn", "hnsw"), ("nbnn", "exact")):
            if method == "nbnn" and args.skip_nbnn:
                continue
            params = dataclasses.replace(PHOTO_PRESET_PARAMS, method=method, backend=backend)
            lib = build_library(cat, params)

            def rank(img, lib=lib, params=params):
                return rank_classes(recognize_frame(img, lib, params), lib, img, params)

            runs.append(evaluate(f"{method} ({backend}), {cname}", rank, items))
        base = build_baseline(cat)
        runs.append(evaluate(f"sparse SIFT + RANSAC, {cname}", lambda img, base=base: rank_baseline(img, base), items))

    n = len(items)
    p = PHOTO_PRESET_PARAMS
    lines = [
        machine(),
        "",
        f"Real photos: `products/grocery_store/photos`, {n} photos of 31 classes (chance 3 %). Whole-image label =",
        "strongest detection; without one, the classes with most vote weight over the image verified on the whole",
        "image (`rank_classes`: the photo shows one product).",
        "",
        f"Voting parameters (both catalogs, `PHOTO_PRESET`): scales={p.scales}, rotations_deg={p.rotations_deg}, "
        f"K_w={p.descriptors_per_class}, sigma={p.sigma_px} px, colour_weight={p.colour_weight}, patch "
        f"{p.patch_px} px, step {p.grid_step_px} px, k={p.k}, threshold {p.threshold}, sparse SIFT + RANSAC "
        f"verification of the top {p.verify_top} classes per detection (ratio {p.verify_ratio}); chosen on the 62 "
        "`templates_extra_train` photos with the iconic catalog, then "
        "checked on a tuning quarter of `photos/` (the search: docs/tuning_notes.md; the column without that "
        "quarter is untouched data).",
    ]
    skipped = []
    if args.skip_nbnn:
        skipped.append("the per-class NBNN rule (`--skip-nbnn`)")
    if args.iconic_only:
        skipped.append("the catalog with the extra training photos as templates (`--iconic-only`)")
    if skipped:
        lines += ["", f"Not run this time (machine shared, load {os.getloadavg()[0]:.0f}): {' and '.join(skipped)}."]
    lines += [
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
        write_section(TITLE, body + "\n\n" + findings(body))


if __name__ == "__main__":
    main()
