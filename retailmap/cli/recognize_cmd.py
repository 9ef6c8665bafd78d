"""``retailmap recognize --catalog CATALOG IMAGE...``: soft product detections per image, as JSON."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from ..catalog import load_catalog
from ..errors import InputError
from ..inputs import MAX_IMAGE_PIXELS, check_image_pixels
from ..out_paths import check_output_file
from ..recognition import Detection, RecognitionParams, build_library, recognize
from ..render.detections import draw_detections
from .catalog_cmd import add_library_options, params_from_args, use_cache_option


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the ``recognize`` subcommand."""
    p = sub.add_parser(
        "recognize",
        help="find catalog products in images (soft detections with class probabilities)",
        description="Recognize catalog products in images with dense SIFT, Local NBNN and Gaussian voting. "
        'Prints (or writes with --json) per image {"image", "detections": [{"x", "y", "w", "h", "label", "name", '
        '"confidence", "unknown", "score", "probs": {product_id: p}}], "warnings"} with pixel boxes fitted to '
        "the product and clipped to the image; `confidence` (0-1) says how sure it is that a catalog product is "
        "there, `probs` (top 5) which one; weak detections (confidence < min_confidence) are dropped. A textured "
        "region no catalog product explains is `unknown` (label null); its crop is saved (--crops) so it can be "
        "added with `retailmap catalog add`. A list for several images. The template library is cached (see "
        "`retailmap catalog build`).",
    )
    p.add_argument("--catalog", required=True, help="catalog folder")
    p.add_argument("images", nargs="+", metavar="IMAGE", help="image files (png/jpg)")
    p.add_argument("--json", dest="json_out", help="write the JSON here instead of standard output")
    p.add_argument(
        "--image",
        dest="annotated",
        help="write the annotated image here (several input images: NAME_<index>.png beside it)",
    )
    p.add_argument(
        "--crops",
        help="folder for the crops of unknown products (default: unknown_crops/ beside --json, else none)",
    )
    add_library_options(p)
    p.set_defaults(func=run)


def detection_json(d: Detection, names: dict[str, str] | None = None) -> dict[str, Any]:
    """Return the JSON object of one detection (``name``: the product's catalog name)."""
    return {
        "x": round(d.x, 1),
        "y": round(d.y, 1),
        "w": round(d.w, 1),
        "h": round(d.h, 1),
        "label": d.label,
        "name": (names or {}).get(d.label, d.label) if d.label is not None else None,
        "confidence": round(d.confidence, 3),
        "unknown": d.unknown,
        "score": round(d.score, 4),
        "probs": {pid: round(p, 4) for pid, p in d.probs},
    }


def save_crops(img: np.ndarray, found: list[Detection], folder: Path, stem: str) -> list[str]:
    """Write the crop of every unknown detection as ``<stem>_unknown_<i>.png`` in ``folder``; return the paths."""
    out = []
    for i, d in enumerate(x for x in found if x.unknown):
        x0, y0 = int(d.x), int(d.y)
        crop = img[y0 : int(np.ceil(d.y + d.h)), x0 : int(np.ceil(d.x + d.w))]
        if crop.size == 0:
            continue
        folder.mkdir(parents=True, exist_ok=True)
        path = folder / f"{stem}_unknown_{i}.png"
        if not cv2.imwrite(str(path), crop):
            raise InputError(f"{path}: cannot write image")
        out.append(str(path))
    return out


def run(args: argparse.Namespace) -> int:
    """Recognize every image and write the JSON (and annotated images, crops of unknown products)."""
    use_cache_option(args)
    if args.json_out:
        check_output_file(args.json_out, option="--json")
    if args.annotated:
        check_output_file(args.annotated, option="--image")
    for name in args.images:  # before the library is built: a typo must not cost a build
        if not Path(name).is_file():
            raise InputError(f"{name}: image not found (or not a file)")
        check_image_pixels(name, MAX_IMAGE_PIXELS, what="image")
    catalog = load_catalog(args.catalog)
    params = params_from_args(args)
    lib = build_library(catalog, params, pixels_per_metre=args.pixels_per_metre, cache=not args.no_cache)
    names = {p.id: p.name for p in catalog.products}
    crops = (
        Path(args.crops) if args.crops else (Path(args.json_out).parent / "unknown_crops" if args.json_out else None)
    )
    results = []
    for i, name in enumerate(args.images):
        try:
            raw = cv2.imread(name, cv2.IMREAD_COLOR)
        except cv2.error:
            raw = None
        if raw is None:
            raise InputError(f"{name}: image not found or not readable")
        img = np.asarray(raw, np.uint8)
        found = recognize(img, lib)  # the library carries the settings it was built with
        doc: dict[str, Any] = {"image": name, "detections": [detection_json(d, names) for d in found]}
        warnings = image_warnings(img, found, lib.params or params)
        n_unknown = sum(d.unknown for d in found)
        if n_unknown and crops is not None:
            doc["unknown_crops"] = save_crops(img, found, crops, f"{Path(name).stem}_{i}")
        if n_unknown:
            warnings.append(
                f"{n_unknown} product(s) not in the catalog (unknown); add them with `retailmap catalog add`"
            )
        doc["warnings"] = warnings
        for w in warnings:
            print(f"{name}: {w}", file=sys.stderr)
        results.append(doc)
        if args.annotated:
            out = Path(args.annotated)
            if len(args.images) > 1:
                out = out.with_name(f"{out.stem}_{i}{out.suffix or '.png'}")
            if not cv2.imwrite(str(out), draw_detections(img, found, names=names)):
                raise InputError(f"{out}: cannot write image")
    doc_all: Any = results[0] if len(results) == 1 else results
    text = json.dumps(doc_all, indent=2)
    if args.json_out:
        Path(args.json_out).write_text(text + "\n", encoding="utf-8")
    else:
        sys.stdout.write(text + "\n")
    return 0


def image_warnings(img: np.ndarray, found: list[Detection], params: RecognitionParams) -> list[str]:
    """Say when a result is degraded: nothing found, or an image far from the sizes the settings cover."""
    out = []
    if not found:
        out.append(f"no product found (confidence >= {params.min_confidence:.2f})")
    if min(img.shape[:2]) < 120:
        out.append(f"image is small ({img.shape[1]} x {img.shape[0]} px): products under ~50 px are not found")
    return out
