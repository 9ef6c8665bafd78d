"""The bundle folder upload: ``video.mp4`` + ``frames.csv`` + ``poses.csv`` + ``scans.npz`` + ``camera.yaml``.

The format is specified in ``docs/upload_format.md``. This module reads it (the writer is
:mod:`.bundle_writer`): reading checks every file up front and returns an :class:`Upload` whose frame factory
streams the video.
"""

from __future__ import annotations

import logging
import math
import warnings
import zipfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import numpy.typing as npt

from ..camera import CameraModel
from ..errors import UploadError
from ..geometry import Pose2D
from ..inputs import MAX_TEXT_BYTES, load_json
from .camera_io import load_camera_yaml
from .records import Frame, PoseTrack, ScanSet, Upload, first_decrease

log = logging.getLogger(__name__)

FORMAT = "retailmap-bundle"
FORMAT_VERSION = 1
VIDEO_NAMES = ("video.mp4", "video.avi")
FRAMES_HEADER = "index,timestamp"
POSES_HEADER = "timestamp,x,y,yaw"


#: Largest ``frames.csv`` / ``poses.csv`` read, bytes, and largest inflated ``scans.npz``.
MAX_CSV_BYTES = MAX_TEXT_BYTES * 4
MAX_SCAN_BYTES = 4_000_000_000


def _read_csv(path: Path, header: str) -> npt.NDArray[np.float64]:
    ncol = header.count(",") + 1
    try:
        if path.stat().st_size > MAX_CSV_BYTES:
            raise UploadError(f"{path}: larger than the {MAX_CSV_BYTES // 2**20} MB limit of a table")
        with path.open(encoding="utf-8-sig") as fh:  # -sig: a spreadsheet's byte-order mark is not the header
            first = fh.readline().strip().replace(" ", "")
            if first != header:
                raise UploadError(f"{path}: header must be '{header}', got '{first}'")
            with warnings.catch_warnings():  # an empty table is reported below, not as a numpy warning
                warnings.simplefilter("ignore", UserWarning)
                data = np.loadtxt(fh, delimiter=",", ndmin=2, dtype=np.float64)
    except UnicodeDecodeError as exc:
        raise UploadError(f"{path}: not UTF-8 text (byte {exc.start})") from None
    except ValueError as exc:
        raise UploadError(f"{path}: not numeric CSV ({str(exc).splitlines()[0]})") from None
    except OSError as exc:
        raise UploadError(f"{path}: cannot read ({exc.strerror or exc})") from None
    if data.size == 0:
        data = np.zeros((0, ncol))
    if data.shape[1] != ncol:
        raise UploadError(f"{path}: expected {ncol} columns ({header}), got {data.shape[1]}")
    if not np.isfinite(data).all():
        bad = int(np.flatnonzero(~np.isfinite(data).all(axis=1))[0])
        raise UploadError(f"{path}: non-finite value on line {bad + 2}")
    return data


def _check_time_order(path: Path, stamps: npt.NDArray[np.float64], what: str) -> None:
    i = first_decrease(stamps)
    if i is not None:
        raise UploadError(
            f"{path}: {what} go backwards in time at line {i + 2} ({stamps[i - 1]:.9f} -> {stamps[i]:.9f})"
        )


def _scalar(npz: Any, key: str, default: float, path: Path) -> float:
    if key not in npz.files:
        return default
    value = np.asarray(npz[key])
    if value.size != 1 or not np.issubdtype(value.dtype, np.number):
        raise UploadError(f"{path}: '{key}' must be one number, got shape {value.shape} of {value.dtype}")
    return float(value.reshape(-1)[0])


def _read_scans(path: Path) -> ScanSet:
    try:
        with zipfile.ZipFile(path) as zf:  # the sizes first: a small .npz may claim gigabytes once inflated
            inflated = sum(info.file_size for info in zf.infolist())
        if inflated > MAX_SCAN_BYTES:
            raise UploadError(
                f"{path}: inflates to {inflated / 1e9:.1f} GB, more than the {MAX_SCAN_BYTES / 1e9:g} GB limit"
            )
        with path.open("rb") as fh, np.load(fh, allow_pickle=False) as npz:  # own handle: closed on error
            missing = [k for k in ("timestamps", "angles", "ranges") if k not in npz.files]
            if missing:
                raise UploadError(f"{path}: missing array(s) {', '.join(missing)} (has {', '.join(npz.files)})")
            stamps = np.asarray(npz["timestamps"], dtype=np.float64).reshape(-1)
            angles = np.asarray(npz["angles"], dtype=np.float64).reshape(-1)
            ranges = np.asarray(npz["ranges"], dtype=np.float32)
            rmin = _scalar(npz, "range_min", 0.0, path)
            rmax = _scalar(npz, "range_max", float("inf"), path)
            mount = npz["laser_mount"].astype(float).reshape(-1).tolist() if "laser_mount" in npz.files else [0.0] * 3
    except (OSError, ValueError, TypeError, EOFError, KeyError, zipfile.BadZipFile) as exc:
        raise UploadError(
            f"{path}: cannot be read as .npz ({' '.join(str(exc).split()) or type(exc).__name__})"
        ) from None
    if len(mount) != 3 or not all(math.isfinite(v) for v in mount):
        raise UploadError(f"{path}: 'laser_mount' must be 3 finite numbers [x, y, yaw], got {mount}")
    if not (np.isfinite(stamps).all() and np.isfinite(angles).all()):
        raise UploadError(f"{path}: 'timestamps' and 'angles' must be finite")
    if not (math.isfinite(rmin) and rmin >= 0 and rmax > rmin):
        raise UploadError(f"{path}: need 0 <= range_min < range_max, got {rmin}, {rmax}")
    if ranges.shape != (stamps.size, angles.size):
        raise UploadError(
            f"{path}: ranges shape {ranges.shape} != (timestamps, angles) = ({stamps.size}, {angles.size})"
        )
    i = first_decrease(stamps)
    if i is not None:
        raise UploadError(f"{path}: scan timestamps go backwards at scan {i}")
    return ScanSet(stamps, angles, ranges, rmin, rmax, Pose2D(*mount))


