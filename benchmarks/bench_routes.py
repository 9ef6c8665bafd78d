"""Store routes: proven-optimal route vs the paper's greedy baseline on the model store and the real maps.

Prints a markdown table and writes section "Store routes (paper Table I)" of benchmarks/RESULTS.md, plus route
images under benchmarks/images/. Usage: ``python benchmarks/bench_routes.py [--repeats N]``.
"""

from __future__ import annotations

import argparse
import statistics
import time

from _results import REPO, SHARED, machine, write_section

from retailmap.maps import load_map
from retailmap.render import save_image
from retailmap.render.route import render_route
from retailmap.routing.plan import plan_route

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
    args = ap.parse_args()
    rows = []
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
            machine(),
            "",
            "Closed route from the default start (drivable cell nearest the map origin), solver `auto` (exact "
            "HiGHS with subtour cuts). Cost = sides + free-space connections on the 16-neighbour path graph; "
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
