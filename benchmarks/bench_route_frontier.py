"""Where the exact route proof stops: every store size from about 100 to 500 shelf sides under a 60 s plan.

``bench_routes.py --large`` plans five stores, three of which the solver was tuned on. This script sweeps many
more grid shapes of the ``large`` preset's units (:func:`instances.store_params`), most never looked at while
tuning, and reports for each whether ``plan --time-limit 60`` proved its route, the gap it left and its wall time;
then, per band of 100 sides, how many were proven and the worst gap. Writes the section "Store routes: proof
frontier by size" of benchmarks/RESULTS.md.

Usage: ``python benchmarks/bench_route_frontier.py [--shapes 4x6,5x7] [--no-write]``.
"""

from __future__ import annotations

import argparse
import os
import time

import instances
from _results import machine, write_section

from retailmap.routing.plan import plan_route
from retailmap.routing.solvers.base import SolverParams
from retailmap.sim.layout import layout_units, rasterize

LIMIT_S = 60.0
OVERSHOOT_S = 2.0  # as in bench_routes.py: tracing the path may end this much after the limit
# rows x columns of units, in growing size (about 100 to 500 sides); the grids bench_routes.py plans (and the
# solver's settings were measured on: 6 x 9, 7 x 9, 8 x 9) are marked "tuned" in the table.
SHAPES = tuple(
    "4x6 5x6 4x8 5x7 6x6 5x8 6x7 5x9 7x7 6x8 7x8 6x9 6x10 7x9 8x8 "  # noqa: SIM905 - a table, read as one
    "7x10 8x9 9x9 8x10 7x12 9x10 8x11 10x10 9x11 8x12 10x11 10x12".split()
)
TUNED = {"6x9", "7x9", "8x9"}


def plan_shape(shape: str) -> tuple[int, float, float | None, bool, float]:
    """Plan one grid under the limit: (sides, route m, bound m or None, proven, plan wall s)."""
    rows, cols = (int(v) for v in shape.split("x"))
    params = instances.store_params(rows, cols)
    grid = rasterize(params, layout_units(params), name=shape)
    t = time.perf_counter()
    route = plan_route(grid, solver_params=SolverParams(time_limit_s=LIMIT_S)).route
    return len(route.segments), route.cost_m, route.lower_bound_m, route.optimal, time.perf_counter() - t


def bands(results: list[tuple[str, int, float, float | None, bool, float]]) -> list[str]:
    """One line per band of 100 sides: proven count, worst gap, slowest proof."""
    lines = []
    for low in range(100, 500, 100):
        inside = [r for r in results if low <= r[1] < low + 100]
        if not inside:
            continue
        proven = [r for r in inside if r[4]]
        gaps = [100.0 * (r[2] - r[3]) / r[2] for r in inside if r[3] is not None and not r[4]]
        slowest = max((r[5] for r in proven), default=None)
        lines.append(
            f"- {low}-{low + 99} sides: proven {len(proven)}/{len(inside)}"
            + (f", slowest proof {slowest:.1f} s" if slowest is not None else "")
            + (f", worst gap left {max(gaps):.3f} % of the route" if gaps else "")
            + "."
        )
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--shapes", help="comma-separated rows x columns, e.g. 4x6,5x7 (a smoke run)")
    parser.add_argument("--no-write", action="store_true", help="print only; do not touch RESULTS.md")
    args = parser.parse_args()
    shapes = SHAPES if args.shapes is None else tuple(args.shapes.split(","))
    load = ", ".join(f"{v:.1f}" for v in os.getloadavg())
    results, rows = [], []
    for shape in shapes:
        sides, cost, bound, proven, wall = plan_shape(shape)
        results.append((shape, sides, cost, bound, proven, wall))
        gap = "" if bound is None else f"{100.0 * (cost - bound) / cost:.3f}"
        rows.append(
            f"| {shape}{' (tuned)' if shape in TUNED else ''} | {sides} | {cost:.2f} | "
            f"{'' if bound is None else f'{bound:.2f}'} | {gap} | {'yes' if proven else '**no**'} | {wall:.1f} | "
            f"{'yes' if wall <= LIMIT_S + OVERSHOOT_S else '**NO**'} |"
        )
        print(rows[-1], flush=True)
    unproven = [r for r in results if not r[4]]
    proven = [r for r in results if r[4]]
    body = "\n".join(
        [
            machine() + f" Load average at the start: {load}.",
            "",
            f"`plan --time-limit {LIMIT_S:.0f}` (solver `auto`, everything included) on grids of the `large` "
            "preset's units, rows x columns as named (`benchmarks/instances.py`); gap = (route - bound) / route.",
            "",
            f"- Proven: {len(proven)}/{len(results)}; largest proven "
            + (f"{max(r[1] for r in proven)} sides" if proven else "none")
            + "; smallest unproven "
            + (f"{min(r[1] for r in unproven)} sides ({min(unproven, key=lambda r: r[1])[0]})" if unproven else "none")
            + f"; every plan within {LIMIT_S:.0f} + {OVERSHOOT_S:.0f} s: "
            + ("yes" if all(r[5] <= LIMIT_S + OVERSHOOT_S for r in results) else "**no**")
            + f" (slowest {max(r[5] for r in results):.1f} s).",
            *bands(results),
            "",
            "| grid | sides | route m | bound m | gap % | proven | plan wall s | within limit |",
            "|---|---:|---:|---:|---:|:---:|---:|:---:|",
            *rows,
        ]
    )
    print(body)
    if not args.no_write and args.shapes is None:
        write_section("Store routes: proof frontier by size", body)


if __name__ == "__main__":
    main()
