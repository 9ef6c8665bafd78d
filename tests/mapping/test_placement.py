"""Detections placed on the side in view: centres on the face, probabilities as vectors."""

import numpy as np
import pytest

from retailmap.camera import CameraModel, project_points
from retailmap.geometry import Pose2D
from retailmap.mapping.placement import place_detections, probs_vector
from retailmap.mapping.projection import ProjectionParams, view_of_frame
from retailmap.recognition import Detection
from retailmap.shelves.records import ShelfSide

SIDE = ShelfSide(
    3, 1, 0, np.array([0.0, 0.61]), np.array([4.0, 0.61]), np.array([0.0, 0.0]), np.array([4.0, 0.0]), 0.61
)
POSE = Pose2D(2.0, 0.61, 0.0)
CAM = CameraModel()
P = ProjectionParams()


def _box_at(u, v, label="a"):
    return Detection(u - 20.0, v - 30.0, 40.0, 60.0, label, 50.0, ((label, 0.6), ("b", 0.3), ("zz", 0.1)))


def test_detection_lands_where_its_product_is():
    """A box centred on the image of face point (2.1, 0, 0.6) is placed 2.1 m along the side, top level."""
    view, _ = view_of_frame(CAM, POSE, [SIDE], 0.61, np.array([2.0, 0.61]), P)
    uv, _ = project_points(CAM, POSE, np.array([[2.1, 0.0, 0.6]]))
    (placed,) = place_detections([_box_at(*uv[0])], CAM, POSE, view, 7, {"a": 0, "b": 1}, P)
    assert placed.side_id == 3 and placed.frame == 7 and placed.level == 1
    assert placed.along_m == pytest.approx(2.1, abs=1e-6)
    np.testing.assert_allclose(placed.position, [2.1, 0.0], atol=1e-6)
    np.testing.assert_allclose(placed.probs, [0.6 / 0.9, 0.3 / 0.9])  # unknown id dropped, renormalized


def test_probs_vector_of_unknown_products_is_zero():
    """A detection naming no catalog product gives an all-zero vector (it cannot vote for anything)."""
    d = Detection(0, 0, 1, 1, "x", 1.0, (("x", 1.0),))
    assert probs_vector(d, {"a": 0}, 1).tolist() == [0.0]
