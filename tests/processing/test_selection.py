"""Frame selection: recognized frames evenly spaced, every stretch seen by ``min_views`` of them, order kept."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from retailmap.camera import CameraModel
from retailmap.geometry import Pose2D
from retailmap.mapping.projection import ProjectionParams, view_of_frame
from retailmap.processing.admission import AdmittedFrame, SkippedFrame, SparedFrame
from retailmap.processing.selection import footprint, select_frames
from retailmap.shelves.records import ShelfSide

CAMERA = CameraModel()  # looks to the robot's right
OFFSET = 0.61
MARGIN = 0.08


def _side(side_id: int, y: float) -> ShelfSide:
    """A 6 m face along x at ``y - OFFSET``, driven along y = ``y`` toward +x."""
    return ShelfSide(
        side_id,
        0,
        0,
        np.array([0.0, y]),
        np.array([6.0, y]),
        np.array([0.0, y - OFFSET]),
        np.array([6.0, y - OFFSET]),
        OFFSET,
    )


def _frame(index: int, x: float, side: ShelfSide) -> AdmittedFrame:
    pose = Pose2D(x, float(side.start[1]), 0.0)
    view, why = view_of_frame(CAMERA, pose, [side], OFFSET, np.array([x, side.start[1]]), ProjectionParams())
    assert view is not None, why
    return AdmittedFrame(index, np.zeros((1, 1, 3), np.uint8), pose, view, 1.0)


def _drive(step: float, side: ShelfSide, first_index: int = 0) -> list[AdmittedFrame]:
    xs = np.arange(0.4, 5.6 + 1e-9, step)
    return [_frame(first_index + i, float(x), side) for i, x in enumerate(xs)]


def _select(records, k: int):
    return list(select_frames(records, CAMERA, min_views=k, edge_margin_frac=MARGIN, projection=ProjectionParams()))


def test_footprint_is_the_recognized_width():
    """At the shelf offset the footprint is the 60 degree view less the edge margins, centred on the camera."""
    fp = footprint(CAMERA, _frame(0, 3.0, _side(1, 0.0)), MARGIN, ProjectionParams())
    width = 2 * OFFSET * np.tan(np.radians(30)) * (1 - 2 * MARGIN)
    assert fp is not None and fp.side_id == 1
    assert abs((fp.end_m - fp.start_m) - width) < 0.01 and abs(0.5 * (fp.start_m + fp.end_m) - 3.0) < 0.01


def test_every_stretch_is_seen_min_views_times():
    """Driving at 12.5 cm a frame, recognized frames are at most footprint / k apart, each stretch lies in
    >= floor(k) recognized footprints (the ends in one at least), and the frames between are spared."""
    side = _side(1, 0.0)
    frames = _drive(0.125, side)
    fps = [footprint(CAMERA, f, MARGIN, ProjectionParams()) for f in frames]
    width = fps[0].end_m - fps[0].start_m
    for k in (1.0, 1.5, 2.0):
        out = _select(frames, k)
        assert [r.index for r in out] == [f.index for f in frames]
        kept = [i for i, r in enumerate(out) if isinstance(r, AdmittedFrame)]
        assert all(isinstance(r, SparedFrame) for i, r in enumerate(out) if i not in kept)
        gaps = np.diff([frames[i].pose.x for i in kept])
        assert gaps.max() <= width / k + 1e-9
        steps = int(width / k / 0.125)  # frames per stride
        assert len(kept) <= len(frames) / steps + 3
        xs = np.arange(fps[0].start_m, fps[-1].end_m, 0.01)
        seen = sum(((xs >= fps[i].start_m) & (xs <= fps[i].end_m)).astype(int) for i in kept)
        inner = (xs > fps[0].start_m + width) & (xs < fps[-1].end_m - width)
        assert seen.min() >= 1 and seen[inner].min() >= int(k)


def test_last_frame_of_a_side_before_another_is_recognized():
    """The frame that last sees the end of a side is recognized, whatever the stride, then the next side starts."""
    a, b = _side(1, 0.0), _side(2, 3.0)
    frames = _drive(0.125, a) + _drive(0.125, b, first_index=100)
    out = _select(frames, 1.0)
    n = len(_drive(0.125, a))
    assert isinstance(out[n - 1], AdmittedFrame) and isinstance(out[n], AdmittedFrame)
    assert isinstance(out[-1], AdmittedFrame)


def test_zero_recognizes_every_frame():
    """min_views 0 is the previous behaviour: every admitted frame is recognized."""
    frames = _drive(0.25, _side(1, 0.0))
    assert _select(frames, 0) == frames


@settings(max_examples=40, deadline=None)
@given(st.lists(st.booleans(), min_size=1, max_size=30), st.sampled_from([0.0, 1.0, 1.5, 3.0]))
def test_skipped_frames_keep_their_place(admit, k):
    """Skipped frames pass through where they were; every frame comes out once, in order."""
    side = _side(1, 0.0)
    records = [_frame(i, 0.4 + 0.1 * i, side) if ok else SkippedFrame(i, "blurred") for i, ok in enumerate(admit)]
    out = _select(records, k)
    assert [r.index for r in out] == list(range(len(admit)))
    assert [not isinstance(r, SkippedFrame) for r in out] == admit
    admitted = [r for r in out if not isinstance(r, SkippedFrame)]
    assert not admitted or isinstance(admitted[0], AdmittedFrame)  # the first view of a side is recognized
