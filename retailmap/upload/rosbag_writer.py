"""Writing an upload as a rosbag2 MCAP bag (or a ROS1 ``.bag``) with ``rosbags``; the topics are in ``rosbag.py``."""

from __future__ import annotations

import heapq
import logging
import math
import shutil
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import numpy.typing as npt
from rosbags.rosbag1 import Writer as Writer1
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as Writer2
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from ..camera import CameraModel
from .bag_topics import DEFAULT_FRAME_IDS, DEFAULT_TOPICS, BagFrameIds, BagTopics, stamp_to_ns
from .camera_io import camera_info_arrays
from .records import Frame, PoseTrack, ScanSet
from .tf import quaternion_from_matrix

log = logging.getLogger(__name__)

FloatArray = npt.NDArray[np.float64]

_TF_MESSAGE_DEF = "geometry_msgs/TransformStamped[] transforms"


def _noop(done: int) -> None:
    """Progress callback that does nothing."""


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
    topics: BagTopics = DEFAULT_TOPICS,
    frame_ids: BagFrameIds = DEFAULT_FRAME_IDS,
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