def count_video_frames(path: str | Path) -> int:
    """Count the frames of a video by demuxing it to the end (slow but exact)."""
    cap = cv2.VideoCapture(str(path))
    n = 0
    try:
        while cap.isOpened() and cap.grab():
            n += 1
    finally:
        cap.release()
    return n


def read_bundle(directory: str | Path, *, verify_frames: bool = False) -> Upload:
    """Read a bundle folder (see ``docs/upload_format.md``).

    Parameters
    ----------
    directory
        The bundle folder.
    verify_frames
        Count the video's frames by demuxing it instead of trusting the container's frame count.

    Returns
    -------
    Upload
        With a frame factory that streams the video; a stream raises :class:`UploadError` if the video
        holds fewer frames than ``frames.csv``.

    Raises
    ------
    UploadError
        Missing files, malformed CSV/NPZ/YAML, stamps going backwards, a video that cannot be opened, has
        the wrong size or fewer frames than ``frames.csv`` lists.
    """
    root = Path(directory)
    if not root.is_dir():
        raise UploadError(f"{root}: bundle folder not found")
    video = next((root / v for v in VIDEO_NAMES if (root / v).is_file()), None)
    needed = ["frames.csv", "poses.csv", "scans.npz", "camera.yaml"]
    missing = [n for n in needed if not (root / n).is_file()] + ([] if video else ["video.mp4"])
    if missing or video is None:
        raise UploadError(f"{root}: missing file(s) {', '.join(missing)}")
    camera = load_camera_yaml(root / "camera.yaml")
    fr = _read_csv(root / "frames.csv", FRAMES_HEADER)
    if not np.array_equal(fr[:, 0], np.arange(len(fr))):
        raise UploadError(f"{root / 'frames.csv'}: frame indices must be 0, 1, 2, ... in order")
    frame_stamps = fr[:, 1].copy()
    _check_time_order(root / "frames.csv", frame_stamps, "frame timestamps")
    pz = _read_csv(root / "poses.csv", POSES_HEADER)
    _check_time_order(root / "poses.csv", pz[:, 0], "poses")
    poses = PoseTrack(pz[:, 0].copy(), np.ascontiguousarray(pz[:, 1:4]))
    scans = _read_scans(root / "scans.npz")
    meta: dict[str, Any] = {"format": FORMAT}
    if (root / "bundle.json").exists():
        doc = load_json(root / "bundle.json", error=UploadError, max_bytes=1_000_000)
        if not isinstance(doc, dict):
            raise UploadError(f"{root / 'bundle.json'}: expected a JSON object, got {type(doc).__name__}")
        meta.update(doc)
    n_frames = len(frame_stamps)
    for name, count in (("frames.csv", n_frames), ("poses.csv", len(poses)), ("scans.npz", len(scans))):
        if count == 0:
            raise UploadError(f"{root / name}: holds no rows (an upload needs frames, poses and scans)")
    _check_video(video, camera, n_frames, verify_frames)

    def stream() -> Iterator[Frame]:
        return _stream_video(video, frame_stamps)

    return Upload(camera, poses, scans, stream, n_frames, frame_stamps, root, meta)


def _check_video(video: Path, camera: CameraModel, n_frames: int, verify: bool) -> None:
    cap = cv2.VideoCapture(str(video))
    try:
        if not cap.isOpened():
            raise UploadError(f"{video}: cannot be opened as a video (truncated or not a video file)")
        w, h = int(cap.get(cv2.CAP_PROP_FRAME_WIDTH)), int(cap.get(cv2.CAP_PROP_FRAME_HEIGHT))
        declared = int(cap.get(cv2.CAP_PROP_FRAME_COUNT))
    finally:
        cap.release()
    if (w, h) != (camera.width, camera.height):
        raise UploadError(f"{video}: frames are {w} x {h}, camera.yaml says {camera.width} x {camera.height}")
    count = count_video_frames(video) if verify or declared <= 0 else declared
    if count < n_frames:
        raise UploadError(f"{video}: holds {count} frames but frames.csv lists {n_frames} (truncated video)")
    if count > n_frames:
        log.warning("%s holds %d frames, frames.csv lists %d; the extra frames are ignored", video, count, n_frames)


def _stream_video(video: Path, stamps: npt.NDArray[np.float64]) -> Iterator[Frame]:
    cap = cv2.VideoCapture(str(video))
    try:
        for i, t in enumerate(stamps):
            ok, img = cap.read()
            if not ok:
                raise UploadError(
                    f"{video}: ended after {i} frames but frames.csv lists {len(stamps)} (truncated video)"
                )
            yield Frame(i, float(t), np.asarray(img, dtype=np.uint8))
    finally:
        cap.release()
