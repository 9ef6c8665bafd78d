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

import heapq
import logging
import math
import shutil
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import numpy.typing as npt
from rosbags.highlevel import AnyReader, AnyReaderError
from rosbags.rosbag1 import Writer as Writer1
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as Writer2
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from ..errors import UploadError
from ..geometry import Pose2D
from .camera import CameraModel, MountPose
from .camera_io import camera_from_info, camera_info_arrays
from .records import Frame, PoseTrack, ScanSet, Upload
from .tf import TfTree, quaternion_from_matrix

log = logging.getLogger(__name__)

FloatArray = npt.NDArray[np.float64]

_TF_MESSAGE_DEF = "geometry_msgs/TransformStamped[] transforms"


@dataclass(frozen=True, slots=True)
class BagTopics:
    """Topic names of an upload bag."""

    image: str = "/camera/image_raw/compressed"
    camera_info: str = "/camera/camera_info"
    pose: str = "/amcl_pose"
    scan: str = "/scan"
    tf_static: str = "/tf_static"


@dataclass(frozen=True, slots=True)
class BagFrameIds:
    """tf frame names used when writing a bag."""

    map: str = "map"
    base: str = "base_link"
    camera: str = "camera_optical_frame"
    laser: str = "laser"


def _noop(done: int) -> None:
    """Progress callback that does nothing."""


def stamp_to_ns(t: float) -> int:
    """Seconds (float) to integer nanoseconds, rounded."""
    return round(t * 1e9)


