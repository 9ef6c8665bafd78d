"""Correct a run's recorded pose track by registering its laser scans to the map, and measure pose error.

Each scan inside the pose span is registered (:func:`~retailmap.localization.icp.match_scan`) from the pose
recorded at its stamp. The accepted fits give a map-frame correction ``(dx, dy, dyaw)`` at their stamps; a
running median over a few neighbouring fits removes single mismatches, and every recorded pose within
``max_gap_s`` of a fit gets the correction interpolated in time. Poses further from any accepted fit keep
their recorded value, so a run whose scans do not match the map is processed as uploaded (and says so).
"""

from __future__ import annotations

import dataclasses
import logging
import math
from collections import Counter
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
from scipy import ndimage

from ..config import check
from ..geometry import Pose2D, wrap_angle
from ..maps import OccupancyGrid
from ..upload.records import PoseTrack, ScanSet
from .icp import ScanMatchParams, match_scan
from .walls import scan_points, wall_model

log = logging.getLogger(__name__)

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class TrackParams:
    """How scan fits become a corrected track.

    Attributes
    ----------
    median_window
        Odd number of neighbouring accepted fits whose median correction is used (1: none).
    max_gap_s
        A recorded pose further than this from every accepted fit keeps its recorded value (s).
    search_pause_s
        After a scan that failed even with the coarse search, the next scans within this time (s) skip the
        search (a run that does not fit the map costs ICP only, not a search per scan).
    """

    median_window: int = 5
    max_gap_s: float = 1.0
    search_pause_s: float = 2.0

    def __post_init__(self) -> None:
        check(self.median_window >= 1 and self.median_window % 2 == 1, "median_window must be odd and >= 1")
        check(self.max_gap_s > 0, f"max_gap_s must be > 0, got {self.max_gap_s}")
        check(self.search_pause_s >= 0, f"search_pause_s must be >= 0, got {self.search_pause_s}")


@dataclass(frozen=True, slots=True, eq=False)
class TrackCorrection:
    """The corrected track and how it was obtained.

    Attributes
    ----------
    poses
        The corrected track (same stamps as the recorded one).
    scans_matched, scans_rejected
        Scans whose fit was accepted; rejected fits counted by reason.
    scans_searched
        Accepted fits that needed the coarse search (ICP from the recorded pose had failed).
    poses_corrected
        Recorded poses that received a correction.
    median_shift_m, max_shift_m
        Median and largest position change of the corrected poses (m).
    """

    poses: PoseTrack
    scans_matched: int
    scans_rejected: dict[str, int] = field(default_factory=dict)
    scans_searched: int = 0
    poses_corrected: int = 0
    median_shift_m: float = 0.0
    max_shift_m: float = 0.0

    def summary(self) -> dict[str, object]:
        """The ``localization`` entry of ``report.json``."""
        return {
            "scan_matching": True,
            "scans_matched": self.scans_matched,
            "scans_rejected": dict(sorted(self.scans_rejected.items())),
            "scans_searched": self.scans_searched,
            "poses_corrected": self.poses_corrected,
            "poses_total": len(self.poses),
            "median_shift_m": round(self.median_shift_m, 4),
            "max_shift_m": round(self.max_shift_m, 4),
        }


def _running_median(values: FloatArray, window: int) -> FloatArray:
    if window <= 1 or len(values) < 2:
        return values
    return np.asarray(ndimage.median_filter(values, size=(window, 1), mode="nearest"), dtype=np.float64)


