"""Writing the bundle folder upload (the reader and the format constants are :mod:`.bundle`).

Writing streams frames into the video (nothing is held in memory) and every file is written under a temporary
name and renamed when complete, so a reader never sees a half-written bundle.
"""

from __future__ import annotations

import json
import logging
import os
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any, NamedTuple

import cv2
import numpy as np
import numpy.typing as npt

from ..camera import CameraModel
from ..errors import UploadError
from .bundle import FORMAT, FORMAT_VERSION, FRAMES_HEADER, POSES_HEADER, VIDEO_NAMES
from .camera_io import save_camera_yaml
from .records import Frame, PoseTrack, ScanSet

log = logging.getLogger(__name__)


class BundleInfo(NamedTuple):
    """What :func:`write_bundle` wrote: the folder, the video file and the number of frames."""

    path: Path
    video: Path
    frame_count: int


def _noop(done: int) -> None:
    """Progress callback that does nothing."""


def _open_writer(tmp_stem: Path, camera: CameraModel, fps: float) -> tuple[Any, Path, str]:
    """Open a cv2.VideoWriter: mp4v in .mp4, or MJPG in .avi where this OpenCV cannot write mp4."""
    for fourcc, ext, final in (("mp4v", ".mp4", "video.mp4"), ("MJPG", ".avi", "video.avi")):
        tmp = tmp_stem.with_name(tmp_stem.name + ext)
        writer = cv2.VideoWriter(str(tmp), cv2.VideoWriter.fourcc(*fourcc), float(fps), (camera.width, camera.height))
        if writer.isOpened():
            if fourcc != "mp4v":
                log.warning("OpenCV cannot write mp4v here; writing %s instead", final)
            return writer, tmp, final
        writer.release()
        tmp.unlink(missing_ok=True)
    raise UploadError(f"{tmp_stem.parent}: OpenCV can open no video writer (mp4v or MJPG)")


def write_bundle(
    directory: str | Path,
    frames: Iterable[Frame],
    poses: PoseTrack,
    scans: ScanSet,
    camera: CameraModel,
    fps: float,
    *,
    metadata: dict[str, Any] | None = None,
    progress: Callable[[int], None] = _noop,
) -> BundleInfo:
    """Write a bundle folder.

    Parameters
    ----------
    directory
        The bundle folder (created if needed; existing bundle files are replaced).
    frames
        Frames in time order, ``frame.index`` equal to its position in the stream, images
        ``(camera.height, camera.width, 3) uint8`` BGR. Consumed once, streaming.
    poses, scans, camera
        The pose track, laser scans and camera model.
    fps
        Nominal frame rate written into the video container (timestamps in ``frames.csv`` are authoritative).
    metadata
        Extra JSON-serializable run information for ``bundle.json``.
    progress
        Called with the number of frames written so far.

    Returns
    -------
    BundleInfo
        The folder, the video path and the frame count.
    """
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    writer, tmp_video, video_name = _open_writer(out / ".video.partial", camera, fps)
    temps: list[tuple[Path, Path]] = [(tmp_video, out / video_name)]
    stamps: list[float] = []
    try:
        for frame in frames:
            if frame.index != len(stamps):
                raise ValueError(f"frame index {frame.index} != its position {len(stamps)} in the stream")
            if frame.image.shape != (camera.height, camera.width, 3) or frame.image.dtype != np.uint8:
                raise ValueError(
                    f"frame {frame.index}: image {frame.image.shape} {frame.image.dtype} is not "
                    f"({camera.height}, {camera.width}, 3) uint8"
                )
            writer.write(np.ascontiguousarray(frame.image))
            stamps.append(float(frame.stamp))
            progress(len(stamps))
        writer.release()
        idx = np.arange(len(stamps))
        temps.append(_write_csv(out / "frames.csv", FRAMES_HEADER, [idx, np.asarray(stamps)], ["%d", "%.9f"]))
        cols = [poses.stamps, poses.poses[:, 0], poses.poses[:, 1], poses.poses[:, 2]]
        temps.append(_write_csv(out / "poses.csv", POSES_HEADER, cols, ["%.9f", "%.6f", "%.6f", "%.9f"]))
        temps.append(_write_scans(out / "scans.npz", scans))
        tmp_cam = out / ".camera.yaml.partial.yaml"
        save_camera_yaml(tmp_cam, camera)
        temps.append((tmp_cam, out / "camera.yaml"))
        info = {
            "format": FORMAT,
            "version": FORMAT_VERSION,
            "video": video_name,
            "fps": float(fps),
            "frame_count": len(stamps),
            "metadata": metadata or {},
        }
        tmp_json = out / ".bundle.json.partial"
        tmp_json.write_text(json.dumps(info, indent=2, sort_keys=True) + "\n", encoding="utf-8")
        temps.append((tmp_json, out / "bundle.json"))
    except BaseException:
        writer.release()
        for tmp, _ in temps:
            tmp.unlink(missing_ok=True)
        raise
    for tmp, final in temps:
        os.replace(tmp, final)
    for other in VIDEO_NAMES:
        if other != video_name:
            (out / other).unlink(missing_ok=True)
    log.info("wrote bundle %s: %d frames, %d poses, %d scans", out, len(stamps), len(poses), len(scans))
    return BundleInfo(out, out / video_name, len(stamps))


def _write_csv(path: Path, header: str, cols: list[npt.NDArray[Any]], fmt: list[str]) -> tuple[Path, Path]:
    tmp = path.with_name(f".{path.name}.partial")
    data = np.column_stack(cols) if len(cols[0]) else np.zeros((0, len(cols)))
    np.savetxt(tmp, data, fmt=fmt, delimiter=",", header=header, comments="")
    return tmp, path


def _write_scans(path: Path, scans: ScanSet) -> tuple[Path, Path]:
    tmp = path.with_name(f".{path.name}.partial")
    with tmp.open("wb") as fh:
        np.savez_compressed(
            fh,
            timestamps=scans.stamps.astype(np.float64),
            angles=scans.angles.astype(np.float64),
            ranges=scans.ranges.astype(np.float32),
            range_min=np.float64(scans.range_min),
            range_max=np.float64(scans.range_max),
            laser_mount=np.array(scans.mount, dtype=np.float64),
        )
    return tmp, path
