"""Result records of recognition."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class Detection:
    """A soft detection: one object in the frame with a probability per candidate product.

    Attributes
    ----------
    x, y, w, h
        Pixel box (left, top, width, height) in the frame, from the product's size at the frame scale.
    label
        Most probable product id (``probs[0][0]``).
    score
        Heat-map maximum P(S) of the label (summed vote weight; compare to ``RecognitionParams.threshold``).
    probs
        ``(product_id, p)`` pairs, most probable first, the top-k classes renormalised to sum to 1.
    """

    x: float
    y: float
    w: float
    h: float
    label: str
    score: float
    probs: tuple[tuple[str, float], ...]

    @property
    def centre(self) -> tuple[float, float]:
        """Box centre ``(x, y)`` in pixels."""
        return self.x + self.w / 2.0, self.y + self.h / 2.0


@dataclass(frozen=True, slots=True)
class Timings:
    """Seconds spent per stage on one frame."""

    sift: float
    search: float
    voting: float

    @property
    def total(self) -> float:
        """Sum of the stages."""
        return self.sift + self.search + self.voting
