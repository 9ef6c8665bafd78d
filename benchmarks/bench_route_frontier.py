"""Where the exact route proof stops: every store size from about 100 to 500 shelf sides under a 60 s plan.

``bench_routes.py --large`` plans five stores, three of which the solver was tuned on. This script sweeps many
more grid shapes of the ``large`` preset's units (:func:`instances.store_params`), most never looked at while
tuning, and reports for each whether ``plan --time-limit 60`` proved its route, the gap it left and its wall time;
then, per band of 100 sides, how many were proven and the worst gap. Writes the section "Store routes: proof
frontier by size" of benchmarks/RESULTS.md.

``--family irregular`` plans drawn stores whose gondolas all differ (:func:`instances.irregular_store`, seeded
specs ``seed:rows:per_row``, none used in tuning) and writes "Store routes: proof frontier, irregular stores".
``--limit S`` plans under another limit and ``--from-sides N`` only the stores of about ``N`` sides and more
(4 per unit, before planning); ``--family irregular --limit 300 --from-sides 200`` writes "Store routes: proofs
under a 300 s limit, irregular stores": what five times the limit buys on the stores the 60 s plan leaves
unproven. Other limits print only.

Usage: ``python benchmarks/bench_route_frontier.py [--family grid|irregular] [--shapes 4x6,5x7] [--limit 60]
[--from-sides 300] [--no-write]``.
"""

from __future__ import annotations

import argparse
import os
import time

import instances
from _results import machine, write_section

from retailmap.maps import OccupancyGrid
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
# seed:rows:per_row of irregular stores, about 100 to 500 sides (4 per gondola), one seed each
IRREGULAR = tuple(
    "0:5:6 1:6:7 2:6:9 3:7:10 4:8:10 5:8:11 6:9:10 7:9:11 8:10:10 9:10:11 10:10:12 11:11:11".split()  # noqa: SIM905
)


def approx_sides(family: str, spec: str) -> int:
    """Sides before planning: 4 per unit (a grid store has 12 more on its perimeter units)."""
    rows, cols = (int(v) for v in spec.split(":" if family == "irregular" else "x")[-2:])
    return 4 * rows * cols + (12 if family == "grid" else 0)


def store_grid(family: str, spec: str) -> OccupancyGrid:
    """The occupancy grid of one store of the sweep."""
    if family == "irregular":
        seed, rows, per_row = (int(v) for v in spec.split(":"))
        return instances.irregular_store(seed, rows, per_row)
    rows, cols = (int(v) for v in spec.split("x"))
    params = instances.store_params(rows, cols)
    return rasterize(params, layout_units(params), name=spec)


def plan_store(grid: OccupancyGrid, limit_s: float) -> tuple[int, float, float | None, bool, float]:
    """Plan one store under the limit: (sides, route m, bound m or None, proven, plan wall s)."""
    t = time.perf_counter()
    route = plan_route(grid, solver_params=SolverParams(time_limit_s=limit_s)).route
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


#: The RESULTS.md section a full run writes, by (family, limit s); other limits print only.
SECTIONS = {
    ("grid", LIMIT_S): "Store routes: proof frontier by size",
    ("irregular", LIMIT_S): "Store routes: proof frontier, irregular stores",
    ("irregular", 300.0): "Store routes: proofs under a 300 s limit, irregular stores",
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--family", choices=("grid", "irregular"), default="grid")
    parser.add_argument("--shapes", help="comma-separated specs, e.g. 4x6,5x7 or 0:5:6 (a smoke run; not written)")
    parser.add_argument("--limit", type=float, default=LIMIT_S, help="plan time limit, s")
    parser.add_argument("--from-sides", type=int, default=0, help="only stores of about this many sides and more")
    parser.add_argument("--no-write", action="store_true", help="print only; do not touch RESULTS.md")
    args = parser.parse_args()
    default = SHAPES if args.family == "grid" else IRREGULAR
    specs = default if args.shapes is None else tuple(args.shapes.split(","))
    specs = tuple(s for s in specs if approx_sides(args.family, s) >= args.from_sides)
    load = ", ".join(f"{v:.1f}" for v in os.getloadavg())
    results, rows = [], []
    for spec in specs:
        sides, cost, bound, proven, wall = plan_store(store_grid(args.family, spec), args.limit)
        results.append((spec, sides, cost, bound, proven, wall))
        gap = "" if bound is None else f"{100.0 * (cost - bound) / cost:.3f}"
        rows.append(
            f"| {spec}{' (tuned)' if args.family == 'grid' and spec in TUNED else ''} | {sides} | {cost:.2f} | "
            f"{'' if bound is None else f'{bound:.2f}'} | {gap} | {'yes' if proven else '**no**'} | {wall:.1f} | "
            f"{'yes' if wall <= args.limit + OVERSHOOT_S else '**NO**'} |"
        )
        print(rows[-1], flush=True)
    unproven = [r for r in results if not r[4]]
    proven = [r for r in results if r[4]]
    what = (
        "grids of the `large` preset's units, rows x columns as named"
        if args.family == "grid"
        else "irregular stores, seed:rows:gondolas per row as named (`instances.irregular_store`)"
    )
    body = "\n".join(
        [
            machine() + f" Load average at the start: {load}.",
            "",
            f"`plan --time-limit {args.limit:.0f}` (solver `auto`, everything included) on {what} "
            "(`benchmarks/instances.py`); gap = (route - bound) / route.",
            "",
            f"- Proven: {len(proven)}/{len(results)}; largest proven "
            + (f"{max(r[1] for r in proven)} sides" if proven else "none")
            + "; smallest unproven "
            + (f"{min(r[1] for r in unproven)} sides ({min(unproven, key=lambda r: r[1])[0]})" if unproven else "none")
            + f"; every plan within {args.limit:.0f} + {OVERSHOOT_S:.0f} s: "
            + ("yes" if all(r[5] <= args.limit + OVERSHOOT_S for r in results) else "**no**")
            + f" (slowest {max(r[5] for r in results):.1f} s).",
            *bands(results),
            "",
            f"| {'grid' if args.family == 'grid' else 'store'} | sides | route m | bound m | gap % | proven | "
            "plan wall s | within limit |",
            "|---|---:|---:|---:|---:|:---:|---:|:---:|",
            *rows,
        ]
    )
    print(body)
    title = SECTIONS.get((args.family, args.limit))
    if not args.no_write and args.shapes is None and title is not None:
        write_section(title, body)


if __name__ == "__main__":
    main()
