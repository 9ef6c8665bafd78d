"""Scan-to-map registration: known offsets recovered on a synthetic store, perfect poses kept, bad fits refused."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from retailmap.errors import ConfigError
from retailmap.geometry import GridFrame, Pose2D
from retailmap.localization import ScanMatchParams, match_scan, scan_points, wall_model
from retailmap.maps import OccupancyGrid
from retailmap.sim.laser import LaserParams, LaserSimulator

RES = 0.05


def store_like() -> OccupancyGrid:
    """A 12 m x 8 m room with walls and three shelf blocks of different sizes (aisles >= 1.5 m)."""
    h, w = 160, 240
    d = np.zeros((h, w), np.int8)
    d[:2, :] = d[-2:, :] = d[:, :2] = d[:, -2:] = 100
    d[30:50, 40:160] = 100  # y 5.5..6.5, x 2..8
    d[90:110, 40:120] = 100  # y 2.5..3.5, x 2..6
    d[80:130, 180:200] = 100  # y 1.5..4, x 9..10
    return OccupancyGrid(d, GridFrame(RES, Pose2D(0.0, 0.0, 0.0), h, w))


GRID = store_like()
MODEL = wall_model(GRID)
LASER = LaserSimulator(GRID, LaserParams())
TRUE = Pose2D(4.0, 4.5, 0.3)


def points_at(pose: Pose2D, seed: int = 0) -> np.ndarray:
    p = LASER.params
    r = LASER.scan(pose, rng=seed)
    return scan_points(r, p.angles, p.mount, p.range_min, 12.0, 2)


PTS = points_at(TRUE)


def error(a: Pose2D, b: Pose2D) -> tuple[float, float]:
    return math.hypot(a.x - b.x, a.y - b.y), abs(math.remainder(a.yaw - b.yaw, math.tau))


def test_wall_model_normals_point_across_walls() -> None:
    """Boundary cells of a straight wall have normals across it (|n . along| small)."""
    on_long_wall = (np.abs(MODEL.points[:, 1] - 6.5) < 1e-6) & (MODEL.points[:, 0] > 3) & (MODEL.points[:, 0] < 7)
    assert on_long_wall.sum() > 50
    assert np.all(np.abs(MODEL.normals[on_long_wall, 0]) < 0.05)
    assert np.allclose(np.hypot(*MODEL.normals.T), 1.0)


@settings(max_examples=25, deadline=None)
@given(
    dx=st.floats(-0.3, 0.3),
    dy=st.floats(-0.3, 0.3),
    dyaw=st.floats(-math.radians(5), math.radians(5)),
)
def test_known_offsets_are_recovered(dx: float, dy: float, dyaw: float) -> None:
    """From any start within 0.3 m / 5 deg of the truth the fit returns to within 4 cm and 0.3 deg.

    4 cm, not 2: at the edge of this box (e.g. dx = 0.284, dy = 0, dyaw = -3 deg, found by hypothesis) the fit ends
    3.1 cm off, where this scan pins x only weakly and the prior on the change from the start holds it back.
    The typical case is tighter: see :func:`test_offsets_on_a_grid_are_recovered_tightly`.
    """
    m = match_scan(MODEL, PTS, Pose2D(TRUE.x + dx, TRUE.y + dy, TRUE.yaw + dyaw))
    assert m.accepted, m
    dp, da = error(m.pose, TRUE)
    assert dp < 0.04 and da < math.radians(0.3), (m, dp, math.degrees(da))


def test_offsets_on_a_grid_are_recovered_tightly() -> None:
    """Over a grid of 5 x 5 x 3 starts within 0.3 m / 5 deg, the median error is under 5 mm and at least 95 %
    of the fits end within 2 cm."""
    errs = []
    for dx in np.linspace(-0.3, 0.3, 5):
        for dy in np.linspace(-0.3, 0.3, 5):
            for dyaw in np.radians([-5.0, 0.0, 5.0]):
                m = match_scan(MODEL, PTS, Pose2D(TRUE.x + dx, TRUE.y + dy, TRUE.yaw + dyaw))
                assert m.accepted, m
                errs.append(error(m.pose, TRUE)[0])
    assert np.median(errs) < 0.005
    assert np.mean(np.asarray(errs) < 0.02) >= 0.95


def test_perfect_pose_is_not_harmed() -> None:
    """Started at the true pose, scans at several places move it by under 1.5 cm and 0.2 deg."""
    for k, pose in enumerate([TRUE, Pose2D(1.0, 1.0, 1.2), Pose2D(8.5, 4.5, -2.0), Pose2D(10.8, 6.0, 2.9)]):
        m = match_scan(MODEL, points_at(pose, k), pose)
        assert m.accepted and m.inlier_fraction > 0.9
        dp, da = error(m.pose, pose)
        assert dp < 0.015 and da < math.radians(0.2), (pose, m)


def test_unmatched_scan_is_rejected_and_pose_kept() -> None:
    """A scan from another place (random points) is refused; the recorded pose is returned unchanged."""
    junk = np.random.default_rng(1).uniform(-6, 6, size=(300, 2))
    guess = Pose2D(4.2, 4.4, 0.25)
    m = match_scan(MODEL, junk, guess)
    assert not m.accepted and m.reason in {"few_inliers", "large_correction"}
    assert m.pose == guess
    few = match_scan(MODEL, PTS[:10], guess)
    assert not few.accepted and few.reason == "too_few_points" and few.pose == guess


def test_offset_beyond_the_limit_is_rejected() -> None:
    """A correction larger than max_correction_m is refused even if the fit converges."""
    m = match_scan(MODEL, PTS, Pose2D(TRUE.x + 0.25, TRUE.y, TRUE.yaw), ScanMatchParams(max_correction_m=0.1))
    assert not m.accepted and m.reason == "large_correction"


def test_params_are_validated() -> None:
    """Nonsense settings are refused."""
    with pytest.raises(ConfigError):
        ScanMatchParams(final_correspondence_m=2.0, start_correspondence_m=1.0)
    with pytest.raises(ConfigError):
        ScanMatchParams(beam_stride=0)
