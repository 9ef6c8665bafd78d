"""``retailmap demo [--out DIR]``: the whole story on the simulated model store."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..pipeline import run_demo


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the ``demo`` subcommand."""
    p = sub.add_parser(
        "demo",
        help="simulate the paper's model store and plan its route (what `make demo` runs)",
        description=(
            "Generate the paper's lab model store (six departments, >60 products), extract its shelves, plan "
            "the proven-shortest route over every shelf side and write the route files and images to DIR."
        ),
    )
    p.add_argument("--out", type=Path, default=Path("demo_out"), help="output folder (default: demo_out)")
    p.add_argument("--seed", type=int, default=0, help="seed of the simulated store (default: 0)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the demo and print where everything went."""
    res = run_demo(args.out, seed=args.seed, progress=lambda msg: print(f"... {msg}", flush=True))
    r = res.plan.route
    print(
        f"route: {len(r.segments)} shelf sides, {r.cost_m:.2f} m "
        f"({'proven optimal' if r.optimal else 'not proven optimal'}), greedy baseline {r.greedy_cost_m:.2f} m "
        f"({r.improvement_over_greedy_pct:.1f} % shorter)"
    )
    print(f"store:  {res.store.root}")
    print(f"route:  {res.route_json}")
    for name, path in res.images.items():
        print(f"image:  {path}  ({name})")
    return 0
