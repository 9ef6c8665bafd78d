"""``retailmap drpp FILE``: solve a Campos DRPP file (DRPP -> ATSP -> STSP) and print one JSON object."""

from __future__ import annotations

import argparse
import json
import sys

from ..routing import read_drpp, solve_atsp, tour_to_arc_order
from ..routing.drpp_walk import campos_to_atsp, expand_walk
from . import budget
from .args import positive_int
from .atsp_cmd import add_solver_arguments, result_fields, solver_params


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the ``drpp`` subcommand."""
    p = sub.add_parser(
        "drpp",
        help="solve a Campos-format directed rural postman file through DRPP -> ATSP -> STSP",
        description="Solve a directed rural postman instance (Campos & Savall format) by Laporte's DRPP -> ATSP "
        "transform and the 3-node STSP, expand and verify the closed walk, and print one JSON object "
        '{"name", "n", "cost", "lower_bound", "optimal", "solver", "seconds", "tour", ...}: cost is the total '
        "closed-route cost including the required arcs, n the number of ATSP vertices (required arcs, plus "
        "the depot if given), tour the required arcs (0-based, file order of all arcs) in service order, "
        "walk every arc driven. A file whose header miscounts its arcs is read as its body lists them, with a "
        "warning.",
    )
    p.add_argument("file", help="Campos-format DRPP instance")
    p.add_argument(
        "--depot", type=positive_int, default=None, metavar="V", help="start/end vertex (1-based as in the file)"
    )
    add_solver_arguments(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Solve one DRPP file and print the result."""
    instance = read_drpp(args.file)
    depot = None if args.depot is None else args.depot - 1
    transform, paths = campos_to_atsp(instance, depot=depot)
    params = budget.within(solver_params(args))  # reading and shortest paths count against the limit
    result = solve_atsp(transform.costs, solver=args.solver, params=params, rng=args.seed)
    order = tour_to_arc_order(transform, result.tour)
    walk = expand_walk(instance, paths, order, depot=depot)
    lower = None if result.lower_bound is None else transform.route_cost(result.lower_bound)
    out = {
        "name": instance.name,
        "n": int(transform.costs.shape[0]),
        "cost": walk.cost,
        **result_fields(result),
        "warnings": [*instance.warnings, *result.warnings],
        "lower_bound": lower,
        "required_cost": transform.required_total,
        "tour": instance.required_arcs[order].tolist(),
        "walk": walk.arcs.tolist(),
    }
    for line in instance.warnings:
        print(f"warning: {line}", file=sys.stderr)
    print(json.dumps(out))
    return 0
