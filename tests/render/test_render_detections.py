import cv2
import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from retailmap.recognition import Detection
from retailmap.render.detections import draw_detections, label_colour
from retailmap.render.tags import (
    FONT,
    MAX_LINES,
    confidence_tags,
    facing_runs,
    name_tags,
    text_style,
    wrap,
)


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


def _row(labels, width=60, height=100, gap=4, y=150):
    out = []
    for i, label in enumerate(labels):
        d = Detection(10 + i * (width + gap), y, width, height, label, 1.0, ((label, 1.0),), 0.5 + 0.04 * i)
        out.append(d)
    return out


def test_facings_share_one_name_tag_and_no_tags_overlap():
    """A crowded row of narrow boxes: one name tag per run of facings, no two tags overlap, all inside."""
    labels = ["god-morgon-orange-juice"] * 3 + ["arla-sour-cream"] * 2 + ["alpro-soy"] + ["tropicana-x"] * 2
    labels += ["oatly", "god-morgon-orange-juice"]
    dets = _row(labels) + _row(["arla-sour-cream", "oatly"] * 4, y=40) + _row(["milk"], y=300)
    shape = (480, 640, 3)
    small = confidence_tags(dets, shape)
    named = name_tags(dets, shape, taken=small)
    assert len(small) == len(dets)
    assert len(named) == len(facing_runs(dets)) == 6 + 8 + 1  # the first three facings share one tag
    tags = small + named
    for i, a in enumerate(tags):
        assert a.x >= 0 and a.x + a.w <= shape[1] and a.y >= 0 and a.y + a.h <= shape[0]
        for b in tags[i + 1 :]:
            assert a.overlap(b) == 0, (a, b)


def test_names_wrap_rather_than_cut_when_two_lines_hold_them():
    """A 60 px box over a 640 px image: a four-word name is wrapped onto two lines, not cut to a few letters."""
    dets = _row(["gm"])
    (tag,) = name_tags(dets, (480, 640, 3), {"gm": "God Morgon Orange Juice"})
    assert " ".join(tag.lines) == "God Morgon Orange Juice" and len(tag.lines) == 2
    (cut,) = name_tags(dets, (480, 640, 3), {"gm": "God Morgon Orange Red Grapefruit Juice Extra"})
    assert len(cut.lines) == 2 and cut.lines[-1].endswith("~")
    scale, thick = text_style((480, 640))
    assert all(cv2.getTextSize(s, FONT, scale, thick)[0][0] <= cut.w for s in cut.lines)


@given(st.text(alphabet="ab cdEF", max_size=60), st.integers(20, 400))
def test_wrap_never_exceeds_the_width_or_two_lines(text, width):
    scale, thick = text_style((480, 640))
    lines = wrap(text, width, scale, thick)
    assert 1 <= len(lines) <= MAX_LINES
    char = cv2.getTextSize("E~", FONT, scale, thick)[0][0]
    assert all(cv2.getTextSize(s, FONT, scale, thick)[0][0] <= max(width, char) for s in lines)
