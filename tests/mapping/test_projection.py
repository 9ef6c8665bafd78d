import math

import numpy as np
import pytest

from retailmap.camera import CameraModel, project_points
from retailmap.geometry import Pose2D
from retailmap.mapping.projection import (
    ProjectionParams,
    face_normal,
    project_pixels,
    shelf_level,
    view_depth,
    view_of_frame,
)
from retailmap.shelves.records import ShelfSide

# a face along y = 0 from x = 0 to x = 4, driven eastward at y = 0.61: the shelf (south) is on the robot's right
SIDE = ShelfSide(
    3, 1, 0, np.array([0.0, 0.61]), np.array([4.0, 0.61]), np.array([0.0, 0.0]), np.array([4.0, 0.0]), 0.61
)
POSE = Pose2D(2.0, 0.61, 0.0)
CAM = CameraModel()
P = ProjectionParams()


def test_face_normal_points_to_the_aisle():
    """The face normal points from the shelf toward the driving line."""
    np.testing.assert_allclose(face_normal(SIDE), [0.0, 1.0], atol=1e-12)


def test_view_finds_side_and_uses_laser():
    """The optical axis meets the face 0.61 m away; a matching laser range gives a view through its hit."""
    view, why = view_of_frame(CAM, POSE, [SIDE], 0.61, np.array([2.0, 0.61]), P)
    assert why == "" and view is not None and view.side is SIDE
    assert view.map_distance_m == pytest.approx(0.61)
    np.testing.assert_allclose(view.plane.point, [2.0, 0.0], atol=1e-9)


def test_view_skips_with_reasons():
    """No face in view, no laser range, and a laser range far shorter than the face are skip reasons."""
    away = Pose2D(2.0, 0.61, math.pi)  # camera looks north, away from the face
    assert view_of_frame(CAM, away, [SIDE], 0.61, np.array([2.0, 0.61]), P) == (None, "no_side")
    assert view_of_frame(CAM, POSE, [SIDE], None, np.array([2.0, 0.61]), P) == (None, "no_range")
    assert view_of_frame(CAM, POSE, [SIDE], 0.2, np.array([2.0, 0.61]), P) == (None, "occluded")


@pytest.mark.parametrize(("x", "z"), [(2.0, 0.3), (1.8, 0.6), (2.25, 0.5)])
def test_pixels_round_trip_to_along_and_level(x, z):
    """A point on the face, projected to a pixel and back, lands at its along-side position and level."""
    uv, vis = project_points(CAM, POSE, np.array([[x, 0.0, z]]))
    assert vis[0]
    view, _ = view_of_frame(CAM, POSE, [SIDE], 0.61, np.array([2.0, 0.61]), P)
    pts, along, level, ok = project_pixels(CAM, POSE, view, uv, P)
    assert ok[0]
    np.testing.assert_allclose(pts[0], [x, 0.0, z], atol=1e-6)
    assert along[0] == pytest.approx(x, abs=1e-6)
    assert level[0] == (0 if z < 0.465 else 1)


def test_laser_corrects_pose_error_across_the_aisle():
    """With the pose 5 cm too far from the shelf, the laser-placed plane still puts points on the true face."""
    true_uv, _ = project_points(CAM, POSE, np.array([[2.1, 0.0, 0.4]]))
    wrong = Pose2D(2.0, 0.66, 0.0)
    view, _ = view_of_frame(CAM, wrong, [SIDE], 0.61, np.array([2.0, 0.66]), P)
    pts, _, _, _ = project_pixels(CAM, wrong, view, true_uv, P)
    assert pts[0, 1] == pytest.approx(0.05, abs=1e-9)  # the face as the laser sees it from the wrong pose
    assert abs(pts[0, 0] - 2.1) < 0.02 and abs(pts[0, 2] - 0.4) < 0.01


def test_shelf_level_nearest():
    """Heights between or beyond levels go to the nearest level."""
    assert shelf_level([0.1, 0.3, 0.46, 0.47, 0.9], ((0.2, 0.45), (0.48, 0.73))).tolist() == [0, 0, 0, 1, 1]


@pytest.mark.parametrize("yaw", [0.0, 0.2, -0.35])
def test_view_depth_sets_the_image_scale(yaw):
    """Depth is the distance along the optical axis to the face: fx / depth pixels per metre at the centre."""
    pose = Pose2D(2.0, 0.61, yaw)
    view, _ = view_of_frame(CAM, pose, [SIDE], 0.61 / math.cos(yaw), np.array([2.0, 0.61]), P)
    assert view is not None
    depth = view_depth(CAM, pose, view)
    assert depth == pytest.approx(view.map_distance_m, rel=1e-6)
    assert depth == pytest.approx(0.61 / math.cos(yaw), rel=1e-6)
    hit = view.plane.point
    pts = np.array([[hit[0] - 0.05, 0.0, 0.46], [hit[0] + 0.05, 0.0, 0.46]])
    uv, _ = project_points(CAM, pose, pts)
    px_per_m = float(np.hypot(*(uv[1] - uv[0]))) / 0.1
    assert px_per_m == pytest.approx(CAM.fx / depth * math.cos(yaw), rel=0.03)  # foreshortened by the angle
