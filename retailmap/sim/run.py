"""A whole simulated robot run: plan the route, drive it, film it, and write what the robot would upload.

store -> route (the planner, on the static map) -> controller drives it around the movable box -> true
trajectory, AMCL-like pose estimate, laser scans -> camera frames rendered from the true poses -> the upload in
both forms (bundle folder and rosbag2 MCAP, written in one pass) -> the run section of ``truth.json``.
"""

from __future__ import annotations

import logging
import queue
import threading
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..camera import CameraModel
from ..config import check
from ..documents.truth import read_truth, write_truth
from ..errors import RetailmapError
from ..mapping.coverage import CoverageParams
from ..routing.plan import PlanResult, plan_route
from ..routing.retrace import retrace_route
from ..routing.route import write_route
from ..shelves.masks import rasterize_polygons
from ..upload.bundle_writer import write_bundle
from ..upload.records import Frame
from ..upload.rosbag_writer import write_bag
from .drive_truth import coverage_document, drive_document, true_coverage
from .photometric import PhotometricParams
from .records import Store
from .render import render_run
from .render_params import RenderParams
from .robot_run import RobotRunParams, drive_route

log = logging.getLogger(__name__)


def _noop(done: int, total: int) -> None:
    return None


@dataclass(frozen=True, slots=True)
class RunParams:
    """Settings of a simulated run.

    Attributes
    ----------
    fps
        Camera frame rate (paper: 4 frames/s).
    write_bag
        Also write the rosbag2 MCAP form of the upload.
    robot
        Controller, laser and localization settings.
    pose_noise
        Name of the localization setting in ``robot`` (``typical``, ``harsh`` or ``custom``), for the truth.
    coverage
        What counts as the camera seeing a stretch of a side (the shelf heights come from the store).
    render, photometric
        Camera scene and image-degradation settings.
    """

    fps: float = 4.0
    write_bag: bool = True
    robot: RobotRunParams = field(default_factory=RobotRunParams)
    pose_noise: str = "typical"
    coverage: CoverageParams = field(default_factory=CoverageParams)
    render: RenderParams = field(default_factory=RenderParams)
    photometric: PhotometricParams = field(default_factory=PhotometricParams)

    def __post_init__(self) -> None:
        check(0 < self.fps <= 60, f"fps must be in (0, 60], got {self.fps}")


@dataclass(frozen=True, slots=True)
class RunPaths:
    """Where :func:`simulate_run` wrote the run."""

    route: Path
    bundle: Path
    bag: Path | None
    truth: Path
    frames: int
    duration_s: float
    completed: bool = True
    stop_reason: str | None = None
    unfilmed_sides: tuple[int, ...] = ()


_END = object()


def _tee(frames: Iterator[Frame], n: int, depth: int = 4) -> list[Iterator[Frame]]:
    """Split a frame stream for ``n`` consumers in other threads, each through a bounded queue.

    Unlike :func:`itertools.tee`, a slow consumer stalls the producer instead of buffering the whole video.
    """
    queues: list[queue.Queue[Any]] = [queue.Queue(maxsize=depth) for _ in range(n)]
    errors: list[BaseException] = []

    def produce() -> None:
        try:
            for f in frames:
                for q in queues:
                    q.put(f)
        except BaseException as exc:  # handed to the consumers, re-raised in the caller's thread
            errors.append(exc)
        finally:
            for q in queues:
                q.put(_END)

    threading.Thread(target=produce, daemon=True).start()

    def consume(q: queue.Queue[Any]) -> Iterator[Frame]:
        while (item := q.get()) is not _END:
            yield item
        if errors:
            raise errors[0]

    return [consume(q) for q in queues]


