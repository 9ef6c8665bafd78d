"""Blob -> oriented shelf polygon in map metres, and which of its edges face free space."""

from __future__ import annotations

import math
from typing import NamedTuple

import cv2
import numpy as np
import numpy.typing as npt
import shapely
from shapely.geometry import Polygon

from ..geometry import FloatArray, GridFrame
from .masks import Mask, cells
from .params import ShelfParams


class BlobShape(NamedTuple):
    """The polygon fitted to one blob.

    Attributes
    ----------
    polygon
        ``(N, 2)`` map metres, counter-clockwise, starting at the corner with the smallest ``x + y``.
    kind
        ``"rectangle"`` (minimum-area rectangle) or ``"contour"`` (simplified outline).
    fill
        Blob area / area of its minimum-area rectangle.
    length_m, depth_m
        Longer and shorter side of the minimum-area rectangle.
    """

    polygon: FloatArray
    kind: str
    fill: float
    length_m: float
    depth_m: float


def canonical(polygon: npt.ArrayLike) -> FloatArray:
    """Orient a ``(N, 2)`` polygon counter-clockwise and start it at its vertex of smallest ``x + y``.

    Notes
    -----
    The shoelace sum ``sum(x_i y_{i+1} - x_{i+1} y_i)`` is twice the signed area, positive when
    counter-clockwise (y up). Ties of ``x + y`` go to the smaller ``x`` (a tolerance of a micrometre).
    """
    p = np.asarray(polygon, dtype=np.float64)
    x, y = p[:, 0], p[:, 1]
    if float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)) < 0:
        p = p[::-1]
    key = np.round((p[:, 0] + p[:, 1]) * 1e6) * 1e3 + p[:, 0]
    return np.asarray(np.roll(p, -int(np.argmin(key)), axis=0), dtype=np.float64)


def fit_polygon(
    xs: npt.NDArray[np.int64], ys: npt.NDArray[np.int64], frame: GridFrame, params: ShelfParams
) -> BlobShape:
    """Fit the shelf polygon of a blob given by its cells' columns ``xs`` and rows ``ys``.

    Notes
    -----
    The minimum-area rectangle of the cell centres is grown by one cell in both directions, so its sides lie on
    the cells' outer edges (a filled ``a x b`` block of cells gives exactly ``a x b`` cells). When the blob fills
    less than ``rect_min_fill`` of it (a round desk, an L-shaped counter), the blob's outer contour is simplified
    by Douglas-Peucker and grown by half a cell instead; blobs no thicker than ``thin_max_m``
    (a joined dashed rack, slightly bent) always get the rectangle.
    """
    pts = np.stack([xs, ys], axis=1).astype(np.float32)
    (cx, cy), (rw, rh), angle = cv2.minAreaRect(pts)
    rect = ((cx, cy), (rw + 1.0, rh + 1.0), angle)
    fill = float(len(xs)) / ((rw + 1.0) * (rh + 1.0))
    length_m = (max(rw, rh) + 1.0) * frame.resolution
    depth_m = (min(rw, rh) + 1.0) * frame.resolution
    if fill >= params.rect_min_fill or depth_m <= params.thin_max_m:
        box = cv2.boxPoints(rect).astype(np.float64)
        world = frame.cell_to_world(box[:, 1], box[:, 0])
        return BlobShape(canonical(world), "rectangle", fill, length_m, depth_m)
    x0, y0 = int(xs.min()) - 1, int(ys.min()) - 1
    img = np.zeros((int(ys.max()) - y0 + 2, int(xs.max()) - x0 + 2), np.uint8)
    img[ys - y0, xs - x0] = 1
    contours, _ = cv2.findContours(img, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    contour = max(contours, key=cv2.contourArea)
    approx = cv2.approxPolyDP(contour, cells(params.simplify_tol_m, frame), True).reshape(-1, 2).astype(np.float64)
    if len(approx) < 3:
        box = cv2.boxPoints(rect).astype(np.float64)
        world = frame.cell_to_world(box[:, 1], box[:, 0])
        return BlobShape(canonical(world), "rectangle", fill, length_m, depth_m)
    world = frame.cell_to_world(approx[:, 1] + y0, approx[:, 0] + x0)
    grown = Polygon(world).buffer(0.5 * frame.resolution, join_style="mitre", mitre_limit=2.0)
    if isinstance(grown, shapely.MultiPolygon):
        grown = max(grown.geoms, key=lambda g: g.area)
    simple = grown.simplify(0.25 * frame.resolution)
    coords = np.asarray(simple.exterior.coords, dtype=np.float64)[:-1]
    return BlobShape(canonical(coords), "contour", fill, length_m, depth_m)


def _longest_stretch(ok: npt.NDArray[np.bool_]) -> int:
    """Number of steps spanned by the longest run of True in a 1-D bool array (0 for a run of one or none)."""
    padded = np.concatenate([[False], ok, [False]]).astype(np.int8)
    d = np.diff(padded)
    starts, stops = np.nonzero(d == 1)[0], np.nonzero(d == -1)[0]
    return int(max((b - a - 1 for a, b in zip(starts, stops, strict=True)), default=0))


def free_edges(polygon: FloatArray, free: Mask, frame: GridFrame, params: ShelfParams) -> tuple[bool, ...]:
    """Whether each edge ``polygon[i] -> polygon[i + 1]`` of a CCW polygon faces free space.

    Parameters
    ----------
    polygon
        ``(N, 2)`` map metres, counter-clockwise.
    free
        ``(H, W)`` mask of free cells (with extracted obstacles, such as joined dashes, removed).
    frame, params
        Grid placement; ``free_probe_m`` and ``free_min_fraction``.

    Notes
    -----
    Points along the middle 80 % of the edge are probed outward along the edge's outer normal
    ``n = (dy, -dx) / L`` at depths from ``free_probe_m / 2`` to ``free_probe_m`` (a cell apart); a point is free
    if most of its probes are on free cells (off the map is not free), and the edge is free if at least
    ``free_min_fraction`` of its points are, or a run of free points spans at least ``free_min_stretch_m``
    (part of a face exposed: the longer unit of twin gondolas). Probing beyond the first half keeps a ragged
    SLAM outline from hiding a free face, and stays short of the far side of an aisle.
    """
    res = frame.resolution
    depths = np.arange(0.5 * params.free_probe_m, params.free_probe_m + 1e-9, res)
    out = []
    n = len(polygon)
    for i in range(n):
        p, q = polygon[i], polygon[(i + 1) % n]
        d = q - p
        length = float(np.hypot(*d))
        if length <= 0:
            out.append(False)
            continue
        normal = np.array([d[1], -d[0]]) / length
        m = max(3, math.ceil(length / res))
        t = np.linspace(0.1, 0.9, m)
        base = p + t[:, None] * d
        probe = base[:, None, :] + depths[None, :, None] * normal
        idx = frame.world_to_index(probe.reshape(-1, 2))
        inside = (idx[:, 0] >= 0) & (idx[:, 0] < frame.height) & (idx[:, 1] >= 0) & (idx[:, 1] < frame.width)
        ok = np.zeros(len(idx), dtype=bool)
        ok[inside] = free[idx[inside, 0], idx[inside, 1]]
        point_free = ok.reshape(m, len(depths)).mean(axis=1) > 0.5
        out.append(
            bool(point_free.mean() >= params.free_min_fraction)
            or _longest_stretch(point_free) * 0.8 * length / max(1, m - 1) >= params.free_min_stretch_m
        )
    return tuple(out)
