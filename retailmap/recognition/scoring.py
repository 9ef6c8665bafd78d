"""Score detections against true product boxes (precision, recall, label accuracy).

The rule (issue 4): a detection counts when its centre falls inside a true product's box and its label is
right, with at most one detection per true product. Only products fully in view are to be found; a detection
whose centre lies on a partly visible product of its label is neither right nor wrong.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

from .records import Detection


class Box(Protocol):
    """A true product box (e.g. :class:`retailmap.sim.frame_truth.TrueBox`)."""

    @property
    def product_id(self) -> str: ...  # noqa: D102

    @property
    def full(self) -> bool: ...  # noqa: D102

    def contains(self, x: float, y: float) -> bool: ...  # noqa: D102


@dataclass(frozen=True, slots=True)
class Score:
    """Counts over frames; ``located``/``labelled``: true products with a detection centre inside / right one."""

    tp: int = 0
    fp: int = 0
    fn: int = 0
    located: int = 0
    labelled: int = 0

    def __add__(self, other: Score) -> Score:
        """Sum two scores."""
        return Score(*(a + b for a, b in zip(self.counts(), other.counts(), strict=True)))

    def counts(self) -> tuple[int, int, int, int, int]:
        """``(tp, fp, fn, located, labelled)``."""
        return self.tp, self.fp, self.fn, self.located, self.labelled

    @property
    def precision(self) -> float:
        """Precision tp / (tp + fp) (1 when nothing was detected)."""
        return self.tp / (self.tp + self.fp) if self.tp + self.fp else 1.0

    @property
    def recall(self) -> float:
        """Recall tp / (tp + fn) (1 when there was nothing to find)."""
        return self.tp / (self.tp + self.fn) if self.tp + self.fn else 1.0

    @property
    def accuracy(self) -> float:
        """Top-1 label accuracy: share of located true products whose strongest detection inside is right."""
        return self.labelled / self.located if self.located else 1.0


def score_frame(found: Sequence[Detection], truth: Sequence[Box]) -> Score:
    """Score the detections of one frame (strongest first) against its true boxes."""
    full = [b for b in truth if b.full]
    hit: set[int] = set()
    first: dict[int, bool] = {}
    tp = fp = 0
    for d in found:
        cx, cy = d.centre
        inside = [i for i, b in enumerate(full) if b.contains(cx, cy)]
        for i in inside:
            first.setdefault(i, full[i].product_id == d.label)
        right = [i for i in inside if full[i].product_id == d.label and i not in hit]
        if right:
            tp += 1
            hit.add(right[0])
        elif not any(not b.full and b.product_id == d.label and b.contains(cx, cy) for b in truth):
            fp += 1
    return Score(tp, fp, len(full) - len(hit), len(first), sum(first.values()))
