"""Label placement without overprinting: each label at its anchor if free, else nearby on a leader line.

Labels are placed in order; a label's box may not overlap a box placed before it, nor leave the map area.
Candidates are the anchor itself, then points on rings around it (8 directions, growing by one label height per
ring, the first direction along ``prefer`` if given); a displaced label gets a thin leader line from the anchor
to its box. Everything here is in image pixels.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np
import numpy.typing as npt

from .canvas import FONT, Colour

Box = tuple[int, int, int, int]  # x0, y0, x1, y1 inclusive-exclusive


@dataclass(frozen=True, slots=True)
class Label:
    """A label to place.

    Attributes
    ----------
    anchor
        ``(x, y)`` image pixel the label belongs to.
    text, colour
        What to write, in which colour.
    prefer
        ``(dx, y)`` direction to try first when the anchor is taken (e.g. away from a shelf), or ``None``.
    """

    anchor: tuple[float, float]
    text: str
    colour: Colour
    prefer: tuple[float, float] | None = None


def _overlaps(b: Box, boxes: Sequence[Box]) -> bool:
    return any(b[0] < o[2] and o[0] < b[2] and b[1] < o[3] and o[1] < b[3] for o in boxes)


def place_labels(
    image: npt.NDArray[np.uint8],
    labels: Sequence[Label],
    *,
    font_scale: float,
    area: Box | None = None,
    taken: Sequence[Box] = (),
    rings: int = 8,
) -> list[Box]:
    """Draw ``labels`` on ``image`` so that no two overprint; returns the boxes used.

    Parameters
    ----------
    image
        ``(H, W, 3)`` BGR image, drawn on in place.
    labels
        What to place, in priority order.
    font_scale
        OpenCV font scale of the text.
    area
        Boxes must stay inside this ``(x0, y0, x1, y1)`` (default: the whole image).
    taken
        Boxes already occupied (a legend, other labels).
    rings
        How many rings of candidate positions to try before giving up and writing over (never silently
        dropping a label).

    Returns
    -------
    list
        ``(x0, y0, x1, y1)`` of every label drawn (the white box behind its text).
    """
    h_img, w_img = image.shape[:2]
    x_lo, y_lo, x_hi, y_hi = area or (0, 0, w_img, h_img)
    th = max(1, round(2 * font_scale))
    boxes: list[Box] = list(taken)
    drawn: list[Box] = []
    for lab in labels:
        (w, h), base = cv2.getTextSize(lab.text, FONT, font_scale, th)
        bw, bh = w + 4, h + base + 4
        ax, ay = lab.anchor
        dirs = [(math.cos(k * math.pi / 4), math.sin(k * math.pi / 4)) for k in range(8)]
        if lab.prefer is not None and np.hypot(*lab.prefer) > 0:
            p = np.asarray(lab.prefer, dtype=np.float64) / np.hypot(*lab.prefer)
            dirs.sort(key=lambda d: -(d[0] * p[0] + d[1] * p[1]))
        candidates = [(ax, ay)] + [
            (ax + r * bh * 1.1 * dx * max(1.0, bw / bh * abs(dx)), ay + r * bh * 1.1 * dy)
            for r in range(1, rings + 1)
            for dx, dy in dirs
        ]
        chosen: Box | None = None
        for cx, cy in candidates:
            b = (int(cx - bw / 2), int(cy - bh / 2), int(cx - bw / 2) + bw, int(cy - bh / 2) + bh)
            if b[0] < x_lo or b[1] < y_lo or b[2] > x_hi or b[3] > y_hi:
                continue
            if not _overlaps(b, boxes):
                chosen = b
                break
        if chosen is None:  # nowhere free: keep it at the anchor (clamped) rather than lose it
            x0 = int(min(max(ax - bw / 2, x_lo), x_hi - bw))
            y0 = int(min(max(ay - bh / 2, y_lo), y_hi - bh))
            chosen = (x0, y0, x0 + bw, y0 + bh)
        cx, cy = (chosen[0] + chosen[2]) / 2, (chosen[1] + chosen[3]) / 2
        if math.hypot(cx - ax, cy - ay) > 0.5 * bh:
            # leader from the anchor to the nearest point of the box
            ex = min(max(ax, chosen[0]), chosen[2] - 1)
            ey = min(max(ay, chosen[1]), chosen[3] - 1)
            cv2.line(image, (int(ax), int(ay)), (int(ex), int(ey)), lab.colour, 1, cv2.LINE_AA)
            cv2.circle(image, (int(ax), int(ay)), 2, lab.colour, -1, cv2.LINE_AA)
        cv2.rectangle(image, (chosen[0], chosen[1]), (chosen[2] - 1, chosen[3] - 1), (255, 255, 255), -1)
        cv2.putText(image, lab.text, (chosen[0] + 2, chosen[1] + 2 + h), FONT, font_scale, lab.colour, th, cv2.LINE_AA)
        boxes.append(chosen)
        drawn.append(chosen)
    return drawn
