"""A whole simulated run: seeded, the estimate close to the truth, scans along the true path."""

from __future__ import annotations

import math

import numpy as np
from shapely.geometry import box

from retailmap.geometry import GridFrame, Pose2D
from retailmap.maps import OccupancyGrid
from retailmap.sim.controller import ControllerParams
from retailmap.sim.robot_run import RobotRunParams, drive_route


def corridor() -> OccupancyGrid:
    """A 6 m x 3 m room with a shelf along its lower half (y 0..1), the path 0.61 m above it."""
    h, w = 60, 120
    d = np.zeros((h, w), np.int8)
    d[0, :] = d[-1, :] = d[:, 0] = d[:, -1] = 100
    d[40:60, 20:100] = 100
    return OccupancyGrid(d, GridFrame(0.05, Pose2D(0.0, 0.0, 0.0), h, w))


def test_drive_route_is_seeded_and_consistent() -> None:
    """Same seed -> identical run; poses track the truth within the error bound; scans see the shelf at 0.61 m."""
    wp = np.stack([np.arange(0.8, 5.2, 0.1), np.full(44, 1.61)], axis=1)
    prm = RobotRunParams(controller=ControllerParams(max_duration_s=60.0))
    ob = [box(3.5, 2.3, 3.8, 2.6)]  # off the path: no detour needed
    a = drive_route(corridor(), wp, ob, prm, rng=7)
    b = drive_route(corridor(), wp, ob, prm, rng=7)
    assert a.truth.completed
    np.testing.assert_array_equal(a.poses.poses, b.poses.poses)
    np.testing.assert_array_equal(a.scans.ranges, b.scans.ranges)
    true_at, inside = a.true_track().interpolate_many(a.poses.stamps)
    assert inside.all()
    err = np.linalg.norm(a.poses.poses[:, :2] - true_at[:, :2], axis=1)
    assert err.max() <= math.sqrt(2) * prm.localization.max_xy_error + 1e-9
    right = -math.pi / 2  # the camera's bearing: the shelf face is 0.61 m to the right
    mid = float(a.scans.stamps[len(a.scans) // 2])
    r = a.scans.range_along(mid, right)
    assert r is not None and abs(r - 0.61) < 0.05
