"""The bag upload: rosbag2 (MCAP) written and read with ``rosbags``; ROS1 ``.bag`` files read (and written) too.

Topics (configurable with :class:`BagTopics`; format in ``docs/upload_format.md``):

- ``/camera/image_raw/compressed`` ``sensor_msgs/msg/CompressedImage`` (JPEG; ``sensor_msgs/msg/Image`` in
  ``bgr8``/``rgb8``/``mono8`` is read too),
- ``/camera/camera_info`` ``sensor_msgs/msg/CameraInfo`` (one per frame; the first is used),
- ``/amcl_pose`` ``geometry_msgs/msg/PoseWithCovarianceStamped`` (map frame),
- ``/scan`` ``sensor_msgs/msg/LaserScan``,
- ``/tf_static`` ``tf2_msgs/msg/TFMessage``: base_link -> camera optical frame, base_link -> laser.

Times are header stamps; each message's log time is its header stamp.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import numpy.typing as npt
from rosbags.highlevel import AnyReader, AnyReaderError
from rosbags.typesys import Stores, get_typestore

from ..camera import CameraModel, MountPose
from ..errors import UploadError
from ..geometry import Pose2D
from ..inputs import load_yaml
from .bag_topics import DEFAULT_TOPICS, stamp_to_seconds
from .bag_topics import BagFrameIds as BagFrameIds
from .bag_topics import BagTopics as BagTopics
from .camera_io import camera_from_info
from .records import Frame, PoseTrack, ScanSet, Upload
from .rosbag_writer import write_bag as write_bag
from .tf import TfTree

log = logging.getLogger(__name__)


def _stamp(msg: Any) -> float:
    st = msg.header.stamp
    return stamp_to_seconds(st.sec, st.nanosec)


def _yaw(q: Any) -> float:
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def _decode_image(reader: AnyReader, raw: bytes, msgtype: str, where: str) -> tuple[float, npt.NDArray[np.uint8]]:
    msg: Any = reader.deserialize(raw, msgtype)
    if msgtype.endswith("CompressedImage"):
        img = cv2.imdecode(np.asarray(msg.data, dtype=np.uint8), cv2.IMREAD_COLOR)
        if img is None:
            raise UploadError(f"{where}: image at {_stamp(msg):.9f} s cannot be decoded ({msg.format})")
        return _stamp(msg), np.asarray(img, dtype=np.uint8)
    enc = str(msg.encoding).lower()
    chans = {"bgr8": 3, "rgb8": 3, "mono8": 1}.get(enc)
    if chans is None:
        raise UploadError(f"{where}: raw image encoding '{msg.encoding}' not supported (bgr8, rgb8, mono8)")
    rows = np.asarray(msg.data, dtype=np.uint8).reshape(msg.height, msg.step)
    img = rows[:, : msg.width * chans].reshape(msg.height, msg.width, chans)
    conv = {"rgb8": cv2.COLOR_RGB2BGR, "mono8": cv2.COLOR_GRAY2BGR}.get(enc)
    out = cv2.cvtColor(img, conv) if conv is not None else img.copy()
    return _stamp(msg), np.asarray(out, dtype=np.uint8)


def _open(path: Path) -> AnyReader:
    return AnyReader([path], default_typestore=get_typestore(Stores.ROS2_HUMBLE))


def _bag_path(path: str | Path) -> Path:
    p = Path(path)
    if p.suffix == ".mcap" and p.is_file() and (p.parent / "metadata.yaml").is_file():
        return p.parent  # a rosbag2 storage file inside its bag folder
    if not p.exists():
        raise UploadError(f"{p}: bag not found")
    return p


def read_bag(
    path: str | Path,
    topics: BagTopics = DEFAULT_TOPICS,
    *,
    camera: CameraModel | None = None,
    base_frame: str = "base_link",
) -> Upload:
    """Read an upload bag: rosbag2 (MCAP or SQLite3 folder) or ROS1 ``.bag``.

    Parameters
    ----------
    path
        The rosbag2 folder (or the ``.mcap`` file inside it) or a ROS1 ``.bag`` file.
    topics
        Topic names to read.
    camera
        A camera model (e.g. from ``camera.yaml``) overriding ``camera_info`` and ``tf_static``; needed when
        the bag has neither.
    base_frame
        The robot's tf frame.

    Returns
    -------
    Upload
        Poses and scans in memory; frames streamed from the bag by :attr:`Upload.frames`.

    Raises
    ------
    UploadError
        The bag cannot be opened, a topic is missing (the message lists the topics the bag has), stamps go
        backwards, the tf tree does not link the camera to ``base_frame``, or scans change their beam layout.
    """
    bag = _bag_path(path)
    if bag.is_dir():
        _check_metadata(bag / "metadata.yaml")
    try:
        with _open(bag) as reader:
            return _read_meta(bag, reader, topics, camera, base_frame)
    except (AnyReaderError, OSError, UnicodeDecodeError, KeyError, ValueError, TypeError, IndexError) as exc:
        if isinstance(exc, UploadError):
            raise
        detail = " ".join(str(exc).split()) or type(exc).__name__
        raise UploadError(f"{bag}: cannot be read as a bag ({detail[:300]})") from None


def _check_metadata(path: Path) -> None:
    """Refuse a rosbag2 ``metadata.yaml`` that is not UTF-8, not YAML, has aliases or is not a bag's metadata."""
    if not path.exists():
        raise UploadError(f"{path.parent}: a rosbag2 folder needs metadata.yaml (not found)")
    doc = load_yaml(path, error=UploadError, max_bytes=16_000_000)
    if not isinstance(doc, dict) or not isinstance(doc.get("rosbag2_bagfile_information"), dict):
        raise UploadError(f"{path}: not rosbag2 metadata (no 'rosbag2_bagfile_information' mapping)")


