"""Open an upload of either form: a bundle folder or a bag (rosbag2 folder, ``.mcap`` file, ROS1 ``.bag``)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from ..camera import CameraModel
from ..errors import UploadError
from .bag_topics import DEFAULT_TOPICS, BagTopics
from .bundle import read_bundle
from .records import Upload
from .rosbag import read_bag


def upload_kind(path: str | Path) -> str:
    """Return ``"bundle"`` or ``"bag"`` for an upload path.

    Raises
    ------
    UploadError
        If the path does not exist or is neither a bundle folder nor a bag.
    """
    p = Path(path)
    if not p.exists():
        raise UploadError(f"{p}: upload not found")
    if p.is_file() and p.suffix in (".bag", ".mcap", ".db3"):
        return "bag"
    if p.is_dir() and (p / "metadata.yaml").is_file():
        return "bag"
    if (p.is_dir() and (p / "frames.csv").exists()) or (p / "poses.csv").exists():
        return "bundle"
    raise UploadError(f"{p}: neither a bundle folder (frames.csv, poses.csv, ...) nor a bag (.bag, rosbag2 folder)")


def read_upload(path: str | Path, *, topics: BagTopics = DEFAULT_TOPICS, camera: CameraModel | None = None) -> Upload:
    """Read a bundle folder or a bag into an :class:`Upload` (``topics`` and ``camera`` apply to bags)."""
    if upload_kind(path) == "bundle":
        return read_bundle(path)
    return read_bag(path, topics, camera=camera)


def summarize_upload(upload: Upload, *, decode_frames: bool = False) -> dict[str, Any]:
    """Describe an upload as JSON-ready data: counts, time spans, camera, frames outside the pose span.

    With ``decode_frames`` every frame is decoded (streaming), which proves the video is complete; a short
    video raises :class:`UploadError`.
    """
    fs = upload.frame_stamps
    p0, p1 = upload.poses.span
    outside = int(np.count_nonzero((fs < p0) | (fs > p1))) if len(upload.poses) else int(fs.size)
    cam = upload.camera
    out: dict[str, Any] = {
        "source": str(upload.source),
        "format": upload.metadata.get("format", "unknown"),
        "frames": upload.frame_count,
        "frame_span_s": [float(fs[0]), float(fs[-1])] if fs.size else None,
        "frames_outside_pose_span": outside,
        "poses": len(upload.poses),
        "pose_span_s": [p0, p1] if len(upload.poses) else None,
        "scans": len(upload.scans),
        "beams": int(upload.scans.angles.size),
        "camera": {
            "width": cam.width,
            "height": cam.height,
            "hfov_deg": round(math.degrees(cam.hfov), 2),
            "mount": [cam.mount.x, cam.mount.y, cam.mount.z, cam.mount.roll, cam.mount.pitch, cam.mount.yaw],
        },
    }
    if decode_frames:
        out["frames_decoded"] = sum(1 for _ in upload.frames())
    return out
