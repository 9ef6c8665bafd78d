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
from ..recognition import Detection, build_library, recognize
from ..render.detections import draw_detections
from .catalog_cmd import add_library_options, params_from_args, use_cache_option


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the ``recognize`` subcommand."""
    p = sub.add_parser(
        "recognize",
        help="find catalog products in images (soft detections with class probabilities)",
        description="Recognize catalog products in images with dense SIFT, Local NBNN and Gaussian voting. "
        'Prints (or writes with --json) per image {"image", "detections": [{"x", "y", "w", "h", "label", '
        '"score", "probs": {product_id: p}}]} with pixel boxes and the top-5 probabilities; a list for several '
        "images. The template library is cached (see `retailmap catalog build`).",
    )
    p.add_argument("--catalog", required=True, help="catalog folder")
    p.add_argument("images", nargs="+", metavar="IMAGE", help="image files (png/jpg)")
    p.add_argument("--json", dest="json_out", help="write the JSON here instead of standard output")
    p.add_argument(
        "--image",
        dest="annotated",
        help="write the annotated image here (several input images: NAME_<index>.png beside it)",
    )
    add_library_options(p)
    p.set_defaults(func=run)


def detection_json(d: Detection) -> dict[str, Any]:
    """Return the JSON object of one detection."""
    return {
        "x": round(d.x, 1),
        "y": round(d.y, 1),
        "w": round(d.w, 1),
        "h": round(d.h, 1),
        "label": d.label,
        "score": round(d.score, 4),
        "probs": {pid: round(p, 4) for pid, p in d.probs},
    }


def run(args: argparse.Namespace) -> int:
    """Recognize every image and write the JSON (and annotated images)."""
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
    results = []
    for i, name in enumerate(args.images):
        try:
            raw = cv2.imread(name, cv2.IMREAD_COLOR)
        except cv2.error:
            raw = None
        if raw is None:
            raise InputError(f"{name}: image not found or not readable")
        img = np.asarray(raw, np.uint8)
        found = recognize(img, lib, params)
        results.append({"image": name, "detections": [detection_json(d) for d in found]})
        if args.annotated:
            out = Path(args.annotated)
            if len(args.images) > 1:
                out = out.with_name(f"{out.stem}_{i}{out.suffix or '.png'}")
            if not cv2.imwrite(str(out), draw_detections(img, found)):
                raise InputError(f"{out}: cannot write image")
    doc: Any = results[0] if len(results) == 1 else results
    text = json.dumps(doc, indent=2)
    if args.json_out:
        Path(args.json_out).write_text(text + "\n", encoding="utf-8")
    else:
        sys.stdout.write(text + "\n")
    return 0
