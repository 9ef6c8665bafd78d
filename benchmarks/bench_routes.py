"""Store routes: proven-optimal route vs the paper's greedy baseline on the model store and the real maps.

Prints a markdown table and writes section "Store routes (paper Table I)" of benchmarks/RESULTS.md, plus route
images under benchmarks/images/. Usage: ``python benchmarks/bench_routes.py [--repeats N]``.

``--large`` instead plans the simulator's ``large`` preset and bigger grids of its units (about 230, 260, 300 and
500 shelf sides, :func:`instances.store_params`; the smaller grids locate the largest store proven in time) with
``--time-limit 60`` and writes the section "Store routes at real-store scale": sides, route, bound, gap, whether
proven, and the whole plan's wall time (extraction included) against the limit.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import instances
from _results import REPO, SHARED, cpu_s, machine, own_cpu_s, write_section

from retailmap.maps import load_map
from retailmap.render import save_image
from retailmap.render.route import render_route
from retailmap.routing.plan import plan_route
from retailmap.routing.solvers.base import SolverParams
from retailmap.routing.solvers.mip_portfolio import describe_second_copy
from retailmap.sim import preset
from retailmap.sim.layout import layout_units, rasterize

LARGE_LIMIT_S = 60.0
OVERSHOOT_S = 2.0  # stated: tracing the path after the solve may end this much after the limit


def large_main(write: bool, only: str | None = None) -> None:
    """Plan the large preset and two bigger unit grids under a 60 s limit and report proofs and wall time.

    ``only`` keeps the stores whose name contains it (a smoke run; nothing is written then).
    """
    load = ", ".join(f"{v:.1f}" for v in os.getloadavg())
    stores = {
        "large preset": preset("large"),
        "large units, 6 x 9 grid": instances.store_params(6, 9),
        "large units, 7 x 9 grid": instances.store_params(7, 9),
        "large units, 8 x 9 grid": instances.store_params(8, 9),
        "large units, 10 x 12 grid": instances.store_params(10, 12),
    }
    if only is not None:
        stores = {k: v for k, v in stores.items() if only in k}
        write = False
    rows, proven, inside, notes, largest = [], 0, 0, [], "none"
    for name, params in stores.items():
        grid = rasterize(params, layout_units(params), name=name)
        t, cpu0, own0 = time.perf_counter(), cpu_s(), own_cpu_s()
        r = plan_route(grid, solver_params=SolverParams(time_limit_s=LARGE_LIMIT_S)).route
        wall, cpu, own = time.perf_counter() - t, cpu_s() - cpu0, own_cpu_s() - own0
        bound = r.lower_bound_m
        gap = "" if bound is None else f"{100.0 * (r.cost_m - bound) / r.cost_m:.3f}"
        proven += r.optimal
        if r.optimal:
            largest = f"{len(r.segments)} sides ({name})"  # the stores come in growing size
        inside += wall <= LARGE_LIMIT_S + OVERSHOOT_S
        notes += [f"- {name}: {w}." for w in r.warnings]
        rows.append(
            f"| {name} | {len(r.segments)} | {r.cost_m:.2f} | {'' if bound is None else f'{bound:.2f}'} | {gap} | "
            f"{'yes' if r.optimal else '**no**'} | {r.solver} | {wall:.1f} | {cpu:.1f} | {own:.1f} | "
            f"{'yes' if wall <= LARGE_LIMIT_S + OVERSHOOT_S else '**NO**'} |"
        )
        print(rows[-1], flush=True)
    body = "\n".join(
        [
            machine() + f" Load average at the start: {load}.",
            "",
            f"Solver `auto`, `--time-limit {LARGE_LIMIT_S:.0f}` for the whole plan (extraction and distances "
            f"included); the exact solver's second copy on the second core: {describe_second_copy()}. "
            "The bigger grids are the `large` preset's units in more rows and columns "
            "(`benchmarks/instances.py`). CPU s = this process and its children (LKH; the exact solver's second MIP "
            "copy, which runs beside this process on the second core): what the plan costs, where wall time on a "
            "loaded machine is longer and leaves the solver less of the limit; own CPU s = this process alone, "
            "busy from start to end, so about the wall time of an idle 2-core machine.",
            "",
            f"- Proven optimal: {proven}/{len(rows)}; plan finished within {LARGE_LIMIT_S:.0f} s + "
            f"{OVERSHOOT_S:.0f} s: {inside}/{len(rows)}; largest proven: {largest}.",
            "- What the plans degraded to fit the limit (each plan's own warnings):" + ("" if notes else " none."),
            *notes,
            "",
            "| store | sides | route m | bound m | gap % | proven | solver | plan wall s | CPU s | own CPU s | "
            "within limit |",
            "|---|---:|---:|---:|---:|:---:|---|---:|---:|---:|:---:|",
            *rows,
        ]
    )
    print(body)
    if write:
        write_section("Store routes at real-store scale", body)


MAPS = {
    "model_store (simulated)": REPO / "store_maps" / "model_store.yaml",
    "aws_bookstore": SHARED / "maps" / "aws_bookstore" / "map.yaml",
    "nav2_warehouse": SHARED / "maps" / "nav2_warehouse" / "warehouse.yaml",
    "aws_small_warehouse_005": SHARED / "maps" / "aws_small_warehouse_005" / "map.yaml",
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--no-write", action="store_true")
    ap.add_argument("--large", action="store_true", help="the real-store-scale stores instead")
    ap.add_argument("--only", help="with --large: the stores whose name contains this (a smoke run, writes nothing)")
    args = ap.parse_args()
    if args.large:
        large_main(not args.no_write, args.only)
        return
    rows = []
    load = ", ".join(f"{v:.1f}" for v in os.getloadavg())
    for name, path in MAPS.items():
        grid = load_map(path)
        times, res = [], None
        for _ in range(args.repeats):
            t = time.perf_counter()
            res = plan_route(grid)
            times.append(time.perf_counter() - t)
        if res is None:
            raise SystemExit("--repeats must be at least 1")
        r = res.route
        rows.append(
            f"| {name} | {len(res.extraction.shelves)} | {len(r.segments)} | {r.cost_m:.2f} | "
            f"{'yes' if r.optimal else 'no'} | {r.greedy_cost_m:.2f} | {r.improvement_over_greedy_pct:.1f} | "
            f"{r.path_length_m:.2f} | {statistics.median(times):.2f} |"
        )
        stem = name.split(" ")[0]
        save_image(render_route(grid, res.extraction.shelves, r), REPO / "benchmarks" / "images" / f"route_{stem}.png")
        print(rows[-1], flush=True)
    body = "\n".join(
        [
            machine() + f" Load average at the start: {load}.",
            "",
            "Closed route from the default start (drivable cell nearest the map origin), solver `auto` (the exact "
            "ATSP solver: assignment LP + subtour cuts + pricing on HiGHS). Cost = sides + free-space connections "
            "on the 16-neighbour path graph; "
            "'drawn path' is the string-pulled polyline actually written to route.json. Improvement = how much "
            "shorter than the greedy baseline (nearest unvisited side), the paper's Table I comparison "
            f"(paper: 8.3-13.7 %). Planning time: median of {args.repeats}, extraction included.",
            "",
            "| map | shelves | sides | route m | proven optimal | greedy m | improvement % | drawn path m | plan s |",
            "|---|---|---|---|---|---|---|---|---|",
            *rows,
            "",
            "Images: `benchmarks/images/route_<map>.png`.",
        ]
    )
    print(body)
    if not args.no_write:
        write_section("Store routes (paper Table I)", body)


if __name__ == "__main__":
    main()
