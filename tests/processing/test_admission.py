"""The admission, rescaling and in-order recognition stages: typed records, frame order, skip reasons kept."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from retailmap.errors import RetailmapError
from retailmap.geometry import Pose2D
from retailmap.processing.admission import (
    AdmittedFrame,
    RecognizedFrame,
    SkippedFrame,
    recognize_in_order,
    rescale_frames,
)
from retailmap.processing.frames import FrameResult


def _admitted(index: int, scale: float = 1.0) -> AdmittedFrame:
    image = np.full((48, 64, 3), index % 256, np.uint8)
    return AdmittedFrame(index, image, Pose2D(0.0, 0.0, 0.0), None, scale)  # type: ignore[arg-type]


def _lagging_recognizer(lag: int):
    """A recognizer that, like the worker pool, reads ``lag`` frames ahead before returning a result."""

    def recognize(frames):
        pending = []
        for index, image in frames:
            pending.append(FrameResult(index, ()))
            assert image.dtype == np.uint8
            if len(pending) > lag:
                yield pending.pop(0)
        yield from pending

    return recognize


@settings(max_examples=60, deadline=None)
@given(st.lists(st.booleans(), max_size=25), st.integers(0, 4))
def test_records_come_out_in_frame_order(admit, lag):
    """Every frame comes out exactly once, in order; admitted frames with their own result, skips unchanged."""
    records = [_admitted(i) if ok else SkippedFrame(i, "no_side") for i, ok in enumerate(admit)]
    out = list(recognize_in_order(rescale_frames(records), _lagging_recognizer(lag)))
    assert [r.frame.index if isinstance(r, RecognizedFrame) else r.index for r in out] == list(range(len(admit)))
    assert [isinstance(r, RecognizedFrame) for r in out] == admit
    assert all(r.reason == "no_side" for r in out if isinstance(r, SkippedFrame))


def test_rescaling_is_its_own_stage():
    """A frame at scale 1 is recognized as filmed; a far one (scale 1.5) has its central window enlarged."""
    near, far = rescale_frames([_admitted(0, 1.0), _admitted(1, 1.5)])
    assert near.window.factor == 1.0 and near.image.shape == (48, 64, 3)
    assert far.window.factor == pytest.approx(1.5, rel=0.05) and far.image.shape == (48, 64, 3)
    assert far.window.x0 > 0 and far.window.y0 > 0


def test_a_recognizer_that_drops_a_frame_is_caught():
    """Results that do not match the frames sent raise instead of mislabelling frames."""

    def lossy(frames):
        for index, _ in frames:
            if index != 1:
                yield FrameResult(index, ())

    with pytest.raises(RetailmapError, match="frame 2 where frame 1"):
        list(recognize_in_order(rescale_frames([_admitted(0), _admitted(1), _admitted(2)]), lossy))
