"""Camera model: projection and back-projection, the mount rotation, lens distortion."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from retailmap.camera import CameraModel, MountPose, distortion_maps, pixel_rays, project_points
from retailmap.geometry import Pose2D
from retailmap.upload.tf import matrix_from_quaternion, quaternion_from_matrix


def test_default_camera_is_640x480_with_60_degree_fov() -> None:
    """The default camera is 640 x 480, ~60 degrees wide, 0.46 m up, looking along -y of base_link."""
    cam = CameraModel()
    assert (cam.width, cam.height) == (640, 480)
    assert math.degrees(cam.hfov) == pytest.approx(60.0, abs=0.01)
    assert cam.mount.z == pytest.approx(0.46)
    assert cam.bearing_in_base() == pytest.approx(-math.pi / 2)
    rot, centre = cam.optical_in_map(Pose2D(0.0, 0.0, 0.0))
    np.testing.assert_allclose(rot[:, 2], [0.0, -1.0, 0.0], atol=1e-12)  # optical z: robot's right
    np.testing.assert_allclose(rot[:, 1], [0.0, 0.0, -1.0], atol=1e-12)  # optical y: down
    np.testing.assert_allclose(centre, [0.0, 0.0, 0.46])


def test_point_to_the_right_lands_at_the_image_centre() -> None:
    """A point straight to the robot's right at camera height projects to the image centre."""
    cam = CameraModel()
    pose = Pose2D(1.0, 2.0, 0.3)
    right = np.array([math.sin(pose.yaw), -math.cos(pose.yaw)])
    p = np.array([[*(np.array([pose.x, pose.y]) + 2.0 * right), 0.46]])
    uv, vis = project_points(cam, pose, p)
    assert vis[0]
    np.testing.assert_allclose(uv[0], [319.5, 239.5], atol=1e-9)


def test_hand_checked_pixel() -> None:
    """Robot at the origin facing +x: a point 2 m to the right, 0.3 m ahead, 0.2 m above the camera.

    Optical X = -0.3 (ahead is the camera's left), Y = -0.2 (up), Z = 2, so
    u = 319.5 - 554.256 * 0.15 = 236.36, v = 239.5 - 554.256 * 0.1 = 184.07.
    """
    cam = CameraModel()
    uv, vis = project_points(cam, Pose2D(0.0, 0.0, 0.0), [[0.3, -2.0, 0.66]])
    f = 320.0 / math.tan(math.radians(30.0))
    assert vis[0]
    np.testing.assert_allclose(uv[0], [319.5 - f * 0.15, 239.5 - f * 0.1], atol=1e-9)
    assert uv[0, 0] == pytest.approx(236.36, abs=0.01)


def test_points_behind_or_outside_are_not_visible() -> None:
    """Points behind the camera, or outside the field of view, are flagged invisible."""
    cam = CameraModel()
    pts = [[0.0, 2.0, 0.46], [5.0, -1.0, 0.46], [0.0, -1.0, 0.46]]
    _, vis = project_points(cam, Pose2D(0.0, 0.0, 0.0), pts)
    assert vis.tolist() == [False, False, True]


_DIST = st.tuples(*(st.floats(-0.05, 0.05) for _ in range(5)))


@settings(max_examples=60, deadline=None)
@given(
    x=st.floats(-20, 20),
    y=st.floats(-20, 20),
    yaw=st.floats(-math.pi, math.pi),
    u=st.floats(0, 639),
    v=st.floats(0, 479),
    depth=st.floats(0.3, 5.0),
    dist=_DIST,
    pitch=st.floats(-0.3, 0.3),
)
def test_back_projection_round_trip(
    x: float,
    y: float,
    yaw: float,
    u: float,
    v: float,
    depth: float,
    dist: tuple[float, float, float, float, float],
    pitch: float,
) -> None:
    """project(origin + s * ray(pixel)) == pixel, with distortion and a tilted mount."""
    cam = CameraModel(distortion=dist, mount=MountPose(0.1, -0.05, 0.46, 0.0, pitch, -math.pi / 2))
    pose = Pose2D(x, y, yaw)
    origin, dirs = pixel_rays(cam, pose, [[u, v]])
    assert np.linalg.norm(dirs[0]) == pytest.approx(1.0)
    uv, vis = project_points(cam, pose, origin + depth * dirs)
    assert vis[0]
    np.testing.assert_allclose(uv[0], [u, v], atol=1e-6)


@settings(max_examples=40, deadline=None)
@given(roll=st.floats(-1.0, 1.0), pitch=st.floats(-1.4, 1.4), yaw=st.floats(-3.1, 3.1))
def test_mount_from_optical_round_trip(roll: float, pitch: float, yaw: float) -> None:
    """MountPose -> optical rotation -> quaternion -> rotation -> MountPose is the identity."""
    m = MountPose(0.1, 0.2, 0.5, roll, pitch, yaw)
    rot = matrix_from_quaternion(quaternion_from_matrix(m.rotation_optical()))
    back = MountPose.from_optical(rot, m.translation())
    np.testing.assert_allclose([back.roll, back.pitch, back.yaw], [roll, pitch, yaw], atol=1e-9)


def test_distortion_maps() -> None:
    """Zero distortion gives identity maps; with distortion a distorted pixel maps to its pinhole position."""
    mx, my = distortion_maps(CameraModel(width=64, height=48, fx=55.0, fy=55.0, cx=31.5, cy=23.5))
    np.testing.assert_allclose(mx[10, 20], 20.0, atol=1e-4)
    np.testing.assert_allclose(my[10, 20], 10.0, atol=1e-4)
    cam = CameraModel(width=64, height=48, fx=55.0, fy=55.0, cx=31.5, cy=23.5, distortion=(-0.2, 0.0, 0.0, 0.0, 0.0))
    mx, my = distortion_maps(cam)
    pinhole = np.array([mx[5, 3], my[5, 3]])
    xy = (pinhole - [31.5, 23.5]) / 55.0
    from retailmap.camera import distort_normalized

    back = distort_normalized(cam, xy[None]) * 55.0 + [31.5, 23.5]
    np.testing.assert_allclose(back[0], [3.0, 5.0], atol=1e-3)
