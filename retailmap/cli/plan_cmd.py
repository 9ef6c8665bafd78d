"""``retailmap plan MAP.yaml --out route.json``: the shortest route that films every shelf side."""

from __future__ import annotations

import argparse
import sys

from ..config import params_from_config
from ..geometry import Pose2D
from ..maps import load_map
from ..out_paths import check_output_file
from ..render import save_image
from ..render.route import render_route
from ..routing.costs import PathParams
from ..routing.plan import PlanParams, plan_route
from ..routing.route import write_route
from ..routing.solvers.base import SolverKind, SolverParams
from ..shelves.layer import read_layer
from ..shelves.params import ShelfParams
from . import budget
from .args import finite_float, non_negative_int, positive_float


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the ``plan`` subcommand."""
    p = sub.add_parser(
        "plan",
        help="plan the shortest route passing every shelf side with the camera facing it",
        description=(
            "Extract the shelves of a map_server map (or read an edited shelf layer with --shelves), connect "
            "their sides by free-space driving distances on "
            "the map inflated by the robot radius, and solve the directed rural postman problem exactly "
            "(DRPP -> ATSP -> STSP). Writes route.json, <stem>_waypoints.yaml beside it (a waypoint list for a "
            "nav2 / route-manager waypoint follower) and optionally a route image."
        ),
    )
    p.add_argument("map", help="map_server YAML file")
    p.add_argument("--out", required=True, help="route JSON to write")
    p.add_argument(
        "--shelves",
        metavar="GEOJSON",
        help="plan on this shelf layer (as written by `retailmap shelves`, possibly edited) instead of extracting one",
    )
    p.add_argument("--image", help="route PNG to write")
    p.add_argument(
        "--solver",
        choices=[k.value for k in SolverKind],
        default=SolverKind.AUTO.value,
        help="auto (exact on the whole time limit; unproven, its best tour and bound as lkh), exact, lkh, greedy "
        "(default: auto)",
    )
    p.add_argument(
        "--start",
        nargs=3,
        type=finite_float,
        metavar=("X", "Y", "YAW"),
        help="start / dock pose in map metres and radians (default: drivable cell nearest the map origin)",
    )
    p.add_argument(
        "--offset", type=positive_float, help="distance from shelf face to driving line, metres (default 0.61)"
    )
    p.add_argument("--camera-side", choices=["right", "left"], help="side the camera looks to (default right)")
    p.add_argument(
        "--time-limit",
        type=positive_float,
        metavar="S",
        help="time limit of the whole plan in seconds, extraction and distances included; the solver gets the "
        "rest (default 60)",
    )
    p.add_argument("--seed", type=non_negative_int, default=0, help="seed of the LKH heuristic (default 0)")
    p.add_argument("--config", metavar="TOML", help="TOML file with tables [shelves], [paths], [routing], [plan]")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Plan, write the files, print a summary and any dropped sides."""
    check_output_file(args.out)
    if args.image:
        check_output_file(args.image, option="--image")
    shelf_params = params_from_config(
        ShelfParams, args.config, "shelves", {"offset_m": args.offset, "camera_side": args.camera_side}
    )
    solver_params = params_from_config(SolverParams, args.config, "routing", {"time_limit_s": args.time_limit})
    grid = load_map(args.map)
    layer = read_layer(args.shelves, grid, shelf_params) if args.shelves else None
    if layer is not None:
        n_fix = sum(s.kind == "fixture" for s in layer)
        print(f"shelf layer {args.shelves}: {len(layer) - n_fix} shelves, {n_fix} fixtures (not filmed)")
    start = Pose2D(*args.start) if args.start else None
    result = plan_route(
        grid,
        shelf_params=shelf_params,
        path_params=params_from_config(PathParams, args.config, "paths"),
        solver_params=budget.within(solver_params),  # plan_route subtracts extraction; this, the loading
        plan_params=params_from_config(PlanParams, args.config, "plan"),
        solver=args.solver,
        start=start,
        rng=args.seed,
        shelves=layer,
    )
    route = result.route
    json_path, yaml_path = write_route(route, args.out)
    if args.image:
        save_image(render_route(grid, result.extraction.shelves, route), args.image)
    s = route.start
    print(f"start ({s.x:.2f}, {s.y:.2f}, {s.yaw:.2f}): {route.start_source}")
    bound = _proof_text(route.optimal, route.cost_m, route.lower_bound_m, route.solver)
    print(
        f"{grid.name}: {len(route.segments)} sides, route {route.cost_m:.2f} m ({bound}), "
        f"greedy {route.greedy_cost_m:.2f} m ({route.improvement_over_greedy_pct:.1f} % longer route avoided), "
        f"{route.seconds:.1f} s"
    )
    for d in route.dropped_sides:
        print(f"warning: shelf {d.shelf_id} edge {d.edge} not filmed: {d.reason}")
    for w in route.warnings:
        print(f"warning: {w}", file=sys.stderr)
    print(f"wrote {json_path}, {yaml_path}" + (f", {args.image}" if args.image else ""))
    return 0


def _proof_text(optimal: bool, cost_m: float, bound_m: float | None, solver: str) -> str:
    """How good the route is, in the words a store team reads: proven, or at most how much longer than optimal."""
    if optimal:
        return f"proven optimal, solver {solver}"
    if bound_m is None or bound_m <= 0.0:
        return f"not proven, no lower bound, solver {solver}"
    gap = 100.0 * (cost_m - bound_m) / cost_m
    return (
        f"not proven in the time limit: at most {gap:.3f} % longer than the shortest route, "
        f"lower bound {bound_m:.2f} m, solver {solver}"
    )
