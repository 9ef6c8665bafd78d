"""A map canvas: the occupancy grid as a BGR image, and drawing in map metres on top of it.

Everything is drawn from map-frame coordinates through :meth:`retailmap.geometry.GridFrame.world_to_pixel`, so
a renderer never handles cells. Renderers return the ``(H, W, 3) uint8`` BGR array; :func:`save_image` writes it.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import cv2
import numpy as np
import numpy.typing as npt

from ..errors import RetailmapError
from ..geometry import FloatArray
from ..maps import OccupancyGrid

Colour = tuple[int, int, int]
Image = npt.NDArray[np.uint8]

#: BGR colours of the map cells.
FREE_BGR: Colour = (255, 255, 255)
UNKNOWN_BGR: Colour = (215, 215, 215)
OCCUPIED_BGR: Colour = (40, 40, 40)
FONT = cv2.FONT_HERSHEY_SIMPLEX


class Canvas:
    """A map drawn at ``scale`` pixels per cell, with helpers that take map-frame metres.

    Parameters
    ----------
    grid
        The map to draw underneath.
    scale
        Integer upscale (pixels per cell), at least 1.
    """

    def __init__(self, grid: OccupancyGrid, scale: int = 2) -> None:
        if scale < 1:
            raise ValueError(f"scale must be >= 1, got {scale}")
        self.grid, self.scale = grid, int(scale)
        base = np.empty((*grid.data.shape, 3), np.uint8)
        base[:] = UNKNOWN_BGR
        base[grid.free] = FREE_BGR
        base[grid.occupied] = OCCUPIED_BGR
        self.image: Image = np.ascontiguousarray(np.repeat(np.repeat(base, scale, axis=0), scale, axis=1))

    # -- coordinates -------------------------------------------------------------------------------------------
    def px(self, points: npt.ArrayLike) -> npt.NDArray[np.int32]:
        """Integer ``(N, 2)`` image ``(x, y)`` of map-frame points ``(N, 2)`` (cell centres at ``k + 0.5``)."""
        xy = self.grid.frame.world_to_pixel(np.asarray(points, dtype=np.float64).reshape(-1, 2), self.scale)
        return np.asarray(np.floor(xy), dtype=np.int32)

    @property
    def text_scale(self) -> float:
        """A font scale that reads at the output size (about 1.2 % of the shorter image side per line)."""
        return max(0.4, float(min(self.image.shape[:2])) / 1400.0)

    # -- drawing ------------------------------------------------------------------------------------------------
    def polygon(self, points: FloatArray, colour: Colour, *, fill_alpha: float = 0.0, thickness: int = 2) -> None:
        """Outline (and optionally fill, blended with ``fill_alpha``) a closed map-frame polygon ``(N, 2)``."""
        pts = self.px(points).reshape(-1, 1, 2)
        if fill_alpha > 0:
            layer = self.image.copy()
            cv2.fillPoly(layer, [pts], colour, cv2.LINE_AA)
            cv2.addWeighted(layer, fill_alpha, self.image, 1.0 - fill_alpha, 0.0, dst=self.image)
        if thickness > 0:
            cv2.polylines(self.image, [pts], True, colour, thickness, cv2.LINE_AA)

    def polyline(self, points: FloatArray, colour: Colour, *, thickness: int = 2) -> None:
        """Draw an open map-frame polyline ``(N, 2)``."""
        cv2.polylines(self.image, [self.px(points).reshape(-1, 1, 2)], False, colour, thickness, cv2.LINE_AA)

    def arrow(self, start: FloatArray, end: FloatArray, colour: Colour, *, thickness: int = 2) -> None:
        """Draw an arrow from ``start`` to ``end`` (map metres), head about 4 px per unit thickness, at most 40 %."""
        a, b = self.px(start)[0], self.px(end)[0]
        length = max(1.0, float(np.hypot(*(b - a))))
        tip = min(0.4, (8.0 + 4.0 * thickness) / length)
        cv2.arrowedLine(
            self.image, (int(a[0]), int(a[1])), (int(b[0]), int(b[1])), colour, thickness, cv2.LINE_AA, 0, tip
        )

    def label(
        self, at: FloatArray, text: str, colour: Colour = (0, 0, 0), *, scale: float = 1.0, box: bool = True
    ) -> None:
        """Text centred on map point ``at``, on a white box so it reads over any background."""
        s = self.text_scale * scale
        th = max(1, round(2 * s))
        (w, h), base = cv2.getTextSize(text, FONT, s, th)
        c = self.px(at)[0]
        org = (int(c[0] - w / 2), int(c[1] + h / 2))
        if box:
            cv2.rectangle(
                self.image, (org[0] - 2, org[1] - h - 2), (org[0] + w + 2, org[1] + base), (255, 255, 255), -1
            )
        cv2.putText(self.image, text, org, FONT, s, colour, th, cv2.LINE_AA)

    def labels(
        self,
        items: Sequence[tuple[FloatArray, str, Colour]],
        *,
        scale: float = 1.0,
        prefer: Sequence[tuple[float, float] | None] | None = None,
        taken: Sequence[tuple[int, int, int, int]] = (),
    ) -> list[tuple[int, int, int, int]]:
        """Texts at map points that never overprint each other: moved nearby on a leader line when taken.

        ``prefer`` gives, per item, the image direction to move it first (``None``: any); ``taken`` pixel boxes
        ``(x0, y0, x1, y1)`` no label may cover (short arrows). Call before :meth:`legend` and :meth:`title`
        (labels stay inside the map area). See :func:`retailmap.render.labels.place_labels`. Returns the boxes.
        """
        from .labels import Label, place_labels

        pts = [self.px(at)[0] for at, _, _ in items]
        dirs = list(prefer) if prefer is not None else [None] * len(items)
        return place_labels(
            self.image,
            [
                Label((float(p[0]), float(p[1])), text, colour, d)
                for p, (_, text, colour), d in zip(pts, items, dirs, strict=True)
            ],
            font_scale=self.text_scale * scale,
            taken=taken,
        )

    def title(self, text: str) -> None:
        """Add a title bar across the top of the image."""
        s = self.text_scale * 1.2
        th = max(1, round(2 * s))
        (_, h), base = cv2.getTextSize(text, FONT, s, th)
        bar = np.full((h + base + 16, self.image.shape[1], 3), 255, np.uint8)
        cv2.putText(bar, text, (10, h + 8), FONT, s, (0, 0, 0), th, cv2.LINE_AA)
        self.image = np.ascontiguousarray(np.vstack([bar, self.image]))

    def legend(self, entries: Sequence[tuple[str, Colour]], *, corner: str = "bottom-right") -> None:
        """Draw a boxed legend of coloured swatches and names in one corner of the image.

        ``corner="outside"`` widens the image with a white panel on the right and puts the legend there, so it
        never covers the map (call it after all drawing in map coordinates, before :meth:`title`).
        """
        s = self.text_scale * 0.8
        th = max(1, round(2 * s))
        sizes = [cv2.getTextSize(t, FONT, s, th)[0] for t, _ in entries]
        line = max(h for _, h in sizes) + 10
        sw = line - 4
        w = max(wd for wd, _ in sizes) + sw + 24
        h = line * len(entries) + 10
        H, W = self.image.shape[:2]
        if corner == "outside":
            panel = np.full((H, w + 24, 3), 255, np.uint8)
            self.image = np.ascontiguousarray(np.hstack([self.image, panel]))
            x0, y0 = W + 8, 8
        else:
            x0 = 8 if "left" in corner else W - w - 8
            y0 = 8 if "top" in corner else H - h - 8
        cv2.rectangle(self.image, (x0, y0), (x0 + w, y0 + h), (255, 255, 255), -1)
        cv2.rectangle(self.image, (x0, y0), (x0 + w, y0 + h), (0, 0, 0), 1)
        for i, (text, colour) in enumerate(entries):
            y = y0 + 6 + i * line
            cv2.rectangle(self.image, (x0 + 6, y + 2), (x0 + 6 + sw, y + sw), colour, -1)
            cv2.putText(self.image, text, (x0 + sw + 14, y + sw - 2), FONT, s, (0, 0, 0), th, cv2.LINE_AA)


def choose_scale(grid: OccupancyGrid, target_px: int = 1200) -> int:
    """Return the integer upscale that brings the map's longer side closest to ``target_px`` without going below 1."""
    return max(1, round(target_px / max(grid.frame.width, grid.frame.height)))


def save_image(image: Image, path: str | Path) -> Path:
    """Write a BGR image (PNG by the suffix); returns the path."""
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    if not cv2.imwrite(str(out), image, [cv2.IMWRITE_PNG_COMPRESSION, 9]):
        raise RetailmapError(f"{out}: could not write image")
    return out
