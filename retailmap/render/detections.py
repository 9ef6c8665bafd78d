"""Draw soft detections on a frame: a box per object, its product name and confidence on a filled tag."""

from __future__ import annotations

import hashlib
from collections.abc import Mapping, Sequence

import cv2
import numpy as np
from numpy.typing import NDArray

from ..recognition.records import Detection

_FONT = cv2.FONT_HERSHEY_SIMPLEX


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
    max_label_chars: int = 28,
) -> NDArray[np.uint8]:
    """Return a copy of ``image`` (BGR or grey) with each detection's box and ``name confidence`` tag drawn.

    ``names`` maps product ids to display names (default: the id). The number is the detection's confidence
    (that a catalog product is there, 0-1), not its class probability; unknown products are drawn grey with a
    dashed-looking thin box and the tag ``? unknown``. Line width and text size follow the image size so the
    result is legible from 320 px to 4K frames; the text is at least ~11 px high. The tag is drawn inside the
    top of the box, the name shortened to fit the box width (``~`` marks a cut); a tag that would leave the
    image is moved inside. Weaker detections are drawn first so the strongest is on top.
    """
    out = np.ascontiguousarray(
        cv2.cvtColor(image, cv2.COLOR_GRAY2BGR) if image.ndim == 2 else image[:, :, :3], np.uint8
    ).copy()
    h, w = out.shape[:2]
    scale = max(0.4, min(h, w) / 1100.0)
    thick = max(1, round(2 * scale))
    for det in sorted(detections, key=lambda d: d.confidence):
        colour = UNKNOWN_COLOUR if det.label is None else label_colour(det.label)
        title = "? unknown" if det.label is None else (names or {}).get(det.label, det.label)
        x0, y0 = round(det.x), round(det.y)
        x1, y1 = round(det.x + det.w), round(det.y + det.h)
        cv2.rectangle(out, (x0, y0), (x1, y1), colour, thick + 1, cv2.LINE_AA)
        cx, cy = (round(c) for c in det.centre)
        cv2.drawMarker(out, (cx, cy), colour, cv2.MARKER_CROSS, max(6, 4 * thick), thick)
        text = _fit(title, f" {det.confidence:.2f}", max(x1 - x0, 90), scale, thick, max_label_chars)
        (tw, th), base = cv2.getTextSize(text, _FONT, scale, thick)
        # The tag sits inside the top of the box, so neighbouring products' tags do not cover each other.
        tx = int(np.clip(x0, 0, max(0, w - tw - 4)))
        ty = int(np.clip(y0, 0, max(0, h - th - base - 4)))
        cv2.rectangle(out, (tx, ty), (tx + tw + 4, ty + th + base + 4), colour, -1)
        grey = 0.114 * colour[0] + 0.587 * colour[1] + 0.299 * colour[2]
        ink = (0, 0, 0) if grey > 128 else (255, 255, 255)
        cv2.putText(out, text, (tx + 2, ty + th + 2), _FONT, scale, ink, thick, cv2.LINE_AA)
    return out


def _fit(label: str, suffix: str, width: int, scale: float, thick: int, max_chars: int) -> str:
    """Return ``label + suffix``, the label shortened (ending in ``~``) until the text fits ``width`` pixels."""
    name = label[:max_chars]
    while True:
        text = (name if name == label else name + "~") + suffix
        if len(name) <= 4 or cv2.getTextSize(text, _FONT, scale, thick)[0][0] + 4 <= width:
            return text
        name = name[:-1]
