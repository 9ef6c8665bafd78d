"""Reactive controller: follows a corridor path through every waypoint, drives around a box not in the map."""

from __future__ import annotations

import math

import numpy as np
import pytest
from shapely.geometry import Point, box

from retailmap.errors import ConfigError
from retailmap.geometry import GridFrame, Pose2D
from retailmap.maps import OccupancyGrid
from retailmap.sim.controller import ControllerParams, follow_path
from retailmap.sim.laser import LaserSimulator
from retailmap.sim.sensing import laser_sensor
from retailmap.sim.steering import free_distances

Y = 1.5 + 0.61  # the path runs 0.61 m (2 ft) from the lower shelf face


def aisle() -> LaserSimulator:
    """A 12 m x 4 m room with two shelves leaving a 1.6 m aisle between y = 1.5 and y = 3.1."""
    h, w, res = 80, 240, 0.05
    d = np.zeros((h, w), np.int8)
    d[0, :] = d[-1, :] = d[:, 0] = d[:, -1] = 100
    d[50:80, 40:200] = 100
    d[0:18, 40:200] = 100
    return LaserSimulator(OccupancyGrid(d, GridFrame(res, Pose2D(0.0, 0.0, 0.0), h, w)))


def path() -> np.ndarray:
    """Waypoints every 0.1 m along the aisle, then a 90 degree corner down to the aisle's end, final yaw -pi/2."""
    along = np.stack([np.arange(1.0, 11.0, 0.1), np.full(100, Y), np.zeros(100)], axis=1)
    down = np.array([[11.0, Y - 0.5, -math.pi / 2], [11.0, Y - 1.0, -math.pi / 2]])
    return np.concatenate([along, down])


def test_reaches_every_waypoint_in_a_corridor() -> None:
    """Without obstacles the robot passes within 5 cm of every waypoint, turns the corner and ends aligned."""
    prm = ControllerParams(max_duration_s=120.0)
    traj = follow_path(path(), laser_sensor(aisle()), prm)
    assert traj.completed
    wp = path()
    miss = np.array([np.min(np.linalg.norm(traj.poses[:, :2] - p[:2], axis=1)) for p in wp])
    assert miss.max() < 0.05
    assert float(traj.poses[-1, 2]) == pytest.approx(-math.pi / 2, abs=prm.yaw_tolerance_rad)
    np.testing.assert_allclose(np.diff(traj.stamps), 1.0 / prm.control_rate_hz)
    speed = np.linalg.norm(np.diff(traj.poses[:, :2], axis=0), axis=1) * prm.control_rate_hz
    assert speed.max() <= prm.max_speed + 1e-9
    # 10.5 m at 0.5 m/s plus the corner: not much slower than driving straight
    assert traj.stamps[-1] < 1.4 * (10.0 + 1.0) / prm.max_speed


def test_goes_around_a_box_on_the_path_and_returns() -> None:
    """A 1 sq ft box on the path: the robot never enters its inflated footprint, and is back on the path after."""
    ob = box(6.0 - 0.15, Y - 0.15, 6.0 + 0.15, Y + 0.15)
    prm = ControllerParams(max_duration_s=120.0)
    traj = follow_path(path(), laser_sensor(aisle(), [ob]), prm)
    assert traj.completed
    xy = traj.poses[:, :2]
    clearance = np.array([ob.distance(Point(p)) for p in xy])
    assert clearance.min() >= prm.robot_radius
    assert np.abs(xy[:, 1] - Y).max() > 0.3  # it did deviate
    after = (xy[:, 0] > 8.0) & (xy[:, 0] < 10.9)
    assert np.abs(xy[after, 1] - Y).max() < 0.05  # and came back
    before = xy[:, 0] < 3.0  # the box is seen within the 2.5 m horizon, not earlier
    assert np.abs(xy[before, 1] - Y).max() < 1e-6
    # along the shelves (x 2..10) they stay outside the robot's footprint
    ys = xy[(xy[:, 0] > 2.0 - prm.robot_radius) & (xy[:, 0] < 10.0 + prm.robot_radius), 1]
    assert ys.min() - 1.5 > prm.robot_radius and 3.1 - ys.max() > prm.robot_radius


def test_deterministic() -> None:
    """The controller is deterministic: the same inputs give the same trajectory."""
    prm = ControllerParams(max_duration_s=60.0)
    short = path()[:40]
    a = follow_path(short, laser_sensor(aisle()), prm)
    b = follow_path(short, laser_sensor(aisle()), prm)
    np.testing.assert_array_equal(a.poses, b.poses)


def test_free_distances_against_one_point() -> None:
    """A point 1 m ahead, inflated by 0.3 m, blocks heading 0 at 0.7 m and leaves heading 90 deg free."""
    d = free_distances(np.array([[1.0, 0.0]]), np.array([0.0, math.pi / 2]), 0.3, 2.0)
    np.testing.assert_allclose(d, [0.7, 2.0])


def test_params_are_validated() -> None:
    """A zero speed or a negative radius is refused."""
    with pytest.raises(ConfigError):
        ControllerParams(max_speed=0.0)
    with pytest.raises(ConfigError):
        ControllerParams(robot_radius=-1.0)
