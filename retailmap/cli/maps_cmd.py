"""``retailmap map-info MAP.yaml``: what a map holds, to check a map before planning on it."""

from __future__ import annotations

import argparse
import json

from ..maps import load_map


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the ``map-info`` subcommand."""
    p = sub.add_parser(
        "map-info",
        help="summarize a ROS map_server map (size, resolution, free/occupied/unknown share)",
        description="Load a ROS map_server YAML + image exactly as map_server does and print a JSON summary.",
    )
    p.add_argument("map", help="map_server YAML file")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Print the summary of one map."""
    grid = load_map(args.map)
    n = grid.data.size
    o = grid.frame.origin
    summary = {
        "map": str(args.map),
        "width_cells": grid.frame.width,
        "height_cells": grid.frame.height,
        "resolution_m": grid.resolution,
        "origin": [o.x, o.y, o.yaw],
        "size_m": [grid.frame.width * grid.resolution, grid.frame.height * grid.resolution],
        "free_pct": round(100.0 * float(grid.free.sum()) / n, 2),
        "occupied_pct": round(100.0 * float(grid.occupied.sum()) / n, 2),
        "unknown_pct": round(100.0 * float(grid.unknown.sum()) / n, 2),
    }
    print(json.dumps(summary, indent=2))
    return 0
