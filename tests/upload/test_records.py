"""Upload records: SE(2) pose interpolation and robust laser ranges."""

from __future__ import annotations

import math

import numpy as np
import pytest

from retailmap.geometry import Pose2D
from retailmap.upload.records import PoseTrack, ScanSet


def test_interpolate_midpoint_and_yaw_across_pi() -> None:
    """Half-way between yaw 3.0 and -3.0 is pi (the short way), positions average; outside the span: None."""
    track = PoseTrack(np.array([1.0, 2.0]), np.array([[0.0, 0.0, 3.0], [2.0, 4.0, -3.0]]))
    p = track.interpolate(1.5)
    assert p is not None
    assert (p.x, p.y) == pytest.approx((1.0, 2.0))
    assert abs(abs(p.yaw) - math.pi) < 1e-9
    assert track.interpolate(0.99) is None and track.interpolate(2.01) is None
    assert track.interpolate(2.0) == Pose2D(2.0, 4.0, -3.0)


def test_interpolate_many_matches_interpolate() -> None:
    """The vectorized interpolation equals the scalar one, NaN outside the span."""
    rng = np.random.default_rng(1)
    t = np.cumsum(rng.random(30) + 0.01)
    track = PoseTrack(t, np.column_stack([rng.random(30), rng.random(30), rng.uniform(-3, 3, 30)]))
    q = np.concatenate([[t[0] - 1], rng.uniform(t[0], t[-1], 50), [t[-1]]])
    many, inside = track.interpolate_many(q)
    assert inside.tolist() == [False] + [True] * 51
    for row, tq in zip(many[1:], q[1:], strict=True):
        p = track.interpolate(float(tq))
        assert p is not None
        np.testing.assert_allclose(row, p, atol=1e-12)


def test_pose_track_rejects_backwards_stamps() -> None:
    """A pose track whose stamps decrease is refused."""
    with pytest.raises(ValueError, match="backwards at row 2"):
        PoseTrack(np.array([0.0, 1.0, 0.5]), np.zeros((3, 3)))


def _scans(bad: list[float]) -> ScanSet:
    ranges = np.full((3, 181), 2.0, dtype=np.float32)
    ranges[1, 88 : 88 + len(bad)] = bad  # beams around -2 degrees .. near 0
    return ScanSet.from_increment([0.0, 0.1, 0.2], -math.pi / 2, math.pi / 180, ranges, 0.05, 10.0)


def test_range_along_ignores_a_few_bad_beams() -> None:
    """inf, NaN, out-of-range and one spurious return inside the window do not change the median range."""
    scans = _scans([math.inf, math.nan, 0.01, 30.0, 0.7])
    assert scans.range_along(0.1, 0.0, window=math.radians(5)) == pytest.approx(2.0)


def test_range_along_picks_the_nearest_scan_and_refuses_far_times() -> None:
    """The scan nearest in time is used; a time further than max_dt from every scan gives None."""
    scans = _scans([5.0] * 7)
    assert scans.nearest(0.12) == 1
    assert scans.range_along(0.12, 0.0, window=math.radians(2)) == pytest.approx(5.0)
    assert scans.range_along(0.2, 0.0) == pytest.approx(2.0)
    assert scans.range_along(3.0, 0.0, max_dt=0.25) is None


def test_range_along_outside_the_field_of_view_or_all_bad() -> None:
    """A direction outside the beams, or a window of only bad beams, gives None."""
    scans = _scans([math.inf] * 11)
    assert scans.range_along(0.0, math.pi) is None
    assert scans.range_along(0.1, math.radians(3), window=math.radians(2)) is None
