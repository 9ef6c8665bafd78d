"""A whole simulated run: seeded, the estimate close to the truth, scans along the true path."""

from __future__ import annotations

import math

import numpy as np
from shapely.geometry import box

from retailmap.geometry import GridFrame, Pose2D
from retailmap.maps import OccupancyGrid
from retailmap.sim.controller import ControllerParams
from retailmap.sim.drive_truth import drive_document, waypoint_pass_rate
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


def test_a_blocked_corridor_stops_and_says_where_and_why() -> None:
    """A wall of boxes across the corridor: the drive is not completed; the events say stuck, where, heading where."""
    wp = np.stack([np.arange(0.8, 5.2, 0.1), np.full(44, 1.61)], axis=1)
    prm = RobotRunParams(controller=ControllerParams(max_duration_s=60.0, stuck_timeout_s=4.0))
    wall = [box(3.0, 1.0, 3.2, 2.95)]  # from the shelf to the upper wall
    run = drive_route(corridor(), wp, wall, prm, rng=0)
    assert not run.truth.completed
    kinds = {e.kind for e in run.truth.events}
    assert "stuck" in kinds
    first = run.truth.events[0]
    assert first.x < 3.0 - 0.2 and abs(first.y - 1.61) < 0.5  # stopped in front of the wall
    assert run.truth.stop_reason is not None and "stuck" in run.truth.stop_reason
    assert float(run.truth.poses[:, 0].max()) < 3.0 - 0.2  # and never drove through it
    doc = drive_document(run.truth, wp)
    assert doc["completed"] is False and doc["events"][0]["kind"] == "stuck"
    assert doc["waypoints_passed"] < 0.6


def test_time_limit_is_a_stop_not_a_completion() -> None:
    """A drive cut short by the time limit says completed false, 'time limit', and where the robot was."""
    wp = np.stack([np.arange(0.8, 5.2, 0.1), np.full(44, 1.61)], axis=1)
    prm = RobotRunParams(controller=ControllerParams(max_duration_s=4.0))
    run = drive_route(corridor(), wp, (), prm, rng=0)
    assert not run.truth.completed
    (event,) = run.truth.events
    assert event.kind == "time_limit" and event.target == (wp[-1, 0], wp[-1, 1])
    assert event.x == run.truth.poses[-1, 0] and "time limit" in (run.truth.stop_reason or "")


def test_waypoint_pass_rate() -> None:
    """Two of four waypoints within 0.35 m of a trajectory pose (poses are 5 cm apart at the control rate)."""
    traj = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])
    wp = np.array([[0.0, 0.3], [1.2, 0.1], [1.0, 0.5], [5.0, 0.0]])
    assert waypoint_pass_rate(wp, traj) == 0.5
