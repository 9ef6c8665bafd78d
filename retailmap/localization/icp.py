"""Scan-to-map registration of one laser scan: robust point-to-line ICP over a KD-tree of the map's walls.

A scan is registered by Gauss-Newton on the robust point-to-line distances of its returns to the nearest wall
points (:mod:`retailmap.localization.walls`), with a shrinking correspondence radius, from a start pose (the
recorded one, or the recorded one plus the previous scan's correction). If that fit fails, a coarse
correlative search around the recorded pose (:mod:`retailmap.localization.search`) gives a new start. A fit
that stays poor (few inliers) or moves the pose too far from the recorded one is rejected and the recorded
pose kept.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ..config import check
from ..geometry import Pose2D, transform_points, wrap_angle
from .search import correlative_search
from .walls import WallModel

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class ScanMatchParams:
    """Settings of scan-to-map registration (TOML table ``[scan_match]``).

    Attributes
    ----------
    enabled
        Correct the recorded poses before projection (``false``: use them as recorded).
    max_range_m
        Returns further than this are not matched (m).
    beam_stride
        Every ``beam_stride``-th beam is used.
    max_iterations
        Gauss-Newton iterations per fit.
    start_correspondence_m, final_correspondence_m
        The correspondence radius shrinks by ``radius_decay`` per iteration from the first to the second (m).
    radius_decay
        Factor of the radius per iteration.
    robust_scale_m
        Scale ``c`` of the Cauchy weight ``1 / (1 + (r / c)^2)`` of a residual ``r`` (m).
    point_weight
        Weight of the point-to-point term beside the point-to-line term (keeps corners and short walls stable).
    prior_xy_m, prior_yaw_rad
        Standard deviation of the prior on the correction: along directions the scan cannot observe (a
        featureless corridor) the start pose is kept.
    inlier_m
        A return within this distance of a wall after the fit is an inlier (m).
    min_points
        Fewest usable returns for a match.
    min_inlier_fraction
        A fit with fewer inliers among its returns is rejected.
    good_inlier_fraction
        A fit with at least this many inliers is taken at once; a weaker one (perhaps a local minimum) is
        compared with the fits from the other starts and the coarse search, and the best is taken.
    max_correction_m, max_correction_rad
        A fit that moves the pose further than this from the recorded one is rejected.
    search_xy_m, search_xy_step_m, search_yaw_rad, search_yaw_step_rad
        The coarse search grid around the recorded pose, tried when ICP fails (``search_xy_m = 0`` and
        ``search_yaw_rad = 0``: no search).
    """

    enabled: bool = True
    max_range_m: float = 12.0
    beam_stride: int = 2
    max_iterations: int = 20
    start_correspondence_m: float = 0.6
    final_correspondence_m: float = 0.15
    radius_decay: float = 0.7
    robust_scale_m: float = 0.05
    point_weight: float = 0.1
    prior_xy_m: float = 1.0
    prior_yaw_rad: float = math.radians(20.0)
    inlier_m: float = 0.06
    min_points: int = 40
    min_inlier_fraction: float = 0.6
    good_inlier_fraction: float = 0.9
    max_correction_m: float = 1.0
    max_correction_rad: float = math.radians(12.0)
    search_xy_m: float = 0.6
    search_xy_step_m: float = 0.1
    search_yaw_rad: float = math.radians(8.0)
    search_yaw_step_rad: float = math.radians(1.0)

    def __post_init__(self) -> None:
        check(self.max_range_m > 0, f"max_range_m must be > 0, got {self.max_range_m}")
        check(self.beam_stride >= 1, f"beam_stride must be >= 1, got {self.beam_stride}")
        check(self.max_iterations >= 1, f"max_iterations must be >= 1, got {self.max_iterations}")
        check(
            0 < self.final_correspondence_m <= self.start_correspondence_m,
            "need 0 < final_correspondence_m <= start_correspondence_m",
        )
        check(0 < self.radius_decay <= 1, f"radius_decay must be in (0, 1], got {self.radius_decay}")
        for name in ("robust_scale_m", "prior_xy_m", "prior_yaw_rad", "inlier_m"):
            check(getattr(self, name) > 0, f"{name} must be > 0, got {getattr(self, name)}")
        check(self.point_weight >= 0, f"point_weight must be >= 0, got {self.point_weight}")
        check(self.min_points >= 3, f"min_points must be >= 3, got {self.min_points}")
        check(
            0 <= self.min_inlier_fraction <= self.good_inlier_fraction <= 1,
            "need 0 <= min_inlier_fraction <= good_inlier_fraction <= 1",
        )
        check(self.max_correction_m > 0 and self.max_correction_rad > 0, "max_correction_* must be > 0")
        check(self.search_xy_m >= 0 and self.search_yaw_rad >= 0, "search_xy_m and search_yaw_rad must be >= 0")
        check(self.search_xy_step_m > 0 and self.search_yaw_step_rad > 0, "search steps must be > 0")


@dataclass(frozen=True, slots=True)
class ScanMatch:
    """The result of registering one scan.

    Attributes
    ----------
    pose
        The registered pose when ``accepted``, else the recorded one.
    accepted
        Whether the fit passed the checks.
    reason
        Why it was rejected (``""`` when accepted): ``too_few_points``, ``few_inliers``, ``large_correction``.
    inlier_fraction
        Fraction of the used returns within ``inlier_m`` of a wall after the fit.
    points
        Number of returns used.
    searched
        Whether the coarse search was needed.
    """

    pose: Pose2D
    accepted: bool
    reason: str
    inlier_fraction: float
    points: int
    searched: bool = False


def _icp(model: WallModel, points: FloatArray, start: Pose2D, prm: ScanMatchParams) -> Pose2D:
    """Gauss-Newton fit from ``start`` (see :func:`match_scan` for the equations)."""
    t0 = np.array([start.x, start.y, start.yaw])
    pose = t0.copy()
    prior = np.diag([prm.prior_xy_m**-2, prm.prior_xy_m**-2, prm.prior_yaw_rad**-2])
    sigma2 = prm.robust_scale_m**2
    radius = prm.start_correspondence_m
    for _ in range(prm.max_iterations):
        c, s = math.cos(pose[2]), math.sin(pose[2])
        w = points @ np.array([[c, s], [-s, c]]) + pose[:2]
        dist, idx = model.tree.query(w, distance_upper_bound=radius)
        ok = np.isfinite(dist)
        if ok.sum() < prm.min_points:
            break
        wk, nk = w[ok], model.normals[idx[ok]]
        diff = wk - model.points[idx[ok]]
        arm = wk - pose[:2]
        jw = np.stack([-arm[:, 1], arm[:, 0]], axis=1)
        r_line = np.einsum("ij,ij->i", nk, diff)
        j_line = np.column_stack([nk, np.einsum("ij,ij->i", nk, jw)])
        cw = 1.0 / (1.0 + r_line**2 / sigma2)
        h = (j_line * cw[:, None]).T @ j_line
        g = j_line.T @ (cw * r_line)
        if prm.point_weight > 0:
            # point-to-point rows [1, 0, jw_x] and [0, 1, jw_y] of every return
            pw = prm.point_weight / (1.0 + np.einsum("ij,ij->i", diff, diff) / sigma2)
            j_pt = np.stack(
                [
                    np.column_stack([np.ones_like(pw), np.zeros_like(pw), jw[:, 0]]),
                    np.column_stack([np.zeros_like(pw), np.ones_like(pw), jw[:, 1]]),
                ],
                axis=1,
            )  # (K, 2, 3)
            h += np.einsum("k,kai,kaj->ij", pw, j_pt, j_pt)
            g += np.einsum("k,kai,ka->i", pw, j_pt, diff)
        dev = pose - t0
        dev[2] = float(wrap_angle(dev[2]))
        delta = -np.linalg.solve(h / sigma2 + prior, g / sigma2 + prior @ dev)
        pose += delta
        converged = math.hypot(delta[0], delta[1]) < 1e-4 and abs(delta[2]) < 1e-5
        if converged and radius <= prm.final_correspondence_m:
            break
        radius = max(prm.final_correspondence_m, radius * prm.radius_decay)
    return Pose2D(float(pose[0]), float(pose[1]), float(wrap_angle(pose[2])))


def _inliers(model: WallModel, points: FloatArray, pose: Pose2D, tol: float) -> float:
    d, _ = model.tree.query(transform_points(pose, points), distance_upper_bound=tol)
    return float(np.isfinite(d).mean())


def match_scan(
    model: WallModel,
    points: FloatArray,
    guess: Pose2D,
    params: ScanMatchParams | None = None,
    start: Pose2D | None = None,
) -> ScanMatch:
    """Register scan ``points`` (on base_link) to the map near the recorded pose ``guess``.

    Parameters
    ----------
    model
        The map's walls (:func:`~retailmap.localization.walls.wall_model`).
    points
        ``(K, 2)`` returns on base_link (:func:`~retailmap.localization.walls.scan_points`).
    guess
        The recorded pose; corrections are limited relative to it.
    params
        Settings.
    start
        Where ICP starts first (default ``guess``), e.g. ``guess`` plus the previous scan's correction.

    Returns
    -------
    ScanMatch
        The registered pose, or the recorded one with the reason it was rejected.

    Notes
    -----
    With the pose ``T = (x, y, theta)``, a return ``b`` lands at ``w = R(theta) b + t``; its nearest wall point
    ``q`` with normal ``n`` gives the residual ``r = n . (w - q)`` and Jacobian ``[n_x, n_y, n . J w]`` where
    ``J w = (-(w_y - t_y), w_x - t_x)`` is the derivative of ``R(theta) b``. Each Gauss-Newton step solves
    ``(sum_i c_i J_i^T J_i / s^2 + P) delta = -(sum_i c_i J_i^T r_i / s^2 + P (T - T_0))`` with Cauchy weights
    ``c_i = 1 / (1 + r_i^2 / s^2)`` (``s = robust_scale_m``), a point-to-point term of weight ``point_weight``
    and the prior ``P`` on the change from the start ``T_0``. Starts are tried in order (``start``, ``guess``,
    the coarse search's best pose); the first fit with ``good_inlier_fraction`` inliers and a small enough
    correction wins, else the acceptable fit with most inliers.
    """
    prm = params or ScanMatchParams()
    n = len(points)
    if n < prm.min_points or len(model.points) < 3:
        return ScanMatch(guess, False, "too_few_points", 0.0, n)
    starts: list[Pose2D] = [guess] if start is None else [start, guess]
    reason, best_in = "few_inliers", 0.0
    best: ScanMatch | None = None
    searched = False
    while True:
        for s0 in starts:
            found = _icp(model, points, s0, prm)
            inl = _inliers(model, points, found, prm.inlier_m)
            best_in = max(best_in, inl)
            moved = math.hypot(found.x - guess.x, found.y - guess.y)
            turned = abs(float(wrap_angle(found.yaw - guess.yaw)))
            if inl < prm.min_inlier_fraction:
                reason = "few_inliers"
            elif moved > prm.max_correction_m or turned > prm.max_correction_rad:
                reason = "large_correction"
            elif inl >= prm.good_inlier_fraction:
                return ScanMatch(found, True, "", inl, n, searched)
            elif best is None or inl > best.inlier_fraction:
                best = ScanMatch(found, True, "", inl, n, searched)
        if searched or (prm.search_xy_m == 0 and prm.search_yaw_rad == 0):
            return best if best is not None else ScanMatch(guess, False, reason, best_in, n, searched)
        searched = True
        coarse, _ = correlative_search(
            model,
            points,
            guess,
            prm.search_xy_m,
            prm.search_xy_step_m,
            prm.search_yaw_rad,
            prm.search_yaw_step_rad,
            2.0 * prm.inlier_m,
        )
        starts = [coarse]
