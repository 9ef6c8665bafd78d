"""Shelf faces as vertical planes: ray intersection, pixels onto the shelf face, plane homographies."""

from __future__ import annotations

import math

import numpy as np
import pytest

from retailmap.camera import CameraModel, project_points
from retailmap.geometry import Pose2D
from retailmap.planes import VerticalPlane, intersect_vertical_plane, pixels_to_shelf, plane_homography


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
