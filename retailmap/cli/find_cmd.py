"""``retailmap find QUERY --db DB --store NAME [--json OUT]``: where a product is and the drive to it."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ..memory.db import connect
from ..memory.find import FindResult, find_product
from ..out_paths import check_output_file
from ..render import save_image
from ..render.canvas import Canvas, Image, choose_scale

SPOT_BGR = (0, 0, 230)
DRIVE_BGR = (200, 120, 0)


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the ``find`` subcommand."""
    p = sub.add_parser(
        "find",
        help="where is a product: fuzzy search by name, brand or id; its places and the drive to it",
        description=(
            "Search store NAME's catalog for QUERY (case, typos and partial words are fine) and answer with the "
            "confirmed places of the best matches: side, interval, shelf level, map position, when last seen "
            "and how sure, plus the drive from the dock to the surest place (the route planner's free-space "
            "path) and a small picture with the spot marked."
        ),
    )
    p.add_argument("query", help="product name, brand or id (words may be partial)")
    p.add_argument("--db", required=True, type=Path, help="store database file")
    p.add_argument("--store", required=True, help="store name")
    p.add_argument("--json", type=Path, help="also write the answer as JSON here")
    p.add_argument("--image", type=Path, help="picture of the spot and the drive (default: find.png beside --json)")
    p.add_argument("--dock", type=float, nargs=2, metavar=("X", "Y"), help="where the drive starts (map metres)")
    p.set_defaults(func=run)


def answer_dict(res: FindResult) -> dict[str, Any]:
    """The JSON answer."""
    return {
        "query": res.query,
        "matches": [{"product_id": m.product_id, "name": m.name, "brand": m.brand, "score": m.score}
                    for m in res.matches],
        "places": [
            {"product_id": p.product_id, "side_id": p.side_id, "level": p.level, "start_m": round(p.start_m, 4),
             "end_m": round(p.end_m, 4), "position": [round(v, 4) for v in p.position],
             "confidence": p.confidence, "max_confidence": p.max_confidence,
             "probability": round(p.probability, 3), "last_seen_run": p.last_seen_run,
             "last_seen_at": p.last_seen_at}
            for p in res.places
        ],
        "dock": [round(v, 3) for v in res.dock],
        "drive_m": res.drive_m,
        "drive": None if res.drive is None else np.round(res.drive, 3).tolist(),
    }  # fmt: skip


def render_find(res: FindResult) -> Image:
    """A small map with the drive from the dock and every place of the best match marked."""
    canvas = Canvas(res.grid, choose_scale(res.grid, 700))
    if res.drive is not None:
        canvas.polyline(res.drive, DRIVE_BGR, thickness=3)
    canvas.polygon(np.array(res.dock) + np.array([[-0.15, -0.15], [0.15, -0.15], [0.15, 0.15], [-0.15, 0.15]]),
                   (0, 0, 0), fill_alpha=1.0, thickness=1)  # fmt: skip
    best = res.places[0].product_id if res.places else None
    for p in res.places:
        if p.product_id != best:
            continue
        c = np.array(p.position)
        canvas.polygon(c + np.array([[-0.12, -0.12], [0.12, -0.12], [0.12, 0.12], [-0.12, 0.12]]), SPOT_BGR,
                       fill_alpha=1.0, thickness=2)  # fmt: skip
    if res.places:
        name = next((m.name for m in res.matches if m.product_id == best), best or "")
        canvas.label(np.array(res.places[0].position) + np.array([0.0, 0.45]), name, SPOT_BGR, scale=0.8)
    canvas.legend([("the product", SPOT_BGR), ("drive from the dock", DRIVE_BGR), ("dock", (0, 0, 0))],
                  corner="outside")  # fmt: skip
    drive = "" if res.drive_m is None else f", {res.drive_m:.1f} m from the dock"
    canvas.title(f"'{res.query}'{drive}")
    return canvas.image


def run(args: argparse.Namespace) -> int:
    """Search, print the answer, write JSON and picture."""
    if not args.db.exists():
        raise InputError(f"{args.db}: database not found")
    for out, opt in ((args.json, "--json"), (args.image, "--image")):
        if out is not None:
            check_output_file(out, option=opt)
    with connect(args.db) as conn:
        res = find_product(conn, args.store, args.query, dock=None if args.dock is None else tuple(args.dock))
    if not res.matches:
        print(f"no product matches '{args.query}'")
        return 1
    names = {m.product_id: m for m in res.matches}
    for m in res.matches:
        print(f"{m.product_id}  {m.name} ({m.brand})  match {m.score:.2f}")
    if not res.places:
        print("not seen in any recorded run")
    for p in res.places[:10]:
        print(
            f"  {names[p.product_id].name}: side {p.side_id}, level {p.level}, {p.start_m:.2f}-{p.end_m:.2f} m, "
            f"at ({p.position[0]:.2f}, {p.position[1]:.2f}); last seen run {p.last_seen_run} ({p.last_seen_at}); "
            f"sure {p.confidence}/{p.max_confidence}, p = {p.probability:.2f}"
        )
    if res.drive_m is not None:
        print(f"drive from the dock ({res.dock[0]:.2f}, {res.dock[1]:.2f}): {res.drive_m:.1f} m")
    image = args.image or (args.json.with_name("find.png") if args.json else None)
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(answer_dict(res), indent=1) + "\n", encoding="utf-8")
    if image is not None and res.places:
        save_image(render_find(res), image)
        print(f"picture: {image}")
    return 0
