"""Bring a frame to the template library's scale, and its detections back to the frame's pixels.

The robot-mode library holds every product at the scale it shows from the nominal shelf offset. A frame taken
nearer or farther (the controller swerving, a detour round an obstacle, a face seen across a crossing aisle)
shows products smaller or larger by depth / offset. Rather than building the library at many scales, the frame
is brought to the library's scale: a nearer frame is shrunk whole; of a farther one the central 1 / factor
window is enlarged to the full frame size, which is what a camera at the nominal offset would have seen (the
rest of the face is seen by neighbouring frames), so a far frame costs no more than a near one.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable
from typing import NamedTuple

import cv2
import numpy as np
from numpy.typing import NDArray

from .records import Detection


class ScaleWindow(NamedTuple):
    """Where the recognized image came from: ``frame = (x0, y0) + recognized / factor`` (pixels).

    Attributes
    ----------
    factor
        Enlargement from frame pixels to recognized-image pixels.
    x0, y0
        Top-left corner of the window in the frame.
    width, height
        Size of the recognized image in pixels.
    """

    factor: float
    x0: float
    y0: float
    width: int
    height: int

    def unscale(self, detections: Iterable[Detection], edge_margin_frac: float = 0.0) -> tuple[Detection, ...]:
        """Detections of the recognized image in frame pixels, dropping those centred near its left/right edge.

        A box whose centre lies within ``edge_margin_frac`` of the recognized image's width of its left or right
        edge is a product cut off by the image border (or by the window): its centre is unreliable.
        """
        margin = edge_margin_frac * self.width
        f = self.factor
        return tuple(
            dataclasses.replace(d, x=self.x0 + d.x / f, y=self.y0 + d.y / f, w=d.w / f, h=d.h / f)
            for d in detections
            if margin <= d.centre[0] <= self.width - margin
        )


def to_library_scale(image: NDArray[np.uint8], factor: float) -> tuple[NDArray[np.uint8], ScaleWindow]:
    """Return the image to recognize for a frame whose products show ``1 / factor`` of the library scale.

    Parameters
    ----------
    image
        ``(H, W[, 3])`` uint8 frame.
    factor
        depth / nominal offset: > 1 for a frame taken farther away than the library assumes.

    Returns
    -------
    image, window
        The frame itself for factor 1; the whole frame shrunk (``INTER_AREA``, no aliasing) for factor < 1; the
        central ``(W / factor, H / factor)`` window enlarged bilinearly to ``(W, H)`` for factor > 1. The window
        maps detections back (:meth:`ScaleWindow.unscale`).
    """
    h, w = image.shape[:2]
    if factor == 1.0:
        return image, ScaleWindow(1.0, 0.0, 0.0, w, h)
    if factor < 1.0:
        size = (max(1, round(w * factor)), max(1, round(h * factor)))
        out = cv2.resize(image, size, interpolation=cv2.INTER_AREA)
        return np.asarray(out, np.uint8), ScaleWindow(size[0] / w, 0.0, 0.0, size[0], size[1])
    cw, ch = max(1, round(w / factor)), max(1, round(h / factor))
    x0, y0 = (w - cw) // 2, (h - ch) // 2
    out = cv2.resize(image[y0 : y0 + ch, x0 : x0 + cw], (w, h), interpolation=cv2.INTER_LINEAR)
    return np.asarray(out, np.uint8), ScaleWindow(w / cw, float(x0), float(y0), w, h)