def simulate_run(
    store: Store,
    truth_path: str | Path,
    out_dir: str | Path,
    *,
    params: RunParams | None = None,
    camera: CameraModel | None = None,
    rng: np.random.Generator | int | None = 0,
    plan: PlanResult | None = None,
    progress: Callable[[int, int], None] = _noop,
) -> RunPaths:
    """Plan, drive and film a run of ``store``; write route, upload and the truth's run section.

    Parameters
    ----------
    store
        The generated store (its static map is what the planner and localization know).
    truth_path
        The store's ``truth.json``; its ``run`` section is filled in.
    out_dir
        Folder for ``route.json``, ``upload/`` (bundle) and ``upload_bag/`` (rosbag2 MCAP).
    params, camera
        Run settings and the robot's camera (default :class:`CameraModel`).
    rng
        Seed of everything random in the run (driving noise, localization, laser, image noise).
    plan
        The route to drive, if already planned on ``store.grid``; planned here otherwise.
    progress
        Called as ``progress(frames_done, frames_total)`` while rendering.
    """
    prm = params or RunParams()
    cam = camera or CameraModel()
    root = Path(out_dir)
    root.mkdir(parents=True, exist_ok=True)
    gen = np.random.default_rng(rng)
    drive_rng, render_rng = gen.spawn(2)
    plan = plan if plan is not None else plan_route(store.grid, rng=0)
    route_json, _ = write_route(plan.route, root / "route.json")
    obstacles = () if store.obstacle is None else (store.obstacle.footprint,)
    route = plan.route
    if obstacles:
        # the robot's navigation stack puts the box into its costmap once the laser sees it and re-plans the
        # drives between sides around it; the reactive controller does the rest
        route = retrace_route(plan, store.grid, rasterize_polygons(obstacles, store.grid.frame))
    run = drive_route(store.grid, route.waypoints, obstacles, prm.robot, drive_rng)
    if not run.truth.completed:
        log.warning("the simulated robot did not drive its whole route: %s", run.truth.stop_reason)
    t0, t1 = float(run.truth.stamps[0]), float(run.truth.stamps[-1])
    stamps = np.arange(t0, t1, 1.0 / prm.fps)
    true_poses, _ = run.true_track().interpolate_many(stamps)
    coverage = true_coverage(store, cam, true_poses, prm.coverage)
    unfilmed = [c.side_id for c in coverage if not c.filmed(prm.coverage.filmed_fraction)]
    if unfilmed:
        log.warning("the camera saw less than %.0f %% of side(s) %s", 100 * prm.coverage.filmed_fraction, unfilmed)
    frames = render_run(
        store, cam, true_poses, stamps, render_rng, params=prm.render, photometric=prm.photometric, progress=progress
    )
    bundle_dir, bag_dir = root / "upload", (root / "upload_bag" if prm.write_bag else None)
    if bag_dir is None:
        write_bundle(bundle_dir, frames, run.poses, run.scans, cam, prm.fps)
    else:
        a, b = _tee(frames, 2)
        failures: list[BaseException] = []

        def bag_writer() -> None:
            try:
                write_bag(bag_dir, b, run.poses, run.scans, cam)
            except BaseException as exc:  # re-raised below in this thread
                failures.append(exc)
                for _ in b:  # keep draining so the producer never blocks
                    pass

        t = threading.Thread(target=bag_writer, daemon=True)
        t.start()
        try:
            write_bundle(bundle_dir, a, run.poses, run.scans, cam, prm.fps)
        except BaseException:
            for _ in a:  # keep feeding the bag writer so its thread ends instead of blocking forever
                pass
            t.join()
            raise
        t.join()
        if failures:
            raise RetailmapError(f"{bag_dir}: writing the bag failed ({failures[0]})") from failures[0]
    doc = read_truth(truth_path)
    doc["run"] = {
        "route": route_json.name,
        "bundle": bundle_dir.name,
        "bag": None if bag_dir is None else bag_dir.name,
        "fps": prm.fps,
        "frames": len(stamps),
        "duration_s": round(t1 - t0, 3),
        **drive_document(run.truth, plan.route.waypoints),
        "pose_noise": prm.pose_noise,
        "coverage": coverage_document(coverage, prm.coverage.filmed_fraction),
        "trajectory": {
            "stamps": [round(float(s), 3) for s in run.truth.stamps],
            "poses": [[round(float(v), 4) for v in p] for p in run.truth.poses],
        },
    }
    write_truth(doc, truth_path)
    log.info("simulated run: %d frames over %.1f s", len(stamps), t1 - t0)
    return RunPaths(
        route_json,
        bundle_dir,
        bag_dir,
        Path(truth_path),
        len(stamps),
        t1 - t0,
        run.truth.completed,
        run.truth.stop_reason,
        tuple(unfilmed),
    )
