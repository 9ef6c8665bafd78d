"""An AMCL-like pose estimate: the true trajectory plus slowly varying, bounded drift, jumps and white jitter.

AMCL's error on a good map is dominated by a slowly wandering bias (the particle cloud settles a few
centimetres off and drifts as the scan matches change) plus small frame-to-frame jitter. Both are modelled
per axis: the drift is an Ornstein-Uhlenbeck process (stationary standard deviation ``drift_*_sigma``,
correlation time ``drift_time_s``), clipped to ``max_*_error``; the jitter is white Gaussian noise. The estimate
is published at ``rate_hz`` like ``/amcl_pose``.

Two settings (:func:`pose_noise`): ``typical`` (a few centimetres, well under a degree: AMCL on a good map, the
default) and ``harsh`` (what real AMCL gives in long, self-similar aisles: 0.1-0.3 m of error that drifts
*along* the aisle, where the laser sees two parallel faces and little to pin the position along them, 2-5
degrees of heading error, and occasional jumps when the filter re-localizes, modelled as the drift state
re-drawn at Poisson times).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ..config import check
from ..errors import ConfigError
from ..geometry import wrap_angle
from ..upload.records import PoseTrack

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class LocalizationParams:
    """Error model of the pose estimate (defaults: a few centimetres and well under a degree, as AMCL).

    Parameters
    ----------
    rate_hz
        Publication rate of the estimate.
    drift_xy_sigma, drift_yaw_sigma
        Stationary standard deviation of the slow drift (m, rad).
    drift_time_s
        Correlation time of the drift (s).
    jitter_xy_sigma, jitter_yaw_sigma
        White noise per estimate (m, rad).
    max_xy_error, max_yaw_error
        Bounds of the total error per axis (m, rad).
    drift_along_sigma
        Extra drift along the direction of travel (m, same correlation time): the aisle's blind direction.
    jump_rate_hz
        Rate of re-localization jumps (1/s): at each, the drift is re-drawn from its stationary distribution.
    """

    rate_hz: float = 10.0
    drift_xy_sigma: float = 0.02
    drift_yaw_sigma: float = math.radians(0.4)
    drift_time_s: float = 20.0
    jitter_xy_sigma: float = 0.005
    jitter_yaw_sigma: float = math.radians(0.1)
    max_xy_error: float = 0.06
    max_yaw_error: float = math.radians(1.5)
    drift_along_sigma: float = 0.0
    jump_rate_hz: float = 0.0

    def __post_init__(self) -> None:
        check(self.rate_hz > 0, f"rate_hz must be > 0, got {self.rate_hz}")
        check(self.drift_time_s > 0, f"drift_time_s must be > 0, got {self.drift_time_s}")
        names = ("drift_xy_sigma", "drift_yaw_sigma", "jitter_xy_sigma", "jitter_yaw_sigma", "drift_along_sigma")
        check(0 <= self.jump_rate_hz < self.rate_hz, f"jump_rate_hz must be in [0, rate_hz), got {self.jump_rate_hz}")
        for name in names:
            check(getattr(self, name) >= 0, f"{name} must be >= 0, got {getattr(self, name)}")
        check(self.max_xy_error > 0 and self.max_yaw_error > 0, "max_xy_error and max_yaw_error must be > 0")


#: Names of the pose-noise settings of :func:`pose_noise`.
POSE_NOISE = ("typical", "harsh")


def pose_noise(name: str, **overrides: float) -> LocalizationParams:
    """Return the named pose-noise setting (``typical`` or ``harsh``, see the module notes), fields overridden.

    Raises
    ------
    ConfigError
        On an unknown name or an invalid override.
    """
    if name == "typical":
        base = LocalizationParams()
    elif name == "harsh":
        base = LocalizationParams(
            drift_xy_sigma=0.06,
            drift_along_sigma=0.16,
            drift_yaw_sigma=math.radians(3.5),
            drift_time_s=30.0,
            jitter_xy_sigma=0.01,
            jitter_yaw_sigma=math.radians(0.3),
            max_xy_error=0.3,
            max_yaw_error=math.radians(5.0),
            jump_rate_hz=1.0 / 45.0,
        )
    else:
        raise ConfigError(f"unknown pose noise {name!r} ({', '.join(POSE_NOISE)})")
    try:
        return dataclasses.replace(base, **overrides)
    except TypeError as exc:
        raise ConfigError(f"pose noise {name}: {exc}") from None


def _ou(
    n: int, dt: float, sigma: float, tau: float, rng: np.random.Generator, jumps: npt.NDArray[np.bool_] | None = None
) -> FloatArray:
    """Sample an Ornstein-Uhlenbeck path ``(n,)`` started from its stationary distribution.

    ``jumps`` ``(n,)`` marks steps where the state is re-drawn from the stationary distribution instead.

    Notes
    -----
    Exact discretization: ``e_{k+1} = a e_k + sqrt(1 - a^2) sigma w_k`` with ``a = exp(-dt / tau)``,
    ``w_k ~ N(0, 1)``, so ``Var(e_k) = sigma^2`` for every ``k`` (a jump keeps that variance too).
    """
    a = math.exp(-dt / tau)
    w = rng.standard_normal(n)
    out = np.empty(n)
    e = sigma * w[0]
    b = math.sqrt(1.0 - a * a) * sigma
    for k in range(n):
        if k:
            e = sigma * w[k] if jumps is not None and jumps[k] else a * e + b * w[k]
        out[k] = e
    return out


def estimate_poses(
    stamps: npt.ArrayLike,
    poses: npt.ArrayLike,
    params: LocalizationParams | None = None,
    rng: np.random.Generator | int | None = None,
) -> PoseTrack:
    """Simulate the localization estimate of a true trajectory.

    Parameters
    ----------
    stamps, poses
        The true trajectory: ``(N,)`` s and ``(N, 3)`` x, y, yaw.
    params
        Error model.
    rng
        Seed or generator; the same seed gives the same estimate.

    Returns
    -------
    PoseTrack
        Estimates at ``params.rate_hz`` over the trajectory's span (the true pose interpolated, plus error).
    """
    prm = params or LocalizationParams()
    truth = PoseTrack(np.asarray(stamps, dtype=np.float64), np.asarray(poses, dtype=np.float64))
    g = np.random.default_rng(rng)
    t0, t1 = truth.span
    dt = 1.0 / prm.rate_hz
    t = np.asarray(t0 + dt * np.arange(math.floor((t1 - t0) / dt + 1e-9) + 1), dtype=np.float64)
    true_at, _ = truth.interpolate_many(t)
    n = t.size
    jumps = g.random(n) < prm.jump_rate_hz * dt if prm.jump_rate_hz > 0 else None
    err = np.stack(
        [
            _ou(n, dt, prm.drift_xy_sigma, prm.drift_time_s, g, jumps) + g.normal(0.0, prm.jitter_xy_sigma, n),
            _ou(n, dt, prm.drift_xy_sigma, prm.drift_time_s, g, jumps) + g.normal(0.0, prm.jitter_xy_sigma, n),
            _ou(n, dt, prm.drift_yaw_sigma, prm.drift_time_s, g, jumps) + g.normal(0.0, prm.jitter_yaw_sigma, n),
        ],
        axis=1,
    )
    if prm.drift_along_sigma > 0:
        along = _ou(n, dt, prm.drift_along_sigma, prm.drift_time_s, g, jumps)
        err[:, 0] += along * np.cos(true_at[:, 2])
        err[:, 1] += along * np.sin(true_at[:, 2])
    # the position error is bounded in norm (so a harsh along-aisle drift is not cut to a square)
    norm = np.hypot(err[:, 0], err[:, 1])
    err[:, :2] *= np.minimum(1.0, prm.max_xy_error / np.maximum(norm, 1e-12))[:, None]
    err[:, 2] = np.clip(err[:, 2], -prm.max_yaw_error, prm.max_yaw_error)
    est = true_at + err
    est[:, 2] = wrap_angle(est[:, 2])
    return PoseTrack(t, est)
