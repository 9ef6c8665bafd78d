"""Drive-only seed sweep: does the simulated robot drive its whole route, and film every side, on every seed?

For each seed: generate the store, plan the route on the static map, re-trace it around the box, drive it with
the reactive controller (no rendering, no scans), then measure from the true trajectory what the camera saw
(frames at 4 frames/s) and how far the recorded poses are from the truth under both pose-noise settings.
Prints one line per seed and a summary (median, 90th percentile, worst seed per metric), and writes section
"Drive sweep (every seed drives its route)" of benchmarks/RESULTS.md.

Usage: ``nice -n 10 python benchmarks/bench_drive_sweep.py [--model-seeds 50] [--large-seeds 10] [--workers 2]``.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from _results import machine, write_section

from retailmap.camera import CameraModel
from retailmap.geometry import wrap_angle
from retailmap.routing.plan import plan_route
from retailmap.routing.retrace import retrace_route
from retailmap.shelves.masks import rasterize_polygons
from retailmap.sim import generate_store, preset
from retailmap.sim.controller import ControllerParams, follow_path
from retailmap.sim.drive_truth import WAYPOINT_PASS_M, true_coverage, waypoint_pass_rate
from retailmap.sim.localization import estimate_poses, pose_noise
from retailmap.sim.sensing import costmap_sensor
from retailmap.upload.records import PoseTrack

FPS = 4.0
SECTION = "Drive sweep (every seed drives its route)"


@dataclass(frozen=True)
class Drive:
    """One seed's drive: what happened and what was filmed."""

    preset: str
    seed: int
    completed: bool
    events: int
    reason: str
    waypoints_passed: float
    duration_s: float
    sides: int
    sides_filmed: int
    worst_side: float
    worst_side_id: int
    pose_err: dict[str, tuple[float, float, float]]  # noise -> (median m, p90 m, p90 deg)
    cpu_s: float


def drive_seed(job: tuple[str, int]) -> Drive:
    """Plan, drive and measure one seed (runs in a worker process)."""
    name, seed = job
    t = time.process_time()
    store = generate_store(preset(name), seed)
    plan = plan_route(store.grid, rng=0)
    box = () if store.obstacle is None else (store.obstacle.footprint,)
    route = retrace_route(plan, store.grid, rasterize_polygons(box, store.grid.frame)) if box else plan.route
    truth = follow_path(route.waypoints, costmap_sensor(store.grid, box), ControllerParams())
    track = PoseTrack(truth.stamps, truth.poses)
    stamps = np.arange(truth.stamps[0], truth.stamps[-1], 1.0 / FPS)
    frame_poses, _ = track.interpolate_many(stamps)
    cov = true_coverage(store, CameraModel(), frame_poses)
    worst = min(cov, key=lambda c: c.filmed_fraction)
    errs = {}
    for noise in ("typical", "harsh"):
        est = estimate_poses(truth.stamps, truth.poses, pose_noise(noise), rng=seed)
        true_at, _ = track.interpolate_many(est.stamps)
        pos = np.hypot(*(est.poses[:, :2] - true_at[:, :2]).T)
        yaw = np.abs(wrap_angle(est.poses[:, 2] - true_at[:, 2]))
        errs[noise] = (float(np.median(pos)), float(np.percentile(pos, 90)), math.degrees(np.percentile(yaw, 90)))
    return Drive(
        name,
        seed,
        truth.completed,
        len(truth.events),
        truth.stop_reason or "",
        waypoint_pass_rate(plan.route.waypoints, truth.poses),
        float(truth.stamps[-1] - truth.stamps[0]),
        len(cov),
        sum(c.filmed() for c in cov),
        worst.filmed_fraction,
        worst.side_id,
        errs,
        time.process_time() - t,
    )


def _stats(drives: list[Drive], key: Callable[[Drive], float], worst_is_low: bool) -> str:
    """``median | p90 | worst (seed)`` of a metric; the 90th percentile is taken toward the bad end."""
    vals = np.array([key(d) for d in drives])
    i = int(np.argmin(vals) if worst_is_low else np.argmax(vals))
    p90 = np.percentile(vals, 10 if worst_is_low else 90)
    return f"{np.median(vals):.3f} | {p90:.3f} | {vals[i]:.3f} (seed {drives[i].seed})"


def summary(drives: list[Drive]) -> list[str]:
    """Markdown rows, one per metric, for one preset."""
    name = drives[0].preset
    done = sum(d.completed for d in drives)
    rows = [
        f"| {name} | completed | {done} of {len(drives)} seeds | | "
        + (", ".join(f"{d.seed}" for d in drives if not d.completed) or "all completed")
        + " |",
        f"| {name} | stuck / time-limit events per drive | {_stats(drives, lambda d: d.events, False)} |",
        f"| {name} | planned waypoints passed within {WAYPOINT_PASS_M} m | "
        f"{_stats(drives, lambda d: d.waypoints_passed, True)} |",
        f"| {name} | sides filmed >= 90 % (share of product sides) | "
        f"{_stats(drives, lambda d: d.sides_filmed / d.sides, True)} |",
        f"| {name} | least-filmed side's filmed fraction | {_stats(drives, lambda d: d.worst_side, True)} |",
        f"| {name} | drive duration (s) | {_stats(drives, lambda d: d.duration_s, False)} |",
    ]
    for noise in ("typical", "harsh"):
        rows += [
            f"| {name} | pose error `{noise}`: median position (m) | "
            f"{_stats(drives, lambda d, n=noise: d.pose_err[n][0], False)} |",  # type: ignore[misc]
            f"| {name} | pose error `{noise}`: 90th pct position (m) | "
            f"{_stats(drives, lambda d, n=noise: d.pose_err[n][1], False)} |",  # type: ignore[misc]
            f"| {name} | pose error `{noise}`: 90th pct heading (deg) | "
            f"{_stats(drives, lambda d, n=noise: d.pose_err[n][2], False)} |",  # type: ignore[misc]
        ]
    return rows


