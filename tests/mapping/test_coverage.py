import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from retailmap.camera import CameraModel
from retailmap.geometry import GridFrame, Pose2D
from retailmap.mapping.coverage import (
    CoverageParams,
    CoverageSide,
    OcclusionGrid,
    side_coverage,
)
from retailmap.shelves.records import ShelfSide

CAM = CameraModel()  # 60 deg horizontal field of view, looking to the robot's right
HALF = math.tan(math.radians(30.0))  # half the seen width per metre of distance
# a 6 m face along y = -1 (shelf south of it), driven eastward: x from -3 to 3
FACE = CoverageSide(7, np.array([-3.0, -1.0]), np.array([3.0, -1.0]), np.array([0.0, 1.0]))
P = CoverageParams(step_m=0.01)


def test_one_frame_sees_its_field_of_view():
    """A frame 1 m from the face sees 2 tan(30 deg) = 1.155 m of it, centred in front of the camera."""
    (cov,) = side_coverage(CAM, [[0.0, 0.0, 0.0]], [FACE], P)
    assert cov.side_id == 7 and cov.frames == 1 and cov.length_m == pytest.approx(6.0)
    assert cov.filmed_fraction == pytest.approx(2 * HALF / 6.0, abs=2 * P.step_m / 6.0)
    ((lo, hi),) = cov.seen
    assert lo == pytest.approx(3.0 - HALF, abs=P.step_m) and hi == pytest.approx(3.0 + HALF, abs=P.step_m)
    assert not cov.filmed()


def test_frames_union_and_distance():
    """Frames at x = -2 and x = 2, 1 m away, see two disjoint stretches; 1.5 m away the stretch is 1.5x wider."""
    (cov,) = side_coverage(CAM, [[-2.0, 0.0, 0.0], [2.0, 0.0, 0.0]], [FACE], P)
    assert len(cov.seen) == 2 and cov.frames == 2
    assert cov.filmed_fraction == pytest.approx(4 * HALF / 6.0, abs=4 * P.step_m / 6.0)
    (far,) = side_coverage(CAM, [[0.0, 0.5, 0.0]], [FACE], P)
    assert far.filmed_fraction == pytest.approx(3 * HALF / 6.0, abs=2 * P.step_m / 6.0)


def test_a_drive_along_the_face_films_all_of_it():
    """Driving the whole face at 1 m films all of it; a run that stops half way films about half plus the view."""
    xs = np.arange(-3.0, 3.001, 0.1)
    poses = np.column_stack([xs, np.zeros_like(xs), np.zeros_like(xs)])
    (cov,) = side_coverage(CAM, poses, [FACE], P)
    assert cov.filmed_fraction == pytest.approx(1.0) and cov.filmed() and cov.seen == ((0.0, 6.0),)
    (half,) = side_coverage(CAM, poses[xs < 0.05], [FACE], P)
    assert half.filmed_fraction == pytest.approx((3.0 + HALF) / 6.0, abs=2 * P.step_m / 6.0)


def test_nothing_seen_from_behind_too_far_or_grazing():
    """The face's back, a face beyond max_view_m and a camera looking along the face see nothing."""
    behind = side_coverage(CAM, [[0.0, -2.0, math.pi]], [FACE], P)[0]
    far = side_coverage(CAM, [[0.0, 2.0, 0.0]], [FACE], P)[0]  # 3 m > 2.5 m
    along = side_coverage(CAM, [[-4.0, -0.5, math.pi / 2]], [FACE], P)[0]  # axis parallel to the face
    assert behind.filmed_fraction == far.filmed_fraction == along.filmed_fraction == 0.0
    assert behind.frames == far.frames == along.frames == 0 and behind.seen == ()


def test_heights_must_be_in_the_image():
    """Too close for the vertical field of view: at 0.2 m the camera (0.46 m up) cannot see 0.2 m off its height."""
    close = CoverageSide(1, np.array([-3.0, -0.2]), np.array([3.0, -0.2]), np.array([0.0, 1.0]))
    low = CoverageParams(step_m=0.01, heights_m=(0.2,))
    assert side_coverage(CAM, [[0.0, 0.0, 0.0]], [close], low)[0].filmed_fraction == 0.0
    mid = CoverageParams(step_m=0.01, heights_m=(0.46,))
    assert side_coverage(CAM, [[0.0, 0.0, 0.0]], [close], mid)[0].filmed_fraction == pytest.approx(
        2 * 0.2 * HALF / 6.0, abs=2 * 0.01 / 6.0
    )


