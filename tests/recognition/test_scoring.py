"""Scoring detections against true boxes: the counting rules on hand-made cases."""

from __future__ import annotations

from retailmap.recognition import Detection
from retailmap.recognition.scoring import score_frame
from retailmap.sim.frame_truth import TrueBox


def _det(cx: float, cy: float, label: str) -> Detection:
    return Detection(cx - 5, cy - 5, 10, 10, label, 1.0, ((label, 1.0),))


TRUTH = [
    TrueBox("a", 0, 0, 100, 100, True),
    TrueBox("b", 100, 0, 200, 100, True),
    TrueBox("c", 200, 0, 300, 100, False),
]


def test_right_label_inside_counts_once_and_duplicates_are_false():
    """One hit per true product: a second detection on the same product is a false positive."""
    s = score_frame([_det(50, 50, "a"), _det(60, 50, "a")], TRUTH)
    assert (s.tp, s.fp, s.fn) == (1, 1, 1)
    assert s.precision == 0.5 and s.recall == 0.5


def test_wrong_label_is_false_and_lowers_accuracy():
    """A wrong label inside a box is a false positive and the product counts as located but mislabelled."""
    s = score_frame([_det(150, 50, "a"), _det(50, 50, "a")], TRUTH)
    assert (s.tp, s.fp, s.fn, s.located, s.labelled) == (1, 1, 1, 2, 1)
    assert s.accuracy == 0.5


def test_partly_visible_product_of_own_label_is_ignored():
    """A detection on a partly visible product of its label is neither right nor wrong; elsewhere it is wrong."""
    assert score_frame([_det(250, 50, "c")], TRUTH).fp == 0
    assert score_frame([_det(250, 50, "a")], TRUTH).fp == 1
    assert score_frame([_det(500, 500, "a")], TRUTH).fp == 1
