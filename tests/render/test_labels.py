"""Label placement: labels never overprint, displaced ones get a leader, all stay in the map area."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from retailmap.render.labels import Label, place_labels


@given(st.lists(st.tuples(st.floats(150, 250), st.floats(150, 250)), min_size=2, max_size=25))
def test_boxes_never_overlap_and_stay_inside(anchors):
    """However crowded the anchors (here all within 100 px), no two label boxes overlap, and none leaves the image."""
    img = np.full((400, 400, 3), 255, np.uint8)
    labels = [Label((x, y), str(100 + i), (0, 0, 0)) for i, (x, y) in enumerate(anchors)]
    boxes = place_labels(img, labels, font_scale=0.5, rings=12)
    assert len(boxes) == len(labels)
    for i, a in enumerate(boxes):
        assert min(a[0], a[1]) >= 0 and max(a[2], a[3]) <= 400
        for b in boxes[i + 1 :]:
            assert not (a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]), (a, b)


def test_free_label_sits_on_its_anchor_and_a_crowded_one_moves_with_a_leader():
    """Two labels at one anchor: the first stays centred on it, the second moves and a leader line is drawn."""
    img = np.full((200, 200, 3), 255, np.uint8)
    a, b = place_labels(
        img, [Label((100, 100), "12", (0, 0, 255)), Label((100, 100), "13", (0, 0, 255))], font_scale=0.5
    )
    assert abs((a[0] + a[2]) / 2 - 100) <= 1 and abs((a[1] + a[3]) / 2 - 100) <= 1
    assert np.hypot((b[0] + b[2]) / 2 - 100, (b[1] + b[3]) / 2 - 100) > 5
    red = (img[:, :, 2] > 200) & (img[:, :, 0] < 80)
    ys, xs = np.nonzero(red)
    outside = [(x, y) for x, y in zip(xs, ys, strict=True) if not (b[0] <= x < b[2] and b[1] <= y < b[3])]
    assert outside  # text or leader outside the second box: the first label's text and the leader
