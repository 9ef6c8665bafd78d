import numpy as np

from retailmap.recognition import Detection
from retailmap.render.detections import draw_detections, label_colour


def test_boxes_drawn_in_label_colour_on_a_copy():
    """The box outline is drawn in the label's colour, the input is untouched, grey input becomes BGR."""
    img = np.zeros((200, 300), np.uint8)
    d = Detection(50, 60, 100, 80, "milk", 10.0, (("milk", 0.8), ("juice", 0.2)))
    out = draw_detections(img, [d])
    assert out.shape == (200, 300, 3) and img.max() == 0
    assert tuple(out[100, 50]) == label_colour("milk")  # left edge of the box
    assert (out[62:72, 52:80] == label_colour("milk")).all(axis=2).mean() > 0.5  # the tag inside the top
    assert label_colour("milk") == label_colour("milk") != label_colour("juice")


def test_tag_stays_inside_image():
    """A detection at the top-left corner keeps its tag inside the image."""
    out = draw_detections(
        np.zeros((100, 100, 3), np.uint8),
        [Detection(-10, -10, 30, 30, "a-very-long-product-name-x", 1.0, (("a", 1.0),))],
    )
    assert out[0:20, 0:60].any()
