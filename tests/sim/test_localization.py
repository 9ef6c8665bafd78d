"""AMCL-like localization: seeded, bounded, slowly varying error."""

from __future__ import annotations

import math

import numpy as np

from retailmap.geometry import wrap_angle
from retailmap.sim.localization import LocalizationParams, estimate_poses


def truth() -> tuple[np.ndarray, np.ndarray]:
    t = np.arange(0.0, 300.0, 0.1)
    return t, np.stack([0.5 * t, np.sin(0.05 * t), wrap_angle(0.02 * t)], axis=1)


def test_same_seed_same_estimate() -> None:
    """The same seed gives the same estimate; another seed a different one."""
    t, p = truth()
    a = estimate_poses(t, p, rng=3)
    b = estimate_poses(t, p, rng=3)
    c = estimate_poses(t, p, rng=4)
    np.testing.assert_array_equal(a.poses, b.poses)
    assert not np.array_equal(a.poses, c.poses)


def test_error_is_bounded_and_realistic() -> None:
    """Position error stays within the bound (a few cm), yaw under 1.5 degrees, and is not zero."""
    t, p = truth()
    prm = LocalizationParams()
    est = estimate_poses(t, p, prm, rng=0)
    true_at = np.stack([np.interp(est.stamps, t, p[:, k]) for k in range(2)], axis=1)
    err = est.poses[:, :2] - true_at
    assert np.abs(err).max() <= prm.max_xy_error + 1e-12
    assert 0.005 < float(np.sqrt(np.mean(err**2))) < 0.05
    yaw_err = wrap_angle(est.poses[:, 2] - np.interp(est.stamps, t, np.unwrap(p[:, 2])))
    assert np.abs(yaw_err).max() <= prm.max_yaw_error + 1e-12 < math.radians(2)


def test_drift_is_slow() -> None:
    """Consecutive errors are strongly correlated (drift, not just white noise)."""
    t, p = truth()
    est = estimate_poses(t, p, LocalizationParams(jitter_xy_sigma=0.0), rng=1)
    ex = est.poses[:, 0] - np.interp(est.stamps, t, p[:, 0])
    assert float(np.corrcoef(ex[:-1], ex[1:])[0, 1]) > 0.95
    assert np.allclose(np.diff(est.stamps), 0.1)
