"""The robot run: drive a planned route with the reactive controller, then localize and scan along it.

The controller steers on a local costmap (:mod:`.costmap`: the map's obstacles and the box, within 3 m), as a
navigation stack does; the recorded scans are ray-cast.

Ties :mod:`.controller`, :mod:`.localization` and :mod:`.laser` together with one seed. The camera frames are
rendered afterwards from the *true* trajectory (the renderer's job); the upload gets the *estimated* poses,
the scans and the frames (:func:`retailmap.upload.write_bundle` / :func:`retailmap.upload.write_bag`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from ..maps import OccupancyGrid
from ..upload.records import PoseTrack, ScanSet
from .controller import ControllerParams, Trajectory, follow_path
from .laser import LaserParams, LaserSimulator, Obstacle, scan_run
from .localization import LocalizationParams, estimate_poses
from .sensing import costmap_sensor


@dataclass(frozen=True, slots=True)
class RobotRunParams:
    """Settings of a simulated run: controller, laser and localization error model."""

    controller: ControllerParams = field(default_factory=ControllerParams)
    laser: LaserParams = field(default_factory=LaserParams)
    localization: LocalizationParams = field(default_factory=LocalizationParams)


@dataclass(frozen=True, slots=True)
class RobotRun:
    """A simulated run: the true trajectory (for truth and rendering), the pose estimate and the scans."""

    truth: Trajectory
    poses: PoseTrack
    scans: ScanSet

    def true_track(self) -> PoseTrack:
        """Return the true trajectory as a :class:`PoseTrack` (to interpolate the true pose at a frame time)."""
        return PoseTrack(self.truth.stamps, self.truth.poses)


def drive_route(
    grid: OccupancyGrid,
    waypoints: npt.ArrayLike,
    extra_obstacles: Sequence[Obstacle] = (),
    params: RobotRunParams | None = None,
    rng: np.random.Generator | int | None = None,
    *,
    t0: float = 0.0,
) -> RobotRun:
    """Drive ``waypoints`` on ``grid`` around ``extra_obstacles``; localize and scan along the way.

    Parameters
    ----------
    grid
        The store map (the laser sees its occupied cells).
    waypoints
        ``(K, 2)`` or ``(K, 3)`` route waypoints (x, y[, yaw]) in map metres, in driving order.
    extra_obstacles
        Obstacles not in the map (the movable box), shapely polygons or ``(K, 2)`` corners.
    params
        Controller, laser and localization settings.
    rng
        One seed for the whole run (localization noise, laser noise); the same seed gives the same run.
    t0
        Time of the first pose (s).

    Returns
    -------
    RobotRun
        The true trajectory at the control rate, the pose estimate at its rate, scans at the laser rate.
    """
    prm = params or RobotRunParams()
    g = np.random.default_rng(rng)
    loc_rng, laser_rng = g.spawn(2)
    laser = LaserSimulator(grid, prm.laser)
    truth = follow_path(waypoints, costmap_sensor(grid, extra_obstacles), prm.controller, t0=t0)
    poses = estimate_poses(truth.stamps, truth.poses, prm.localization, loc_rng)
    scans = scan_run(laser, truth.stamps, truth.poses, extra_obstacles, laser_rng)
    return RobotRun(truth, poses, scans)
