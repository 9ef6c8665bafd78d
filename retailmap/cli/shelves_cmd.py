"""``retailmap shelves MAP.yaml --out shelves.geojson``: extract the shelves and shelf sides of a store map."""

from __future__ import annotations

import argparse
from collections import Counter

from ..config import params_from_config
from ..maps import load_map
from ..out_paths import check_output_file
from ..render import render_shelves, save_image
from ..shelves.extract import extract_shelves
from ..shelves.geojson import write_geojson
from ..shelves.params import ShelfParams
from ..shelves.sides import shelf_sides
from .args import positive_float


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the ``shelves`` subcommand."""
    p = sub.add_parser(
        "shelves",
        help="extract shelf polygons and the directed shelf sides from a store map",
        description=(
            "Find the shelves of a ROS map_server map (drawn plan or SLAM map), separate walls and perimeter "
            "shelving, classify every blob as shelf, wall_shelf or fixture (with the reason), and make the directed "
            "sides the robot drives to film each free shelf face. Writes the shelf layer (polygons with kind and "
            "reason, and the sides) as GeoJSON in map metres, for review and editing in QGIS or geojson.io and for "
            "`retailmap plan --shelves`, and optionally an overlay image."
        ),
    )
    p.add_argument("map", help="map_server YAML file")
    p.add_argument("--out", required=True, help="GeoJSON file to write (shelves and sides)")
    p.add_argument("--image", help="overlay PNG to write")
    p.add_argument("--offset", type=positive_float, help="distance between shelf face and driving line, metres (0.61)")
    p.add_argument("--camera-side", choices=["right", "left"], help="side the camera looks to (right)")
    p.add_argument("--config", help="TOML file; its [shelves] table sets any ShelfParams field")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Extract, write, print a short summary."""
    check_output_file(args.out)
    if args.image:
        check_output_file(args.image, option="--image")
    params = params_from_config(
        ShelfParams, args.config, "shelves", {"offset_m": args.offset, "camera_side": args.camera_side}
    )
    grid = load_map(args.map)
    ex = extract_shelves(grid, params)
    res = shelf_sides(ex.shelves, grid, params)
    write_geojson(args.out, ex.layer, res.sides, name=grid.name)
    if args.image:
        save_image(render_shelves(grid, ex.shelves, res.sides, fixtures=ex.fixtures), args.image)
    n_wall = sum(s.against_wall for s in ex.shelves)
    why = Counter(d.reason.split(":")[0] for d in ex.dropped)
    actions = Counter(i.action for i in res.issues)
    fixtures = Counter(f.reason.split(":")[0] for f in ex.fixtures)
    fixture_kinds = ", ".join(f"{n} {k}" for k, n in sorted(fixtures.items())) or "none"
    walls = f"walls {ex.wall_thickness_m:.2f} m thick" if ex.wall_thickness_m > 0 else "no outer wall"
    print(
        f"{grid.name}: {len(ex.shelves)} shelves ({n_wall} against walls; {walls}), "
        f"{len(ex.fixtures)} fixtures not filmed ({fixture_kinds}), "
        f"{len(res.sides)} sides; "
        f"dropped {len(ex.dropped)} blobs ({', '.join(f'{n} {k}' for k, n in sorted(why.items())) or 'none'}); "
        f"sides {', '.join(f'{n} {k}' for k, n in sorted(actions.items())) or 'all kept whole'}"
    )
    print(f"wrote {args.out}" + (f" and {args.image}" if args.image else ""))
    return 0