class _Msgs:
    """Builds messages for one typestore (ROS 2 Humble or ROS 1 Noetic field spellings)."""

    def __init__(self, ros1: bool) -> None:
        self.ros1 = ros1
        self.ts = get_typestore(Stores.ROS1_NOETIC if ros1 else Stores.ROS2_HUMBLE)
        if "tf2_msgs/msg/TFMessage" not in self.ts.types:  # the Noetic store lacks it
            self.ts.register(get_types_from_msg(_TF_MESSAGE_DEF, "tf2_msgs/msg/TFMessage"))
        self.t = self.ts.types
        self.seq = 0

    def header(self, t: float, frame_id: str) -> Any:
        ns = stamp_to_ns(t)
        stamp = self.t["builtin_interfaces/msg/Time"](sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)
        if self.ros1:
            self.seq += 1
            return self.t["std_msgs/msg/Header"](seq=self.seq, stamp=stamp, frame_id=frame_id)
        return self.t["std_msgs/msg/Header"](stamp=stamp, frame_id=frame_id)

    def serialize(self, msg: Any) -> bytes:
        if self.ros1:
            return bytes(self.ts.serialize_ros1(msg, msg.__msgtype__))
        return bytes(self.ts.serialize_cdr(msg, msg.__msgtype__))

    def quaternion(self, q: npt.ArrayLike) -> Any:
        x, y, z, w = (float(v) for v in np.asarray(q))
        return self.t["geometry_msgs/msg/Quaternion"](x=x, y=y, z=z, w=w)

    def camera_info(self, t: float, frame_id: str, camera: CameraModel) -> Any:
        k, d, r, p = camera_info_arrays(camera)
        roi = self.t["sensor_msgs/msg/RegionOfInterest"](x_offset=0, y_offset=0, height=0, width=0, do_rectify=False)
        arrays = {"D": d, "K": k, "R": r, "P": p} if self.ros1 else {"d": d, "k": k, "r": r, "p": p}
        return self.t["sensor_msgs/msg/CameraInfo"](
            header=self.header(t, frame_id),
            height=camera.height,
            width=camera.width,
            distortion_model="plumb_bob",
            binning_x=0,
            binning_y=0,
            roi=roi,
            **arrays,
        )

    def image(self, t: float, frame_id: str, jpeg: npt.NDArray[np.uint8]) -> Any:
        return self.t["sensor_msgs/msg/CompressedImage"](
            header=self.header(t, frame_id), format="bgr8; jpeg compressed bgr8", data=jpeg
        )

    def pose(self, t: float, frame_id: str, xyyaw: FloatArray, cov: FloatArray) -> Any:
        g = self.t
        yaw = float(xyyaw[2])
        pose = g["geometry_msgs/msg/Pose"](
            position=g["geometry_msgs/msg/Point"](x=float(xyyaw[0]), y=float(xyyaw[1]), z=0.0),
            orientation=self.quaternion([0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)]),
        )
        pwc = g["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=cov)
        return g["geometry_msgs/msg/PoseWithCovarianceStamped"](header=self.header(t, frame_id), pose=pwc)

    def scan(self, t: float, frame_id: str, scans: ScanSet, i: int, inc: float, scan_time: float) -> Any:
        return self.t["sensor_msgs/msg/LaserScan"](
            header=self.header(t, frame_id),
            angle_min=float(scans.angles[0]),
            angle_max=float(scans.angles[-1]),
            angle_increment=inc,
            time_increment=0.0,
            scan_time=scan_time,
            range_min=scans.range_min,
            range_max=scans.range_max,
            ranges=np.ascontiguousarray(scans.ranges[i], dtype=np.float32),
            intensities=np.zeros(0, dtype=np.float32),
        )

    def tf(self, t: float, parent: str, child: str, rot: FloatArray, trans: FloatArray) -> Any:
        g = self.t
        tr = g["geometry_msgs/msg/Transform"](
            translation=g["geometry_msgs/msg/Vector3"](x=float(trans[0]), y=float(trans[1]), z=float(trans[2])),
            rotation=self.quaternion(quaternion_from_matrix(rot)),
        )
        return g["geometry_msgs/msg/TransformStamped"](
            header=self.header(t, parent), child_frame_id=child, transform=tr
        )


def _uniform_increment(scans: ScanSet) -> float:
    if scans.angles.size < 2:
        return 0.0
    steps = np.diff(scans.angles)
    if not np.allclose(steps, steps[0], rtol=1e-6, atol=1e-9):
        raise ValueError("LaserScan needs uniformly spaced beam angles")
    return float(steps[0])


def write_bag(
    path: str | Path,
    frames: Iterable[Frame],
    poses: PoseTrack,
    scans: ScanSet,
    camera: CameraModel,
    *,
    topics: BagTopics = BagTopics(),
    frame_ids: BagFrameIds = BagFrameIds(),
    jpeg_quality: int = 90,
    pose_sigma: tuple[float, float, float] = (0.05, 0.05, 0.03),
    progress: Callable[[int], None] = _noop,
) -> Path:
    """Write an upload as a rosbag2 MCAP bag (a folder), or a ROS1 bag when ``path`` ends in ``.bag``.

    Parameters
    ----------
    path
        Target; replaced if it exists. Written under a temporary name and renamed when complete.
    frames
        Frames in time order (consumed once, streaming); JPEG-encoded at ``jpeg_quality``.
    poses, scans, camera
        The pose track (published on ``topics.pose`` in ``frame_ids.map``), scans and camera.
    topics, frame_ids
        Topic and tf frame names.
    pose_sigma
        Standard deviations (m, m, rad) written into the pose covariance.
    progress
        Called with the number of frames written so far.

    Returns
    -------
    pathlib.Path
        The bag path.
    """
    out = Path(path)
    ros1 = out.suffix == ".bag"
    tmp_dir = out.with_name(f".{out.name}.partial")
    _remove(tmp_dir)
    tmp_dir.mkdir(parents=True)
    tmp = tmp_dir / out.name  # rosbag2 names its storage file after the bag folder
    m = _Msgs(ros1)
    inc = _uniform_increment(scans)
    scan_time = float(np.median(np.diff(scans.stamps))) if len(scans) > 1 else 0.0
    cov = np.zeros(36)
    cov[0], cov[7], cov[35] = pose_sigma[0] ** 2, pose_sigma[1] ** 2, pose_sigma[2] ** 2
    writer: Any = Writer1(tmp) if ros1 else Writer2(tmp, version=9, storage_plugin=StoragePlugin.MCAP)
    try:
        with writer:

            def conn(topic: str, typ: str) -> Any:
                return writer.add_connection(topic, typ, typestore=m.ts)

            c_img = conn(topics.image, "sensor_msgs/msg/CompressedImage")
            c_info = conn(topics.camera_info, "sensor_msgs/msg/CameraInfo")
            c_pose = conn(topics.pose, "geometry_msgs/msg/PoseWithCovarianceStamped")
            c_scan = conn(topics.scan, "sensor_msgs/msg/LaserScan")
            c_tf = conn(topics.tf_static, "tf2_msgs/msg/TFMessage")
            starts = [a[0] for a in (poses.stamps, scans.stamps) if a.size]
            t0 = float(min(starts)) if starts else 0.0
            rot_cam = camera.mount.rotation_optical()
            tfs = [
                m.tf(t0, frame_ids.base, frame_ids.camera, rot_cam, camera.mount.translation()),
                m.tf(
                    t0,
                    frame_ids.base,
                    frame_ids.laser,
                    _rz(scans.mount.yaw),
                    np.array([scans.mount.x, scans.mount.y, 0.0]),
                ),
            ]
            writer.write(c_tf, stamp_to_ns(t0), m.serialize(m.t["tf2_msgs/msg/TFMessage"](transforms=tfs)))
            n = 0
            for kind, t, payload in _merged(frames, poses, scans):
                ns = stamp_to_ns(t)
                if kind == 0:
                    frame = payload
                    ok, jpg = cv2.imencode(".jpg", frame.image, [cv2.IMWRITE_JPEG_QUALITY, int(jpeg_quality)])
                    if not ok:
                        raise ValueError(f"frame {frame.index}: JPEG encoding failed")
                    writer.write(c_info, ns, m.serialize(m.camera_info(t, frame_ids.camera, camera)))
                    jdata = np.asarray(jpg, dtype=np.uint8).reshape(-1)
                    writer.write(c_img, ns, m.serialize(m.image(t, frame_ids.camera, jdata)))
                    n += 1
                    progress(n)
                elif kind == 1:
                    writer.write(c_pose, ns, m.serialize(m.pose(t, frame_ids.map, poses.poses[payload], cov)))
                else:
                    msg = m.scan(t, frame_ids.laser, scans, payload, inc, scan_time)
                    writer.write(c_scan, ns, m.serialize(msg))
    except BaseException:
        _remove(tmp_dir)
        raise
    _remove(out)
    tmp.rename(out)
    tmp_dir.rmdir()
    log.info("wrote bag %s: %d frames, %d poses, %d scans", out, n, len(poses), len(scans))
    return out


def _rz(yaw: float) -> FloatArray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _remove(p: Path) -> None:
    if p.is_dir():
        shutil.rmtree(p)
    elif p.exists():
        p.unlink()


def _merged(frames: Iterable[Frame], poses: PoseTrack, scans: ScanSet) -> Iterator[tuple[int, float, Any]]:
    """All messages in time order as ``(kind, stamp, payload)``: 0 frame, 1 pose index, 2 scan index."""
    fr = ((0, float(f.stamp), f) for f in frames)
    po = ((1, float(t), i) for i, t in enumerate(poses.stamps))
    sc = ((2, float(t), i) for i, t in enumerate(scans.stamps))
    return heapq.merge(fr, po, sc, key=lambda e: (e[1], e[0]))


def _stamp(msg: Any) -> float:
    st = msg.header.stamp
    return float(st.sec) + float(st.nanosec) * 1e-9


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
    topics: BagTopics = BagTopics(),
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
    try:
        with _open(bag) as reader:
            return _read_meta(bag, reader, topics, camera, base_frame)
    except (AnyReaderError, OSError) as exc:
        raise UploadError(f"{bag}: cannot be read as a bag ({exc})") from None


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
        arr = np.asarray(st)
        bad = np.flatnonzero(np.diff(arr) < 0)
        if bad.size:
            raise UploadError(
                f"{bag}: {name} header stamps go backwards at message {int(bad[0]) + 1} "
                f"({arr[bad[0]]:.9f} -> {arr[bad[0] + 1]:.9f})"
            )
    if scan_meta is None:
        raise UploadError(f"{bag}: {topics.scan} has no messages")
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
