"""Track correction: a drifting, jumping pose track is pulled back to the truth; perfect poses stay perfect."""

from __future__ import annotations

import math

import numpy as np

from retailmap.localization import TrackParams, correct_track, pose_error
from retailmap.sim.laser import LaserSimulator, scan_run
from retailmap.upload.records import PoseTrack, ScanSet

from .test_icp import GRID


def truth_track() -> PoseTrack:
    """20 s along the aisle y = 4.5 from x = 1 to 8, then a turn toward +y, at 10 Hz."""
    t = np.arange(0.0, 20.0, 0.1)
    x = np.clip(1.0 + 0.4 * t, None, 8.0)
    yaw = np.where(t < 17.5, 0.0, (t - 17.5) * 0.5)
    return PoseTrack(t, np.stack([x, np.full_like(t, 4.5), yaw], axis=1))


TRUTH = truth_track()
SCANS: ScanSet = scan_run(LaserSimulator(GRID), TRUTH.stamps, TRUTH.poses, rng=3)


def harsh(track: PoseTrack, seed: int) -> PoseTrack:
    """A seeded drift (0.2 m, 3 deg, slowly varying) plus a 0.3 m jump at t = 8 s."""
    g = np.random.default_rng(seed)
    t = track.stamps
    phase = g.uniform(0, math.tau, 3)
    err = np.stack(
        [
            0.2 * np.sin(0.3 * t + phase[0]),
            0.2 * np.cos(0.25 * t + phase[1]),
            math.radians(3.0) * np.sin(0.2 * t + phase[2]),
        ],
        axis=1,
    )
    err[t >= 8.0] += np.array([0.3, -0.15, math.radians(2.0)])
    return PoseTrack(t, track.poses + err)


def test_harsh_error_reduced_more_than_threefold() -> None:
    """A 0.2-0.5 m drifting, jumping track comes back to a mean error at least 3x (in fact ~10x) smaller."""
    noisy = harsh(TRUTH, 1)
    before = pose_error(noisy, TRUTH).stats()
    fixed = correct_track(noisy, SCANS, GRID)
    after = pose_error(fixed.poses, TRUTH).stats()
    assert before["mean_m"] > 0.2
    assert after["mean_m"] < before["mean_m"] / 3 and after["mean_m"] < 0.03, (before, after)
    assert after["yaw_mean_deg"] < before["yaw_mean_deg"] / 3
    assert fixed.scans_matched > 0.9 * len(SCANS) and fixed.poses_corrected == len(noisy)


def test_perfect_poses_are_not_harmed() -> None:
    """Started from the true poses, the corrected track stays within 1.5 cm (mean 1 cm) of the truth."""
    fixed = correct_track(TRUTH, SCANS, GRID)
    err = pose_error(fixed.poses, TRUTH).stats()
    assert err["mean_m"] < 0.01 and err["max_m"] < 0.015, err


def test_scans_that_do_not_fit_leave_the_track_as_recorded() -> None:
    """Scans of another place (all rejected) leave every recorded pose unchanged and are counted."""
    rng = np.random.default_rng(0)
    junk = ScanSet(SCANS.stamps, SCANS.angles, rng.uniform(0.5, 1.0, SCANS.ranges.shape).astype(np.float32), 0.05, 20.0)
    noisy = harsh(TRUTH, 2)
    fixed = correct_track(noisy, junk, GRID, track=TrackParams(median_window=1, search_pause_s=1.0))
    assert fixed.scans_matched == 0 and sum(fixed.scans_rejected.values()) == len(SCANS)
    np.testing.assert_array_equal(fixed.poses.poses, noisy.poses)
    assert fixed.summary()["poses_corrected"] == 0