def _read_meta(bag: Path, reader: AnyReader, topics: BagTopics, camera: CameraModel | None, base_frame: str) -> Upload:
    have = {c.topic: c.msgtype for c in reader.connections}
    need = [topics.image, topics.pose, topics.scan]
    if camera is None:
        need += [topics.camera_info, topics.tf_static]
    missing = [t for t in need if t not in have]
    if missing:
        listing = ", ".join(f"{t} ({typ})" for t, typ in sorted(have.items())) or "no topics"
        raise UploadError(f"{bag}: missing topic(s) {', '.join(missing)}; the bag has {listing}")
    wanted = {topics.image, topics.pose, topics.scan, topics.camera_info, topics.tf_static}
    conns = [c for c in reader.connections if c.topic in wanted]
    pose_t: list[float] = []
    pose_v: list[tuple[float, float, float]] = []
    scan_t: list[float] = []
    scan_r: list[npt.NDArray[np.float32]] = []
    frame_t: list[float] = []
    scan_meta: Any = None
    info: Any = None
    image_frame = ""
    tree = TfTree()
    for con, _, raw in reader.messages(connections=conns):
        if con.topic == topics.image:
            frame_t.append(_image_stamp(reader, raw, con.msgtype))
            continue
        msg: Any = reader.deserialize(raw, con.msgtype)
        if con.topic == topics.pose:
            p = msg.pose.pose
            pose_t.append(_stamp(msg))
            pose_v.append((float(p.position.x), float(p.position.y), _yaw(p.orientation)))
        elif con.topic == topics.scan:
            layout = (len(msg.ranges), float(msg.angle_min), float(msg.angle_increment))
            if scan_meta is None:
                scan_meta = (layout, msg)
            elif layout[0] != scan_meta[0][0] or not np.allclose(layout[1:], scan_meta[0][1:], atol=1e-6):
                raise UploadError(f"{bag}: {topics.scan} changes its beam layout at {_stamp(msg):.9f} s")
            scan_t.append(_stamp(msg))
            scan_r.append(np.asarray(msg.ranges, dtype=np.float32))
        elif con.topic == topics.camera_info and info is None:
            info = msg
        elif con.topic == topics.tf_static:
            for tr in msg.transforms:
                tree.add(tr)
    for name, st in ((topics.pose, pose_t), (topics.scan, scan_t), (topics.image, frame_t)):
        if not st:
            raise UploadError(f"{bag}: {name} has no messages (an upload needs frames, poses and scans)")
        arr = np.asarray(st)
        bad = np.flatnonzero(np.diff(arr) < 0)
        if bad.size:
            raise UploadError(
                f"{bag}: {name} header stamps go backwards at message {int(bad[0]) + 1} "
                f"({arr[bad[0]]:.9f} -> {arr[bad[0] + 1]:.9f})"
            )
    if scan_meta is None:  # unreachable after the check above; keeps the reader honest if it changes
        raise UploadError(f"{bag}: {topics.scan} has no messages (an upload needs frames, poses and scans)")
    (nb, amin, ainc), first = scan_meta
    laser_frame = str(first.header.frame_id)
    laser_mount = tree.planar(laser_frame, base_frame)
    if laser_mount is None:
        log.warning("%s: no tf from %s to %s; assuming the laser at the base origin", bag, laser_frame, base_frame)
        laser_mount = Pose2D(0.0, 0.0, 0.0)
    scans = ScanSet.from_increment(
        np.asarray(scan_t),
        amin,
        ainc,
        np.stack(scan_r) if scan_r else np.zeros((0, nb), np.float32),
        float(first.range_min),
        float(first.range_max),
        laser_mount,
    )
    if camera is None:
        if info is None:
            raise UploadError(f"{bag}: {topics.camera_info} has no messages")
        image_frame = str(info.header.frame_id)
        found = tree.lookup(image_frame, base_frame)
        if found is None:
            raise UploadError(
                f"{bag}: {topics.tf_static} has no transform from {base_frame} to the camera frame "
                f"'{image_frame}' (frames: {', '.join(tree.frames()) or 'none'})"
            )
        k = info.K if hasattr(info, "K") else info.k
        d = info.D if hasattr(info, "D") else info.d
        camera = camera_from_info(
            info.width, info.height, k, d, MountPose.from_optical(*found), where=f"{bag} {topics.camera_info}"
        )
    poses = PoseTrack(np.asarray(pose_t, dtype=np.float64), np.asarray(pose_v, dtype=np.float64).reshape(-1, 3))
    stamps = np.asarray(frame_t, dtype=np.float64)
    image_topic = topics.image

    def stream() -> Iterator[Frame]:
        return _stream_frames(bag, image_topic)

    meta = {"format": "rosbag1" if bag.suffix == ".bag" else "rosbag2", "topics": dict(have)}
    return Upload(camera, poses, scans, stream, int(stamps.size), stamps, bag, meta)


def _image_stamp(reader: AnyReader, raw: bytes, msgtype: str) -> float:
    """Return the header stamp of an image message."""
    msg: Any = reader.deserialize(raw, msgtype)
    return _stamp(msg)


def _stream_frames(bag: Path, topic: str) -> Iterator[Frame]:
    try:
        with _open(bag) as reader:
            conns = [c for c in reader.connections if c.topic == topic]
            for i, (con, _, raw) in enumerate(reader.messages(connections=conns)):
                t, img = _decode_image(reader, raw, con.msgtype, f"{bag} {topic}")
                yield Frame(i, t, img)
    except (AnyReaderError, OSError) as exc:
        raise UploadError(f"{bag}: cannot be read as a bag ({exc})") from None
