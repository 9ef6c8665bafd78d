import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from retailmap.geometry import GridFrame, Pose2D, compose, interpolate_pose, inverse, transform_points, wrap_angle

finite = st.floats(-1e3, 1e3, allow_nan=False)
angles = st.floats(-10.0, 10.0, allow_nan=False)


def test_wrap_angle_range_and_values():
    """Wrapped angles lie in [-pi, pi) and keep their direction."""
    a = np.array([0.0, math.pi, -math.pi, 3 * math.pi / 2, -7.0])
    w = wrap_angle(a)
    assert np.all(w >= -math.pi) and np.all(w < math.pi)
    np.testing.assert_allclose(np.cos(w), np.cos(a), atol=1e-12)
    np.testing.assert_allclose(w[:2], [0.0, -math.pi])


@given(finite, finite, angles, finite, finite, angles)
def test_compose_inverse_roundtrip(x, y, t, u, v, s):
    """a ⊕ b followed by a⁻¹ gives back b."""
    a, b = Pose2D(x, y, t), Pose2D(u, v, s)
    back = compose(inverse(a), compose(a, b))
    assert math.isclose(back.x, b.x, abs_tol=1e-7)
    assert math.isclose(back.y, b.y, abs_tol=1e-7)
    assert math.isclose(math.cos(back.yaw - b.yaw), 1.0, abs_tol=1e-9)


def test_transform_points_hand_checked():
    """A 90° turn about (1, 0) sends (1, 0) to (1, 1)."""
    out = transform_points(Pose2D(1.0, 0.0, math.pi / 2), [[1.0, 0.0], [0.0, 2.0]])
    np.testing.assert_allclose(out, [[1.0, 1.0], [-1.0, 0.0]], atol=1e-12)


def test_interpolate_pose_takes_short_arc():
    """Halfway between yaw 170° and -170° is 180°, not 0°."""
    p = interpolate_pose(0.5, 0.0, Pose2D(0, 0, math.radians(170)), 1.0, Pose2D(2, 4, math.radians(-170)))
    assert (p.x, p.y) == (1.0, 2.0)
    assert math.isclose(abs(p.yaw), math.pi, abs_tol=1e-9)


def test_gridframe_reference_cells():
    """Cell centres of a 3 x 4 grid at 0.5 m with origin (-1, 2): row 0 is the top."""
    f = GridFrame(0.5, Pose2D(-1.0, 2.0, 0.0), height=3, width=4)
    np.testing.assert_allclose(f.cell_to_world([2, 0], [0, 3]), [[-0.75, 2.25], [0.75, 3.25]])
    np.testing.assert_array_equal(f.world_to_index([[-0.75, 2.25], [0.9, 3.4]]), [[2, 0], [0, 3]])
    assert f.contains([[-0.99, 2.01], [1.1, 2.5]]).tolist() == [True, False]


@given(st.floats(0.01, 1.0), finite, finite, angles, st.floats(-5, 50), st.floats(-5, 50))
def test_gridframe_roundtrip(res, ox, oy, yaw, r, c):
    """world_to_cell inverts cell_to_world for any origin pose (rotated grids included)."""
    f = GridFrame(res, Pose2D(ox, oy, yaw), height=40, width=30)
    rc = f.world_to_cell(f.cell_to_world(r, c))
    np.testing.assert_allclose(rc, [r, c], atol=1e-6)
