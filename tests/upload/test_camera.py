"""Camera model: projection and back-projection, the shelf plane, camera.yaml and CameraInfo layouts."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from retailmap.camera import CameraModel, MountPose, distortion_maps, pixel_rays, project_points
from retailmap.errors import UploadError
from retailmap.geometry import Pose2D
from retailmap.planes import VerticalPlane, intersect_vertical_plane, pixels_to_shelf, plane_homography
from retailmap.upload.camera_io import camera_info_arrays, load_camera_yaml, save_camera_yaml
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


def test_ray_plane_intersection() -> None:
    """A ray hits the plane x = 3 where expected; parallel rays and rays pointing away miss."""
    plane = VerticalPlane(np.array([3.0, 7.0]), np.array([-1.0, 0.0]))
    pts, ok = intersect_vertical_plane([0.0, 0.0, 1.0], [[1.0, 0.0, 0.5], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]], plane)
    assert ok.tolist() == [True, False, False]
    np.testing.assert_allclose(pts[0], [3.0, 0.0, 2.5])
    assert np.isnan(pts[1]).all()


def test_pixels_to_shelf_puts_pixels_on_the_shelf_face() -> None:
    """With the shelf 0.61 m to the right, the image centre lands at the laser hit, others on the plane."""
    cam = CameraModel()
    pose = Pose2D(2.0, 1.0, math.pi / 2)  # facing +y: the right is +x
    pts, ok = pixels_to_shelf(cam, pose, [[319.5, 239.5], [10.0, 400.0]], 0.61)
    assert ok.all()
    np.testing.assert_allclose(pts[0], [2.61, 1.0, 0.46], atol=1e-9)
    assert pts[1, 0] == pytest.approx(2.61)
    uv, vis = project_points(cam, pose, pts)
    np.testing.assert_allclose(uv[1], [10.0, 400.0], atol=1e-6)
    assert vis.all()


def test_laser_mount_offset_moves_the_plane() -> None:
    """A laser 0.2 m to the right of base_link measures 0.41 m to a shelf 0.61 m to the right."""
    pts, _ = pixels_to_shelf(CameraModel(), Pose2D(0.0, 0.0, 0.0), [[319.5, 239.5]], 0.41, Pose2D(0.0, -0.2, 0.0))
    np.testing.assert_allclose(pts[0], [0.0, -0.61, 0.46], atol=1e-9)


@settings(max_examples=40, deadline=None)
@given(roll=st.floats(-1.0, 1.0), pitch=st.floats(-1.4, 1.4), yaw=st.floats(-3.1, 3.1))
def test_mount_from_optical_round_trip(roll: float, pitch: float, yaw: float) -> None:
    """MountPose -> optical rotation -> quaternion -> rotation -> MountPose is the identity."""
    m = MountPose(0.1, 0.2, 0.5, roll, pitch, yaw)
    rot = matrix_from_quaternion(quaternion_from_matrix(m.rotation_optical()))
    back = MountPose.from_optical(rot, m.translation())
    np.testing.assert_allclose([back.roll, back.pitch, back.yaw], [roll, pitch, yaw], atol=1e-9)


def test_camera_yaml_round_trip(tmp_path: Path) -> None:
    """save_camera_yaml then load_camera_yaml returns the same camera."""
    cam = CameraModel(
        fx=500.0,
        fy=501.0,
        cx=300.0,
        cy=250.0,
        distortion=(-0.1, 0.01, 0.001, -0.002, 0.0),
        mount=MountPose(0.1, -0.2, 0.5, 0.0, 0.05, -1.5),
    )
    assert load_camera_yaml(save_camera_yaml(tmp_path / "camera.yaml", cam)) == cam


def test_camera_yaml_missing_fields_are_named(tmp_path: Path) -> None:
    """A camera.yaml without the mount's z and without distortion names both in one error."""
    doc = yaml.safe_load(
        yaml.safe_dump(
            {
                "image_width": 640,
                "image_height": 480,
                "camera_matrix": {"data": [500, 0, 320, 0, 500, 240, 0, 0, 1]},
                "mount": {"x": 0, "y": 0, "roll": 0, "pitch": 0, "yaw": 0},
            }
        )
    )
    p = tmp_path / "camera.yaml"
    p.write_text(yaml.safe_dump(doc))
    with pytest.raises(UploadError, match=r"camera\.yaml: missing field\(s\) distortion_coefficients, mount\.z"):
        load_camera_yaml(p)


def test_camera_info_layout() -> None:
    """CameraInfo K is row-major [fx 0 cx; 0 fy cy; 0 0 1], P = [K | 0], R the identity."""
    k, d, r, p = camera_info_arrays(CameraModel(fx=500.0, fy=510.0, cx=320.0, cy=240.0))
    assert k.tolist() == [500.0, 0.0, 320.0, 0.0, 510.0, 240.0, 0.0, 0.0, 1.0]
    assert p.tolist() == [500.0, 0.0, 320.0, 0.0, 0.0, 510.0, 240.0, 0.0, 0.0, 0.0, 1.0, 0.0]
    assert r.tolist() == np.eye(3).reshape(9).tolist() and d.shape == (5,)


def test_plane_homography_matches_project_points() -> None:
    """The homography of a shelf patch maps plane coordinates to the pixels project_points gives."""
    cam = CameraModel()
    pose = Pose2D(1.0, 1.0, 0.2)
    right = np.array([math.sin(0.2), -math.cos(0.2), 0.0])
    along = np.array([math.cos(0.2), math.sin(0.2), 0.0])
    origin = np.array([1.0, 1.0, 0.8]) + 0.61 * right - 0.3 * along
    u_axis, v_axis = 0.001 * along, np.array([0.0, 0.0, -0.001])  # 1 mm texture pixels, rows going down
    h, front = plane_homography(cam, pose, origin, u_axis, v_axis)
    ab = np.array([[0.0, 0.0], [600.0, 0.0], [300.0, 500.0], [600.0, 700.0]])
    pts = origin + ab[:, :1] * u_axis + ab[:, 1:] * v_axis
    uv, vis = project_points(cam, pose, pts)
    hom = np.concatenate([ab, np.ones((4, 1))], axis=1) @ h.T
    np.testing.assert_allclose(hom[:, :2] / hom[:, 2:], uv, atol=1e-9)
    assert (np.concatenate([ab, np.ones((4, 1))], axis=1) @ front > 0).all() and vis.any()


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
