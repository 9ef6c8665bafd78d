"""Scan-to-map registration: pose error of the recorded and of the scan-matched track against the truth.

For each model-store seed the robot drives its route (no rendering: controller, laser, localization only), the
recorded track is drawn under each pose-noise setting (``typical``, ``harsh``), and
:func:`retailmap.localization.correct_track` corrects it from the scans. Prints a table and writes section
"Scan-to-map registration (pose error)" of benchmarks/RESULTS.md.

Usage: ``nice -n 10 python benchmarks/bench_scan_match.py [--seeds 947 6 12 0 1]``.
"""

from __future__ import annotations

import argparse
import os
import time
from typing import Any

from _results import machine, write_section

from retailmap.localization import correct_track, pose_error
from retailmap.routing.plan import plan_route
from retailmap.routing.retrace import retrace_route
from retailmap.shelves.masks import rasterize_polygons
from retailmap.sim.localization import estimate_poses, pose_noise
from retailmap.sim.params import preset
from retailmap.sim.robot_run import drive_route
from retailmap.sim.store import generate_store

TITLE = "Scan-to-map registration (pose error)"


def one(seed: int, noises: list[str]) -> list[dict[str, Any]]:
    """Drive one seed's route; per noise setting, the pose error before and after scan matching."""
    store = generate_store(preset("model"), seed)
    plan = plan_route(store.grid, rng=0)
    obstacles = () if store.obstacle is None else (store.obstacle.footprint,)
    route = plan.route
    if obstacles:
        route = retrace_route(plan, store.grid, rasterize_polygons(obstacles, store.grid.frame))
    run = drive_route(store.grid, route.waypoints, obstacles, rng=seed)
    truth = run.true_track()
    out = []
    for k, noise in enumerate(noises):
        track = estimate_poses(truth.stamps, truth.poses, pose_noise(noise), rng=1000 * seed + k)
        t = time.perf_counter()
        fixed = correct_track(track, run.scans, store.grid)
        secs = time.perf_counter() - t
        before, after = pose_error(track, truth).stats(), pose_error(fixed.poses, truth).stats()
        out.append(
            {
                "seed": seed,
                "noise": noise,
                "before": before,
                "after": after,
                "scans": len(run.scans),
                "matched": fixed.scans_matched,
                "searched": fixed.scans_searched,
                "ms_per_scan": 1000.0 * secs / max(len(run.scans), 1),
            }
        )
    return out


def render(rows: list[dict[str, Any]], noises: list[str], load: str) -> str:
    lines = [
        machine() + f" Load average: {load}.",
        "",
        "Per seed the model store's route is driven (controller, laser, localization; no camera), the recorded "
        "track drawn under the pose-noise setting, and corrected by robust point-to-line ICP of every scan "
        "against the map's wall faces (coarse correlative search when ICP fails). Errors against the true "
        "trajectory at the recorded stamps. Goal (issue 8): mean error reduced >= 3x under `harsh`.",
        "",
        "| noise | seed | mean m before -> after | p90 m before -> after | max m before -> after | heading deg before "
        "-> after | reduction (mean) | scans matched | coarse searches | ms per scan |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in sorted(rows, key=lambda r: (r["noise"], r["seed"])):
        b, a = r["before"], r["after"]
        lines.append(
            f"| {r['noise']} | {r['seed']} | {b['mean_m']:.3f} -> {a['mean_m']:.3f} | {b['p90_m']:.3f} -> "
            f"{a['p90_m']:.3f} | {b['max_m']:.3f} -> {a['max_m']:.3f} | {b['yaw_mean_deg']:.2f} -> "
            f"{a['yaw_mean_deg']:.2f} | {b['mean_m'] / a['mean_m']:.1f}x | {r['matched']}/{r['scans']} | "
            f"{r['searched']} | {r['ms_per_scan']:.1f} |"
        )
    lines += ["", "Findings (generated from the table):", ""]
    for noise in noises:
        sel = [r for r in rows if r["noise"] == noise]
        if not sel:
            continue
        red = [r["before"]["mean_m"] / r["after"]["mean_m"] for r in sel]
        worst = min(range(len(sel)), key=lambda i: red[i])
        p90 = max(r["after"]["p90_m"] for r in sel)
        goal = "meets" if min(red) >= 3 else "misses"
        lines.append(
            f"- `{noise}`: mean pose error reduced {min(red):.1f}x-{max(red):.1f}x over {len(sel)} seeds (worst seed "
            f"{sel[worst]['seed']}: {sel[worst]['before']['mean_m']:.3f} -> {sel[worst]['after']['mean_m']:.3f} m), "
            f"{goal} the 3x goal; worst 90th percentile after matching {p90:.3f} m."
        )
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[947, 6, 12, 0, 1])
    ap.add_argument("--noise", nargs="+", default=["typical", "harsh"])
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args()
    rows: list[dict[str, Any]] = []
    for seed in args.seeds:
        rows.extend(one(seed, args.noise))
        load = " ".join(f"{v:.1f}" for v in os.getloadavg())
        body = render(rows, args.noise, load)
        print(body, flush=True)
        if not args.no_write:
            write_section(TITLE, body)


if __name__ == "__main__":
    main()
