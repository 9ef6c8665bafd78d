"""Simulated laser: exact ranges in a hand-built room, obstacles not in the map, seeded noise."""

from __future__ import annotations

import math

import numpy as np
import pytest
from shapely.geometry import box

from retailmap.errors import ConfigError
from retailmap.geometry import GridFrame, Pose2D
from retailmap.maps import OccupancyGrid
from retailmap.sim.laser import LaserParams, LaserSimulator, scan_points, scan_run, simulate_scan

RES = 0.05


def room() -> OccupancyGrid:
    """A 10 m x 6 m room, 1-cell walls (inner faces at x = 0.05, 9.95 and y = 0.05, 5.95), a block at x 5..7, y 3..4."""
    h, w = 120, 200
    d = np.zeros((h, w), np.int8)
    d[0, :] = d[-1, :] = d[:, 0] = d[:, -1] = 100
    d[40:60, 100:140] = 100  # rows 40..59 -> y 3..4, cols 100..139 -> x 5..7
    d[100:110, 20:30] = -1  # unknown cells are transparent
    return OccupancyGrid(d, GridFrame(RES, Pose2D(0.0, 0.0, 0.0), h, w))


def beam(params: LaserParams, angle: float) -> int:
    return int(np.argmin(np.abs(params.angles - angle)))


def test_ranges_in_a_hand_built_room() -> None:
    """From (3, 2) facing +x: 6.95 m ahead, 3.95 m left, 1.95 m right, the block 2.31 m away along 30 deg."""
    p = LaserParams()
    r = LaserSimulator(room(), p).scan(Pose2D(3.0, 2.0, 0.0), noise=False)
    assert r[beam(p, 0.0)] == pytest.approx(6.95, abs=RES)
    assert r[beam(p, math.pi / 2)] == pytest.approx(3.95, abs=RES)
    assert r[beam(p, -math.pi / 2)] == pytest.approx(1.95, abs=RES)
    # along 30 deg the ray meets the block's left face x = 5 at y = 3.15: 2 / cos 30 = 2.309 m
    assert r[beam(p, math.pi / 6)] == pytest.approx(2.0 / math.cos(math.pi / 6), abs=RES)
    assert r.dtype == np.float32 and r.shape == p.angles.shape


def test_rotated_robot_and_block() -> None:
    """Facing +y from (6, 1): the block's lower face (y = 3) is 2.0 m ahead; facing -y the wall is 0.95 m away."""
    sim = LaserSimulator(room())
    p = sim.params
    r = sim.scan(Pose2D(6.0, 1.0, math.pi / 2), noise=False)
    assert r[beam(p, 0.0)] == pytest.approx(2.0, abs=RES)
    r2 = sim.scan(Pose2D(6.0, 1.0, -math.pi / 2), noise=False)
    assert r2[beam(p, 0.0)] == pytest.approx(0.95, abs=RES)


def test_extra_obstacle_and_mount() -> None:
    """A box not in the map is seen (exact polygon distance); a laser mounted 0.2 m forward sees it 0.2 m closer."""
    box_ = box(4.0, 1.8, 4.3, 2.2)
    p = LaserParams()
    r = simulate_scan(room(), Pose2D(3.0, 2.0, 0.0), p, [box_])
    assert r[beam(p, 0.0)] == pytest.approx(1.0, abs=0.05)  # noise sigma 1 cm
    fwd = LaserParams(mount_x=0.2, noise_sigma=0.0, dropout_prob=0.0)
    r2 = LaserSimulator(room(), fwd).scan(Pose2D(3.0, 2.0, 0.0), [np.array(box_.exterior.coords)])
    assert r2[beam(fwd, 0.0)] == pytest.approx(0.8, abs=1e-9)


def test_out_of_range_is_inf() -> None:
    """With a 2 m range limit the far wall is no return (inf)."""
    p = LaserParams(range_max=2.0)
    r = LaserSimulator(room(), p).scan(Pose2D(3.0, 2.0, 0.0), noise=False)
    assert math.isinf(r[beam(p, 0.0)]) and r[beam(p, -math.pi / 2)] == pytest.approx(1.95, abs=RES)


def test_noise_is_seeded() -> None:
    """Same seed -> same scan; different seeds differ; the noise has about the configured sigma."""
    sim = LaserSimulator(room(), LaserParams(dropout_prob=0.0))
    a = sim.scan(Pose2D(3.0, 2.0, 0.3), rng=5)
    b = sim.scan(Pose2D(3.0, 2.0, 0.3), rng=5)
    c = sim.scan(Pose2D(3.0, 2.0, 0.3), rng=6)
    exact = sim.scan(Pose2D(3.0, 2.0, 0.3), noise=False)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    assert float(np.std(a - exact)) == pytest.approx(0.01, rel=0.2)


def test_scan_points_and_scan_run() -> None:
    """Scan points lie on the walls; scan_run gives a ScanSet at the laser rate along a trajectory."""
    sim = LaserSimulator(room(), LaserParams(noise_sigma=0.0, dropout_prob=0.0))
    r = sim.scan(Pose2D(3.0, 2.0, 0.0), noise=False)
    pts = scan_points(sim.params.angles, r, sim.params.mount)
    np.testing.assert_allclose(pts[beam(sim.params, 0.0)], [6.95, 0.0], atol=RES)
    scans = scan_run(sim, [0.0, 1.0], [[3.0, 2.0, 0.0], [4.0, 2.0, 0.0]], rng=1)
    assert len(scans) == 11 and scans.ranges.shape == (11, sim.params.angles.size)
    assert scans.ranges[-1, beam(sim.params, 0.0)] == pytest.approx(5.95, abs=RES)


def test_params_are_validated() -> None:
    """Nonsense laser parameters are refused."""
    with pytest.raises(ConfigError):
        LaserParams(range_min=5.0, range_max=1.0)
    with pytest.raises(ConfigError):
        LaserParams(angle_increment=0.0)
