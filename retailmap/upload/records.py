"""The in-memory contract of an uploaded run: frames, the pose track, laser scans, and the upload itself.

Both readers (:func:`retailmap.upload.bundle.read_bundle`, :func:`retailmap.upload.rosbag.read_bag`) return an
:class:`Upload`; processing only ever sees these records. Times are float64 seconds on the robot's clock (ROS
header stamps), poses are map-frame ``(x, y, yaw)`` of base_link, ranges are metres in the laser frame.
Frames are never held in memory together: :attr:`Upload.frames` is a factory that opens a fresh stream.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from ..camera import BASE_ORIGIN, CameraModel
from ..geometry import Pose2D, interpolate_pose, wrap_angle

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class Frame:
    """One camera frame: its position in the video, header stamp (s) and ``(H, W, 3) uint8`` BGR image."""

    index: int
    stamp: float
    image: npt.NDArray[np.uint8]


def first_decrease(stamps: FloatArray) -> int | None:
    """Index ``i`` of the first stamp smaller than its predecessor (``stamps[i] < stamps[i - 1]``), or None."""
    bad = np.flatnonzero(np.diff(stamps) < 0)
    return int(bad[0]) + 1 if bad.size else None


@dataclass(frozen=True, slots=True)
class PoseTrack:
    """The localization estimate: ``stamps (N,)`` float64 s (non-decreasing), ``poses (N, 3)`` x, y (m), yaw (rad)."""

    stamps: FloatArray
    poses: FloatArray

    def __post_init__(self) -> None:
        if self.stamps.ndim != 1 or self.poses.shape != (self.stamps.size, 3):
            raise ValueError(
                f"pose track needs stamps (N,) and poses (N, 3), got {self.stamps.shape}, {self.poses.shape}"
            )
        i = first_decrease(self.stamps)
        if i is not None:
            raise ValueError(f"pose stamps go backwards at row {i} ({self.stamps[i - 1]} -> {self.stamps[i]})")

    def __len__(self) -> int:
        return int(self.stamps.size)

    @property
    def span(self) -> tuple[float, float]:
        """First and last stamp (NaN, NaN when empty)."""
        if not len(self):
            return (math.nan, math.nan)
        return float(self.stamps[0]), float(self.stamps[-1])

    def pose(self, i: int) -> Pose2D:
        """Return the ``i``-th pose."""
        x, y, yaw = self.poses[i]
        return Pose2D(float(x), float(y), float(yaw))

    def interpolate(self, t: float) -> Pose2D | None:
        """Return the pose at time ``t`` (SE(2) interpolation of its neighbours), None outside the span."""
        n = len(self)
        if n == 0 or not (self.stamps[0] <= t <= self.stamps[-1]):
            return None
        j = int(np.searchsorted(self.stamps, t, side="right"))
        if j >= n:
            return self.pose(n - 1)
        i = max(j - 1, 0)
        return interpolate_pose(t, float(self.stamps[i]), self.pose(i), float(self.stamps[j]), self.pose(j))

    def interpolate_many(self, t: npt.ArrayLike) -> tuple[FloatArray, npt.NDArray[np.bool_]]:
        """Vectorized :meth:`interpolate`: ``(K, 3)`` poses (NaN outside the span) and a ``(K,)`` inside mask."""
        ts = np.asarray(t, dtype=np.float64).reshape(-1)
        out = np.full((ts.size, 3), np.nan)
        n = len(self)
        if n == 0:
            return out, np.zeros(ts.size, dtype=bool)
        inside = (ts >= self.stamps[0]) & (ts <= self.stamps[-1])
        j = np.clip(np.searchsorted(self.stamps, ts, side="right"), 1, max(n - 1, 1))
        i = j - 1
        if n == 1:
            out[inside] = self.poses[0]
            return out, inside
        t0, t1 = self.stamps[i], self.stamps[j]
        dt = t1 - t0
        u = np.where(dt > 0, (ts - t0) / np.where(dt > 0, dt, 1.0), 0.0)[:, None]
        p0, p1 = self.poses[i], self.poses[j]
        xy = (1 - u) * p0[:, :2] + u * p1[:, :2]
        yaw = wrap_angle(p0[:, 2] + u[:, 0] * wrap_angle(p1[:, 2] - p0[:, 2]))
        res = np.concatenate([xy, yaw[:, None]], axis=1)
        out[inside] = res[inside]
        return out, inside


@dataclass(frozen=True, slots=True)
class ScanSet:
    """Laser scans: ``stamps (M,)`` s, beam ``angles (B,)`` rad in the laser frame, ``ranges (M, B) float32`` m.

    A range counts as valid when finite and within ``[range_min, range_max]`` (ROS LaserScan semantics).
    ``mount`` is the laser's planar pose on base_link.
    """

    stamps: FloatArray
    angles: FloatArray
    ranges: npt.NDArray[np.float32]
    range_min: float
    range_max: float
    mount: Pose2D = BASE_ORIGIN

    def __post_init__(self) -> None:
        if self.stamps.ndim != 1 or self.angles.ndim != 1:
            raise ValueError("scan stamps and angles must be 1-D")
        if self.ranges.shape != (self.stamps.size, self.angles.size):
            raise ValueError(
                f"ranges shape {self.ranges.shape} != (scans, beams) ({self.stamps.size}, {self.angles.size})"
            )
        i = first_decrease(self.stamps)
        if i is not None:
            raise ValueError(f"scan stamps go backwards at scan {i}")

    @classmethod
    def from_increment(
        cls,
        stamps: npt.ArrayLike,
        angle_min: float,
        angle_increment: float,
        ranges: npt.ArrayLike,
        range_min: float,
        range_max: float,
        mount: Pose2D = BASE_ORIGIN,
    ) -> ScanSet:
        """Build from the LaserScan layout (beam ``i`` at ``angle_min + i * angle_increment``)."""
        r = np.asarray(ranges, dtype=np.float32)
        angles = angle_min + angle_increment * np.arange(r.shape[1], dtype=np.float64)
        return cls(np.asarray(stamps, dtype=np.float64), angles, r, float(range_min), float(range_max), mount)

    def __len__(self) -> int:
        return int(self.stamps.size)

    def valid(self, ranges: npt.ArrayLike) -> npt.NDArray[np.bool_]:
        """Mask of usable ranges (finite, within the laser's limits)."""
        r = np.asarray(ranges)
        with np.errstate(invalid="ignore"):
            return np.asarray(np.isfinite(r) & (r >= self.range_min) & (r <= self.range_max))

    def nearest(self, t: float, max_dt: float = math.inf) -> int | None:
        """Index of the scan nearest in time to ``t`` (ties to the earlier), None if none within ``max_dt`` s."""
        if not len(self):
            return None
        j = int(np.searchsorted(self.stamps, t))
        cands = [k for k in (j - 1, j) if 0 <= k < len(self)]
        best = min(cands, key=lambda k: abs(float(self.stamps[k]) - t))
        return best if abs(float(self.stamps[best]) - t) <= max_dt else None

    def range_along(
        self, t: float, angle: float, window: float = math.radians(2.0), max_dt: float = 0.25, min_valid: int = 2
    ) -> float | None:
        """Robust range (m) along ``angle`` (laser frame, rad) in the scan nearest to ``t``.

        Parameters
        ----------
        t
            Time (s).
        angle
            Beam direction in the laser frame (e.g. ``camera.bearing_in_base() - mount.yaw``).
        window
            Half-width (rad) of the angular window; at least the nearest beam is always used.
        max_dt
            Largest accepted time difference to the nearest scan (s).
        min_valid
            Fewest valid beams needed in the window (capped by the number of beams in it).

        Returns
        -------
        float or None
            The median of the valid ranges in the window, or None (no scan near ``t``, too few valid beams).

        Notes
        -----
        The median over a small window ignores a few bad beams (dropouts read as inf/NaN or out of range, and
        single spurious returns) as long as they are fewer than half of the window's valid beams.
        """
        k = self.nearest(t, max_dt)
        if k is None or self.angles.size == 0:
            return None
        diff = np.abs(wrap_angle(self.angles - angle))
        spacing = float(np.median(np.abs(np.diff(self.angles)))) if self.angles.size > 1 else math.inf
        nearest_beam = int(np.argmin(diff))
        if diff[nearest_beam] > max(window, spacing):
            return None  # the direction is outside the laser's field of view
        sel = diff <= window
        sel[nearest_beam] = True
        r = self.ranges[k, sel]
        good = r[self.valid(r)]
        if good.size < min(min_valid, int(sel.sum())) or good.size == 0:
            return None
        return float(np.median(good))


@dataclass(frozen=True, slots=True)
class Upload:
    """An uploaded run, ready for processing.

    Attributes
    ----------
    camera
        The camera model with its mount.
    poses
        Localization estimates (``/amcl_pose`` or ``poses.csv``).
    scans
        Laser scans.
    frames
        Factory: each call opens a new stream of :class:`Frame` in time order (memory does not grow with the
        video's length). Streams raise :class:`~retailmap.errors.UploadError` if the video ends early.
    frame_count
        Number of frames the upload declares.
    frame_stamps
        ``(frame_count,)`` float64 header stamps of the frames, in stream order (known without decoding).
    source
        The bundle folder or bag path.
    metadata
        Free-form run information (format, fps, robot, ...).
    """

    camera: CameraModel
    poses: PoseTrack
    scans: ScanSet
    frames: Callable[[], Iterator[Frame]]
    frame_count: int
    frame_stamps: FloatArray
    source: Path
    metadata: dict[str, Any] = field(default_factory=dict)