def findings(groups: dict[str, list[Drive]]) -> list[str]:
    """Sentences generated from the numbers: completion and coverage per preset, worst seeds named."""
    out = []
    for name, ds in groups.items():
        bad = [d for d in ds if not d.completed]
        thin = [d for d in ds if d.sides_filmed < d.sides]
        worst = min(ds, key=lambda d: d.waypoints_passed)
        out.append(
            f"- `{name}`: {len(ds) - len(bad)} of {len(ds)} seeds completed"
            + (f" (not: {', '.join(f'{d.seed} ({d.reason})' for d in bad)})" if bad else "")
            + f"; {len(ds) - len(thin)} of {len(ds)} filmed every product side to >= 90 %"
            + (
                f" (not: {', '.join(f'seed {d.seed} side {d.worst_side_id} {100 * d.worst_side:.0f} %' for d in thin)})"
                if thin
                else ""
            )
            + f"; worst waypoint pass rate {100 * worst.waypoints_passed:.1f} % (seed {worst.seed})."
        )
    return out


def _print(d: Drive) -> None:
    print(
        f"{d.preset:5s} seed {d.seed:4d}: completed {d.completed!s:5s} events {d.events} "
        f"waypoints {100 * d.waypoints_passed:5.1f} % sides {d.sides_filmed}/{d.sides} "
        f"worst side {d.worst_side_id} {100 * d.worst_side:5.1f} % "
        f"harsh p90 {d.pose_err['harsh'][1]:.2f} m  cpu {d.cpu_s:.0f} s {d.reason}",
        flush=True,
    )


def _load(cache: Path, job: tuple[str, int]) -> Drive | None:
    """A cached drive result, if the cache holds one."""
    f = cache / f"{job[0]}_{job[1]}.json"
    if not f.is_file():
        return None
    doc = json.loads(f.read_text(encoding="utf-8"))
    doc["pose_err"] = {k: tuple(v) for k, v in doc["pose_err"].items()}
    return Drive(**doc)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model-seeds", type=int, default=50, help="model-store seeds 0..N-1 (plus 947)")
    ap.add_argument("--large-seeds", type=int, default=10, help="large-store seeds 0..N-1")
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--presets", nargs="+", default=["model", "large"], choices=["model", "large"])
    ap.add_argument("--cache", type=Path, help="folder of per-seed results: reused when present, written when new")
    ap.add_argument("--cached-only", action="store_true", help="summarize the seeds in --cache, drive none")
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args()
    jobs = [("model", s) for s in [*range(args.model_seeds), 947]] + [("large", s) for s in range(args.large_seeds)]
    jobs = [j for j in jobs if j[0] in args.presets]
    cached: dict[tuple[str, int], Drive | None] = {j: _load(args.cache, j) for j in jobs} if args.cache else {}
    todo = [] if args.cached_only else [j for j in jobs if cached.get(j) is None]
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        for j, new in zip(todo, pool.map(drive_seed, todo), strict=True):
            cached[j] = new
            if args.cache:  # saved as it comes, so an interrupted sweep resumes
                args.cache.mkdir(parents=True, exist_ok=True)
                (args.cache / f"{j[0]}_{j[1]}.json").write_text(json.dumps(dataclasses.asdict(new)), encoding="utf-8")
            _print(new)
    drives = [d for d in (cached[j] for j in jobs) if d is not None]
    missing = [j for j in jobs if cached.get(j) is None]
    groups = {name: [d for d in drives if d.preset == name] for name in ("model", "large")}
    groups = {k: v for k, v in groups.items() if v}
    rows = ["| preset | metric | median | 90th percentile (bad end) | worst (seed) |", "|---|---|---|---|---|"]
    for ds in groups.values():
        rows += summary(ds)
    print("\n".join(rows))
    cpu = sum(d.cpu_s for d in drives)
    body = "\n".join(
        [
            machine(),
            "",
            f"`bench_drive_sweep.py`: {', '.join(f'{len(v)} `{k}` seeds' for k, v in groups.items())} "
            f"(model: 0-{args.model_seeds - 1} and 947), drive only: plan on the static map, re-trace around the box, "
            "drive with the reactive controller on its local costmap; coverage from the true trajectory at "
            f"{FPS:.0f} frames/s (a stretch is seen when both shelf levels' mid-heights are in the image, within "
            "2.5 m and 60 deg of the face normal, line of sight clear of walls, shelves and the box); pose error "
            "of the `typical` and `harsh` localization settings against the truth. 'Completed' means the end was "
            "reached with no stop point given up. The 90th percentile is taken toward the bad end (10th for "
            f"rates). {cpu:.0f} s CPU in all on a shared, loaded machine.",
            *(
                [
                    "",
                    f"Not run (out of time on the shared machine): {len(missing)} of {len(jobs)} seeds, "
                    + ", ".join(f"{n} {s}" for n, s in missing)
                    + ".",
                ]
                if missing
                else []
            ),
            "",
            *rows,
            "",
            "Findings (generated):",
            "",
            *findings(groups),
        ]
    )
    if not args.no_write:
        write_section(SECTION, body)


if __name__ == "__main__":
    main()