def test_occlusion_casts_a_shadow():
    """A 0.2 m wide box half way to the face hides 0.4 m of it (similar triangles), give or take a grid cell."""
    frame = GridFrame(0.02, Pose2D(-4.0, -2.0, 0.0), 150, 400)  # 8 x 3 m at 2 cm
    rc = frame.world_to_index(np.array([[-0.1, -0.5], [0.1, -0.5]]))
    mask = np.zeros((frame.height, frame.width), dtype=bool)
    mask[rc[0, 0] - 1 : rc[0, 0] + 2, rc[0, 1] : rc[1, 1] + 1] = True
    (cov,) = side_coverage(CAM, [[0.0, 0.0, 0.0]], [FACE], P, occlusion=OcclusionGrid(mask, frame))
    assert len(cov.seen) == 2
    (_, a), (b, _) = cov.seen
    assert b - a == pytest.approx(0.4, abs=0.1) and 0.5 * (a + b) == pytest.approx(3.0, abs=0.03)
    # the face's own cells (a shelf behind its face line) do not occlude it
    mask2 = np.zeros_like(mask)
    mask2[frame.world_to_index(np.array([[0.0, -1.0]]))[0, 0] :, :] = True
    (own,) = side_coverage(CAM, [[0.0, 0.0, 0.0]], [FACE], P, occlusion=OcclusionGrid(mask2, frame))
    assert own.filmed_fraction == pytest.approx(2 * HALF / 6.0, abs=2 * P.step_m / 6.0)


def test_frame_sides_restricts_each_frame_to_its_side():
    """With frame_sides, a frame counts only for the side it was used for."""
    other = CoverageSide(8, np.array([-3.0, -1.0]), np.array([3.0, -1.0]), np.array([0.0, 1.0]))
    poses = [[-2.0, 0.0, 0.0], [2.0, 0.0, 0.0]]
    a, b = side_coverage(CAM, poses, [FACE, other], P, frame_sides=[7, None])
    assert len(a.seen) == 1 and a.seen[0][1] < 3.0 and b.filmed_fraction == 0.0
    with pytest.raises(ValueError, match="frame_sides"):
        side_coverage(CAM, poses, [FACE], P, frame_sides=[7])


def test_sides_from_records_agree():
    """A ShelfSide and the equivalent truth side give the same face and normal (toward the aisle)."""
    s = ShelfSide(7, 0, 0, np.array([-3.0, 0.0]), np.array([3.0, 0.0]), FACE.face_start, FACE.face_end, 1.0)
    a = CoverageSide.from_shelf_side(s)
    b = CoverageSide.from_truth_side({"id": 7, "face_start": [-3.0, -1.0], "face_end": [3.0, -1.0]})
    for c in (a, b):
        np.testing.assert_allclose(c.normal, [0.0, 1.0], atol=1e-12)
        assert c.id == 7 and c.length_m == pytest.approx(6.0)


def test_params_are_validated():
    """Nonsense settings are refused."""
    from retailmap.errors import ConfigError

    for bad in ({"step_m": 0}, {"heights_m": ()}, {"max_incidence_rad": 2.0}, {"filmed_fraction": 0}):
        with pytest.raises(ConfigError):
            CoverageParams(**bad)  # type: ignore[arg-type]


@settings(max_examples=25)
@given(
    st.lists(
        st.tuples(st.floats(-4.0, 4.0), st.floats(-0.6, 1.0), st.floats(-math.pi, math.pi)), min_size=1, max_size=6
    )
)
def test_more_frames_never_see_less(poses):
    """Coverage is a union: adding frames never lowers it, frame order does not matter, fractions are in [0, 1]."""
    p = CoverageParams(step_m=0.05)
    (all_,) = side_coverage(CAM, poses, [FACE], p)
    (first,) = side_coverage(CAM, poses[:1], [FACE], p)
    (rev,) = side_coverage(CAM, poses[::-1], [FACE], p)
    assert 0.0 <= first.filmed_fraction <= all_.filmed_fraction <= 1.0
    assert rev.filmed_fraction == all_.filmed_fraction and rev.seen == all_.seen
    assert sum(b - a for a, b in all_.seen) == pytest.approx(all_.filmed_fraction * FACE.length_m)
