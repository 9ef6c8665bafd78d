"""Ingest: for every frame of an upload, the robot pose and the laser range to the shelf, or why it is skipped.

Two steps, so that processing can plan before decoding a single image:

1. :func:`plan_frames` uses only the frame stamps: the SE(2)-interpolated pose at each stamp and the robust
   laser range along the camera's bearing in the scan nearest in time. Frames outside the pose span, in a gap
   of the pose track, or without a usable range get a skip reason.
2. :func:`iter_frames` streams the video and adds the blur check (variance of the Laplacian). Every frame is
   yielded, used or skipped with its reason, so skips are counted and never silent.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass
from enum import Enum

import cv2
import numpy as np
import numpy.typing as npt

from ..config import check
from ..geometry import Pose2D
from .records import Frame, Upload

FloatArray = npt.NDArray[np.float64]


class SkipReason(Enum):
    """Why a frame is not used."""

    OUTSIDE_POSE_SPAN = "outside_pose_span"
    POSE_GAP = "pose_gap"
    NO_RANGE = "no_range"
    BLURRED = "blurred"


@dataclass(frozen=True, slots=True)
class IngestParams:
    """Ingest settings.

    Parameters
    ----------
    max_scan_dt_s
        Largest time between a frame and the scan used for its range (s).
    range_window_rad
        Half-width of the beam window around the camera bearing (rad).
    min_valid_beams
        Fewest valid beams in the window.
    max_pose_gap_s
        Frames between two poses further apart than this are skipped (the pose is not trustworthy).
    min_sharpness
        Frames whose variance of the Laplacian (grey levels squared) is below this are too blurred; 0 keeps all.
    """

    max_scan_dt_s: float = 0.25
    range_window_rad: float = math.radians(2.0)
    min_valid_beams: int = 2
    max_pose_gap_s: float = 1.0
    min_sharpness: float = 5.0

    def __post_init__(self) -> None:
        check(self.max_scan_dt_s > 0, f"max_scan_dt_s must be > 0, got {self.max_scan_dt_s}")
        check(self.range_window_rad >= 0, f"range_window_rad must be >= 0, got {self.range_window_rad}")
        check(self.min_valid_beams >= 1, f"min_valid_beams must be >= 1, got {self.min_valid_beams}")
        check(self.max_pose_gap_s > 0, f"max_pose_gap_s must be > 0, got {self.max_pose_gap_s}")
        check(self.min_sharpness >= 0, f"min_sharpness must be >= 0, got {self.min_sharpness}")


@dataclass(frozen=True, slots=True)
class FramePlan:
    """Per-frame pose and range from the stamps alone.

    Attributes
    ----------
    stamps
        ``(N,)`` frame stamps (s).
    poses
        ``(N, 3)`` interpolated x, y, yaw (NaN where skipped for the pose).
    ranges
        ``(N,)`` laser range to the shelf along the camera bearing (m, NaN where unavailable).
    skip
        One reason per frame, None for frames to use.
    """

    stamps: FloatArray
    poses: FloatArray
    ranges: FloatArray
    skip: tuple[SkipReason | None, ...]

    def counts(self) -> dict[str, int]:
        """Skipped frames per reason (only reasons that occur)."""
        return dict(Counter(r.value for r in self.skip if r is not None))


@dataclass(frozen=True, slots=True)
class IngestedFrame:
    """A frame with its pose and shelf range, or the reason it is skipped (then pose/range may be None)."""

    frame: Frame
    pose: Pose2D | None
    range_m: float | None
    sharpness: float
    skip: SkipReason | None


def sharpness(image: npt.NDArray[np.uint8]) -> float:
    """Variance of the Laplacian of the grey image: low for blurred (or featureless) frames."""
    grey = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY) if image.ndim == 3 else image
    return float(cv2.Laplacian(grey, cv2.CV_64F).var())


def plan_frames(upload: Upload, params: IngestParams | None = None) -> FramePlan:
    """Interpolate the pose and look up the shelf range for every frame stamp (no image is decoded)."""
    prm = params or IngestParams()
    stamps = np.asarray(upload.frame_stamps, dtype=np.float64)
    poses, inside = upload.poses.interpolate_many(stamps)
    pt = upload.poses.stamps
    j = np.clip(np.searchsorted(pt, stamps, side="right"), 1, max(len(pt) - 1, 1))
    gap = (pt[j] - pt[j - 1]) > prm.max_pose_gap_s if len(pt) > 1 else np.zeros(stamps.size, dtype=bool)
    bearing = upload.camera.bearing_in_base() - upload.scans.mount.yaw
    ranges = np.full(stamps.size, np.nan)
    skip: list[SkipReason | None] = []
    for i, t in enumerate(stamps.tolist()):
        if not inside[i]:
            skip.append(SkipReason.OUTSIDE_POSE_SPAN)
            continue
        if gap[i]:
            skip.append(SkipReason.POSE_GAP)
            continue
        r = upload.scans.range_along(t, bearing, prm.range_window_rad, prm.max_scan_dt_s, prm.min_valid_beams)
        if r is None:
            skip.append(SkipReason.NO_RANGE)
            continue
        ranges[i] = r
        skip.append(None)
    return FramePlan(stamps, poses, ranges, tuple(skip))


def iter_frames(
    upload: Upload, plan: FramePlan | None = None, params: IngestParams | None = None
) -> Iterator[IngestedFrame]:
    """Stream every frame with its pose and range, or its skip reason (blur checked on frames otherwise used)."""
    prm = params or IngestParams()
    fp = plan or plan_frames(upload, prm)
    for frame in upload.frames():
        i = frame.index
        reason = fp.skip[i] if i < len(fp.skip) else SkipReason.OUTSIDE_POSE_SPAN
        sharp = sharpness(frame.image) if reason is None else math.nan
        if reason is None and sharp < prm.min_sharpness:
            reason = SkipReason.BLURRED
        ok = i < len(fp.skip) and bool(np.isfinite(fp.poses[i]).all())
        pose = Pose2D(*(float(v) for v in fp.poses[i])) if ok else None
        rng = float(fp.ranges[i]) if i < len(fp.skip) and math.isfinite(fp.ranges[i]) else None
        yield IngestedFrame(frame, pose, rng, sharp, reason)
