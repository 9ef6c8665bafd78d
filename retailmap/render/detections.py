"""Draw soft detections on a frame: a box per object with its confidence, product names on readable tags."""

from __future__ import annotations

import hashlib
from collections.abc import Mapping, Sequence

import cv2
import numpy as np
from numpy.typing import NDArray

from ..recognition.records import Detection
from .tags import FONT, Tag, confidence_tags, name_tags, text_style


def label_colour(label: str) -> tuple[int, int, int]:
    """Return a stable, saturated BGR colour for ``label`` (same label, same colour in every image)."""
    hue = int(hashlib.md5(label.encode()).hexdigest()[:4], 16) % 180
    hsv = np.array([[[hue, 200, 230]]], np.uint8)
    b, g, r = cv2.cvtColor(hsv, cv2.COLOR_HSV2BGR)[0, 0]
    return int(b), int(g), int(r)


UNKNOWN_COLOUR = (128, 128, 128)


def draw_detections(
    image: NDArray[np.uint8],
    detections: Sequence[Detection],
    *,
    names: Mapping[str, str] | None = None,
) -> NDArray[np.uint8]:
    """Return a copy of ``image`` (BGR or grey) with each detection's box, confidence and product name drawn.

    ``names`` maps product ids to display names (default: the id). Each box carries its confidence (that a
    catalog product is there, 0-1; not its class probability) inside its bottom edge; boxes of one product
    side by side (facings) share one name tag, wrapped to two lines over their width, placed where it covers no
    other tag (:mod:`.tags`). Unknown products are grey, tagged ``? unknown`` and ``? 0.45``. Line width and
    text size follow the image size so the result is legible from 320 px to 4K frames; the text is at least
    ~11 px high and every tag stays inside the image. Weaker boxes are drawn first so the strongest is on top.
    """
    out = np.ascontiguousarray(
        cv2.cvtColor(image, cv2.COLOR_GRAY2BGR) if image.ndim == 2 else image[:, :, :3], np.uint8
    ).copy()
    scale, thick = text_style(out.shape)
    colours = [UNKNOWN_COLOUR if d.label is None else label_colour(d.label) for d in detections]
    for i in sorted(range(len(detections)), key=lambda i: detections[i].confidence):
        det = detections[i]
        x0, y0 = round(det.x), round(det.y)
        x1, y1 = round(det.x + det.w), round(det.y + det.h)
        cv2.rectangle(out, (x0, y0), (x1, y1), colours[i], thick + 1, cv2.LINE_AA)
        cx, cy = (round(c) for c in det.centre)
        cv2.drawMarker(out, (cx, cy), colours[i], cv2.MARKER_CROSS, max(6, 4 * thick), thick)
    small = confidence_tags(detections, out.shape)
    for tag in small:
        _draw_tag(out, tag, colours[tag.members[0]], 0.85 * scale, thick)
    for tag in name_tags(detections, out.shape, names, taken=small):
        _draw_tag(out, tag, colours[tag.members[0]], scale, thick)
    return out


def _draw_tag(out: NDArray[np.uint8], tag: Tag, colour: tuple[int, int, int], scale: float, thick: int) -> None:
    """A filled rectangle in ``colour`` with the tag's lines in black or white, whichever contrasts more."""
    cv2.rectangle(out, (tag.x, tag.y), (tag.x + tag.w - 1, tag.y + tag.h - 1), colour, -1)
    grey = 0.114 * colour[0] + 0.587 * colour[1] + 0.299 * colour[2]
    ink = (0, 0, 0) if grey > 128 else (255, 255, 255)
    line_h = (tag.h - 2) // max(1, len(tag.lines))
    for k, line in enumerate(tag.lines):
        (_, th), _ = cv2.getTextSize(line, FONT, scale, thick)
        cv2.putText(out, line, (tag.x + 2, tag.y + k * line_h + th + 3), FONT, scale, ink, thick, cv2.LINE_AA)
