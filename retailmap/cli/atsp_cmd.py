"""``retailmap atsp FILE.atsp``: solve a TSPLIB ATSP file through the 3-node STSP and print one JSON object."""

from __future__ import annotations

import argparse
import json
from typing import Any

from ..config import params_from_config
from ..routing import SolveResult, SolverKind, SolverParams, read_atsp, solve_atsp
from . import budget
from .args import non_negative_int, positive_float


def add_solver_arguments(p: argparse.ArgumentParser) -> None:
    """Add the options shared by ``atsp`` and ``drpp``."""
    p.add_argument(
        "--solver",
        choices=[k.value for k in SolverKind],
        default=SolverKind.AUTO.value,
        help="exact = HiGHS LP/MIP with subtour cuts, proves optimality; lkh = LKH heuristic; greedy = nearest "
        "unvisited (the paper's baseline); auto = exact on the whole time limit, reported as lkh (best tour "
        "and bound) when unproven (default: %(default)s)",
    )
    p.add_argument(
        "--time-limit",
        type=positive_float,
        default=None,
        metavar="S",
        help="wall-time limit of the solve in seconds, transform and LKH setup included (default 60)",
    )
    p.add_argument("--seed", type=non_negative_int, default=0, help="random seed of LKH (default: %(default)s)")
    p.add_argument("--config", default=None, metavar="TOML", help="TOML file whose [routing] table sets SolverParams")


def solver_params(args: argparse.Namespace) -> SolverParams:
    """SolverParams from ``--config`` (table ``[routing]``) and ``--time-limit``."""
    return params_from_config(SolverParams, args.config, "routing", {"time_limit_s": args.time_limit})


def result_fields(result: SolveResult) -> dict[str, Any]:
    """Return the solver part of the JSON output."""
    return {
        "lower_bound": result.lower_bound,
        "optimal": result.optimal,
        "solver": result.solver.value,
        "seconds": round(result.seconds, 3),
        "warnings": list(result.warnings),
    }


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the ``atsp`` subcommand."""
    p = sub.add_parser(
        "atsp",
        help="solve a TSPLIB ATSP file (FULL_MATRIX) through the ATSP -> STSP path",
        description="Solve a TSPLIB asymmetric TSP file through the 3-node ATSP -> STSP transform and print one "
        'JSON object {"name", "n", "cost", "lower_bound", "optimal", "solver", "seconds", "warnings", "tour"}; '
        "the tour lists 0-based vertices starting at vertex 0; warnings (also on stderr) say what degraded it.",
    )
    p.add_argument("file", help="TSPLIB .atsp file with EDGE_WEIGHT_FORMAT: FULL_MATRIX")
    add_solver_arguments(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Solve one ATSP file and print the result."""
    instance = read_atsp(args.file)
    params = budget.within(solver_params(args))  # the limit counts from the command's start
    result = solve_atsp(instance.costs, solver=args.solver, params=params, rng=args.seed)
    out = {"name": instance.name, "n": instance.n, "cost": result.cost, **result_fields(result)}
    out["tour"] = result.tour.tolist()
    print(json.dumps(out))
    return 0