def correct_track(
    poses: PoseTrack,
    scans: ScanSet,
    grid: OccupancyGrid,
    params: ScanMatchParams | None = None,
    track: TrackParams | None = None,
) -> TrackCorrection:
    """Correct the recorded ``poses`` of a run by registering its ``scans`` to ``grid``.

    Parameters
    ----------
    poses
        The recorded pose track (``/amcl_pose`` or ``poses.csv``).
    scans
        The run's laser scans.
    grid
        The store map the poses refer to.
    params, track
        Registration and track settings.

    Returns
    -------
    TrackCorrection
        The corrected track (the recorded one where no fit is near) and counts.
    """
    prm = params or ScanMatchParams()
    tp = track or TrackParams()
    model = wall_model(grid)
    guesses, inside = poses.interpolate_many(scans.stamps)
    rejected: Counter[str] = Counter()
    fit_t: list[float] = []
    fit_d: list[tuple[float, float, float]] = []
    searched = 0
    no_search = dataclasses.replace(prm, search_xy_m=0.0, search_yaw_rad=0.0)
    last_t, last_d, failed_t = -math.inf, (0.0, 0.0, 0.0), -math.inf
    for k in np.flatnonzero(inside):
        t_k = float(scans.stamps[k])
        g = Pose2D(*(float(v) for v in guesses[k]))
        pts = scan_points(scans.ranges[k], scans.angles, scans.mount, scans.range_min, prm.max_range_m, prm.beam_stride)
        # the error drifts slowly: the previous fit's correction is the best start (unless it is old)
        start = None
        if t_k - last_t <= tp.max_gap_s:
            start = Pose2D(g.x + last_d[0], g.y + last_d[1], g.yaw + last_d[2])
        pausing = t_k - failed_t < tp.search_pause_s
        m = match_scan(model, pts, g, no_search if pausing else prm, start=start)
        if not m.accepted:
            rejected[m.reason] += 1
            failed_t = failed_t if pausing else t_k
            continue
        searched += m.searched
        last_t, last_d = t_k, (m.pose.x - g.x, m.pose.y - g.y, float(wrap_angle(m.pose.yaw - g.yaw)))
        fit_t.append(t_k)
        fit_d.append(last_d)
    out = poses.poses.copy()
    n_fix = 0
    shifts = np.zeros(0)
    if fit_t:
        ft = np.asarray(fit_t)
        fd = _running_median(np.asarray(fit_d), tp.median_window)
        t = poses.stamps
        j = np.clip(np.searchsorted(ft, t), 0, len(ft) - 1)
        gap = np.minimum(np.abs(ft[j] - t), np.abs(ft[np.maximum(j - 1, 0)] - t))
        near = gap <= tp.max_gap_s
        corr = np.stack([np.interp(t, ft, fd[:, i]) for i in range(3)], axis=1)
        out[near] += corr[near]
        out[:, 2] = wrap_angle(out[:, 2])
        n_fix = int(near.sum())
        shifts = np.hypot(corr[near, 0], corr[near, 1])
    log.info(
        "scan matching: %d of %d scans matched (%s rejected), %d of %d poses corrected",
        len(fit_t),
        int(inside.sum()),
        dict(rejected) or "none",
        n_fix,
        len(poses),
    )
    return TrackCorrection(
        PoseTrack(poses.stamps.copy(), out),
        len(fit_t),
        dict(rejected),
        searched,
        n_fix,
        float(np.median(shifts)) if shifts.size else 0.0,
        float(shifts.max()) if shifts.size else 0.0,
    )


@dataclass(frozen=True, slots=True)
class PoseError:
    """Error of a pose track against the true trajectory, over the track's stamps inside the true span.

    Attributes
    ----------
    position_m
        ``(K,)`` position errors (m).
    yaw_rad
        ``(K,)`` absolute heading errors (rad).
    """

    position_m: FloatArray
    yaw_rad: FloatArray

    def stats(self) -> dict[str, float]:
        """Mean, median, 90th percentile and largest position error (m), mean heading error (deg)."""
        p = self.position_m
        if p.size == 0:
            return {k: math.nan for k in ("mean_m", "median_m", "p90_m", "max_m", "yaw_mean_deg")}
        return {
            "mean_m": float(p.mean()),
            "median_m": float(np.median(p)),
            "p90_m": float(np.percentile(p, 90)),
            "max_m": float(p.max()),
            "yaw_mean_deg": float(np.degrees(self.yaw_rad.mean())),
        }


def pose_error(track: PoseTrack, truth: PoseTrack) -> PoseError:
    """Compare ``track`` with the true trajectory ``truth`` at the track's stamps."""
    true_at, inside = truth.interpolate_many(track.stamps)
    est = track.poses[inside]
    ref = true_at[inside]
    return PoseError(
        np.hypot(est[:, 0] - ref[:, 0], est[:, 1] - ref[:, 1]),
        np.abs(np.asarray(wrap_angle(est[:, 2] - ref[:, 2]), dtype=np.float64)),
    )
