"""Frames brought to the library scale, and their detections back to the frame's pixels."""

import numpy as np
import pytest

from retailmap.recognition import Detection
from retailmap.recognition.rescale import to_library_scale


def _frame():
    img = np.zeros((480, 640, 3), np.uint8)
    img[200:260, 300:340] = 255  # a 40 x 60 px "product" at (300, 200), near the centre
    return img


def _found(img):
    ys, xs = np.nonzero(img[:, :, 0] > 127)
    return Detection(float(xs.min()), float(ys.min()), float(np.ptp(xs) + 1), float(np.ptp(ys) + 1), "p", 1.0, ())


@pytest.mark.parametrize("factor", [0.5, 0.8, 1.0, 1.3, 2.0])
def test_boxes_map_back_onto_the_product(factor):
    """The product appears ``factor`` x larger in the recognized image; its box maps back onto it in the frame."""
    img = _frame()
    out, window = to_library_scale(img, factor)
    found = _found(out)
    assert found.w == pytest.approx(40 * factor, abs=2) and found.h == pytest.approx(60 * factor, abs=2)
    (back,) = window.unscale([found])
    assert (back.x, back.y, back.w, back.h) == pytest.approx((300, 200, 40, 60), abs=1.5)
    assert back.label == "p" and back.score == 1.0


def test_far_frames_cost_no_more_than_near_ones():
    """A far frame is recognized as a full-size window, a near one as the whole frame shrunk."""
    img = _frame()
    assert to_library_scale(img, 1.8)[0].shape == img.shape
    assert to_library_scale(img, 0.5)[0].shape == (240, 320, 3)
    same, window = to_library_scale(img, 1.0)
    assert same is img and window.factor == 1.0


def test_edge_detections_dropped_in_the_recognized_image():
    """Boxes centred within the edge margin of the recognized image (cut off by its border) are dropped."""
    _, window = to_library_scale(_frame(), 2.0)
    dets = [Detection(x - 20.0, 200.0, 40.0, 60.0, "p", 1.0, ()) for x in (10.0, 320.0, 630.0)]
    assert len(window.unscale(dets, 0.08)) == 1 and len(window.unscale(dets, 0.0)) == 3
