"""AMCL-like localization: seeded, bounded, slowly varying error."""

from __future__ import annotations

import math

import numpy as np
import pytest

from retailmap.errors import ConfigError
from retailmap.geometry import wrap_angle
from retailmap.sim.localization import LocalizationParams, estimate_poses, pose_noise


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


def _errors(prm: LocalizationParams, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Position error ``(N, 2)``, yaw error ``(N,)`` and the true heading ``(N,)`` at the estimate times."""
    t, p = truth()
    est = estimate_poses(t, p, prm, rng=seed)
    true_at = np.stack([np.interp(est.stamps, t, p[:, k]) for k in range(2)], axis=1)
    yaw_true = np.interp(est.stamps, t, np.unwrap(p[:, 2]))
    return est.poses[:, :2] - true_at, wrap_angle(est.poses[:, 2] - yaw_true), yaw_true


def test_harsh_noise_is_as_bad_as_real_amcl() -> None:
    """Harsh: 0.1-0.3 m position error (bounded at 0.3 m), mostly along the travel, 2-5 deg heading error, jumps."""
    prm = pose_noise("harsh")
    errs = [_errors(prm, seed) for seed in range(4)]
    pos = np.concatenate([np.hypot(*e[0].T) for e in errs])
    yaw = np.concatenate([np.abs(e[1]) for e in errs])
    assert pos.max() <= 0.3 + 1e-9
    assert 0.1 <= float(np.median(pos)) <= 0.3 and float(np.percentile(pos, 90)) > 0.2
    assert math.radians(1.5) <= float(np.median(yaw)) and float(np.percentile(yaw, 90)) >= math.radians(3.0)
    assert yaw.max() <= math.radians(5.0) + 1e-12
    # the error runs along the robot's heading (the aisle) more than across it
    along, across = [], []
    for e, _, heading in errs:
        u = np.stack([np.cos(heading), np.sin(heading)], axis=1)
        along.append(np.sum(e * u, axis=1))
        across.append(u[:, 0] * e[:, 1] - u[:, 1] * e[:, 0])
    assert float(np.std(np.concatenate(along))) > 1.8 * float(np.std(np.concatenate(across)))
    e = errs[0][0]
    # re-localization jumps: steps between consecutive estimates far beyond the drift's and jitter's
    step = np.hypot(*np.diff(e, axis=0).T)
    typical_step = np.hypot(*np.diff(_errors(LocalizationParams(), 0)[0], axis=0).T)
    assert int(np.sum(step > 0.1)) >= 3 and float(typical_step.max()) < 0.05


def test_pose_noise_settings() -> None:
    """'typical' is the default model, 'harsh' differs, overrides apply, unknown names and bad values are refused."""
    assert pose_noise("typical") == LocalizationParams()
    assert pose_noise("harsh") != LocalizationParams()
    assert pose_noise("harsh", jump_rate_hz=0.0).jump_rate_hz == 0.0
    for bad in (lambda: pose_noise("awful"), lambda: pose_noise("typical", jump_rate_hz=-1.0)):
        with pytest.raises(ConfigError):
            bad()
    with pytest.raises(ConfigError):
        pose_noise("typical", no_such_field=1.0)
