"""Bags written by other tools: raw sensor_msgs/Image frames and a tf chain base_link -> camera_link -> optical."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from retailmap.camera import R_BODY_OPTICAL, rotation_rpy
from retailmap.upload.rosbag import BagTopics, read_bag
from retailmap.upload.tf import quaternion_from_matrix


def _write(path: Path) -> np.ndarray:
    ts = get_typestore(Stores.ROS2_HUMBLE)
    t = ts.types
    img = np.zeros((24, 32, 3), np.uint8)
    img[:, :, 0] = 200  # red in RGB order
    img[5, 7] = (1, 2, 3)

    def hdr(sec: int, frame: str) -> object:
        return t["std_msgs/msg/Header"](stamp=t["builtin_interfaces/msg/Time"](sec=sec, nanosec=0), frame_id=frame)

    def tf(parent: str, child: str, rot: np.ndarray, xyz: tuple[float, float, float]) -> object:
        q = quaternion_from_matrix(rot)
        return t["geometry_msgs/msg/TransformStamped"](
            header=hdr(1, parent),
            child_frame_id=child,
            transform=t["geometry_msgs/msg/Transform"](
                translation=t["geometry_msgs/msg/Vector3"](x=xyz[0], y=xyz[1], z=xyz[2]),
                rotation=t["geometry_msgs/msg/Quaternion"](x=q[0], y=q[1], z=q[2], w=q[3]),
            ),
        )

    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        c_img = w.add_connection("/cam/image", "sensor_msgs/msg/Image", typestore=ts)
        c_info = w.add_connection("/cam/info", "sensor_msgs/msg/CameraInfo", typestore=ts)
        c_pose = w.add_connection("/amcl_pose", "geometry_msgs/msg/PoseWithCovarianceStamped", typestore=ts)
        c_scan = w.add_connection("/scan", "sensor_msgs/msg/LaserScan", typestore=ts)
        c_tf = w.add_connection("/tf_static", "tf2_msgs/msg/TFMessage", typestore=ts)
        msg = t["tf2_msgs/msg/TFMessage"](
            transforms=[
                tf("base_link", "camera_link", rotation_rpy(0.0, 0.1, -math.pi / 2), (0.1, -0.2, 0.5)),
                tf("camera_link", "cam_optical", R_BODY_OPTICAL, (0.0, 0.0, 0.0)),
            ]
        )
        w.write(c_tf, 1_000_000_000, ts.serialize_cdr(msg, msg.__msgtype__))
        for sec in (1, 2, 3):
            ns = sec * 1_000_000_000
            im = t["sensor_msgs/msg/Image"](
                header=hdr(sec, "cam_optical"),
                height=24,
                width=32,
                encoding="rgb8",
                is_bigendian=0,
                step=96,
                data=img.reshape(-1),
            )
            w.write(c_img, ns, ts.serialize_cdr(im, im.__msgtype__))
            roi = t["sensor_msgs/msg/RegionOfInterest"](x_offset=0, y_offset=0, height=0, width=0, do_rectify=False)
            info = t["sensor_msgs/msg/CameraInfo"](
                header=hdr(sec, "cam_optical"),
                height=24,
                width=32,
                distortion_model="plumb_bob",
                d=np.zeros(5),
                k=np.array([30.0, 0, 15.5, 0, 30.0, 11.5, 0, 0, 1]),
                r=np.eye(3).reshape(9),
                p=np.zeros(12),
                binning_x=0,
                binning_y=0,
                roi=roi,
            )
            w.write(c_info, ns, ts.serialize_cdr(info, info.__msgtype__))
            pose = t["geometry_msgs/msg/Pose"](
                position=t["geometry_msgs/msg/Point"](x=float(sec), y=2.0, z=0.0),
                orientation=t["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=math.sin(0.25), w=math.cos(0.25)),
            )
            pm = t["geometry_msgs/msg/PoseWithCovarianceStamped"](
                header=hdr(sec, "map"),
                pose=t["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=np.zeros(36)),
            )
            w.write(c_pose, ns, ts.serialize_cdr(pm, pm.__msgtype__))
            sc = t["sensor_msgs/msg/LaserScan"](
                header=hdr(sec, "base_link"),
                angle_min=-1.0,
                angle_max=1.0,
                angle_increment=0.5,
                time_increment=0.0,
                scan_time=0.1,
                range_min=0.1,
                range_max=10.0,
                ranges=np.full(5, 2.0, np.float32),
                intensities=np.zeros(0, np.float32),
            )
            w.write(c_scan, ns, ts.serialize_cdr(sc, sc.__msgtype__))
    return img


def test_raw_image_topic_and_tf_chain(tmp_path: Path) -> None:
    """rgb8 frames arrive as BGR; the mount comes from the chained transforms; poses, scans decode."""
    img = _write(tmp_path / "other")
    up = read_bag(tmp_path / "other", BagTopics(image="/cam/image", camera_info="/cam/info"))
    m = up.camera.mount
    assert (m.x, m.y, m.z) == pytest.approx((0.1, -0.2, 0.5))
    assert (m.roll, m.pitch, m.yaw) == pytest.approx((0.0, 0.1, -math.pi / 2))
    assert (up.camera.width, up.camera.fx, up.camera.cx) == (32, 30.0, 15.5)
    frames = list(up.frames())
    assert [f.stamp for f in frames] == [1.0, 2.0, 3.0]
    np.testing.assert_array_equal(frames[0].image, img[:, :, ::-1])
    np.testing.assert_allclose(up.poses.poses[1], [2.0, 2.0, 0.5])
    np.testing.assert_allclose(up.scans.angles, [-1.0, -0.5, 0.0, 0.5, 1.0])
    assert up.scans.mount == (0.0, 0.0, 0.0)
