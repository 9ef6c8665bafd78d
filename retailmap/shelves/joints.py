"""Split joined gondolas into units: T, L and comb joints, twin gondolas back to back, a gondola joined to a run.

A blob that fills its minimum-area rectangle badly but is made of a few rectangles in that rectangle's frame is
cut into those rectangles, longest first; each becomes its own shelf with its own sides.
"""

from __future__ import annotations

import math

import cv2
import numpy as np
import numpy.typing as npt

from .params import ShelfParams

#: A row of a candidate rectangle counts as full when this fraction of its cells is in the blob.
ROW_FULL = 0.97

Cells = tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]
Rect = tuple[int, int, int, int]  # row0, col0, row1, col1 (exclusive)


def _runs(mask: npt.NDArray[np.bool_]) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64], npt.NDArray[np.int64]]:
    """Every horizontal run of True in ``mask``: ``(row, start col, stop col)`` arrays."""
    h, w = mask.shape
    padded = np.zeros((h, w + 2), np.int8)
    padded[:, 1:-1] = mask
    d = np.diff(padded, axis=1)
    rs, cs = np.nonzero(d == 1)
    _, ce = np.nonzero(d == -1)
    return rs.astype(np.int64), cs.astype(np.int64), ce.astype(np.int64)  # both sorted row-major, paired


def _along_rows(mask: npt.NDArray[np.bool_], min_width: int, tol: int) -> list[tuple[int, int, Rect]]:
    """All-True rectangles at least ``min_width`` tall along the rows, within ``tol`` cells of the longest.

    Returns ``(long side, short side, rect)`` per candidate: each run of the mask eroded by a ``min_width`` x 1
    column (cells with ``min_width`` cells of blob above and below) is grown up and down as far as its rows
    stay full (``ROW_FULL`` of their cells: a turned raster is ragged by a cell along its edges).
    """
    k = np.ones((min_width, 1), np.uint8)
    eroded = cv2.erode(mask.astype(np.uint8), k, borderType=cv2.BORDER_CONSTANT, borderValue=0) > 0
    _, c0, c1 = _runs(eroded)
    if len(c0) == 0:
        return []
    length = c1 - c0
    top = int(length.max())
    out = []
    for a, b in {(int(x), int(y)) for x, y, n in zip(c0, c1, length, strict=True) if n >= top - tol}:
        full = np.asarray(mask[:, a:b].mean(axis=1) >= ROW_FULL, dtype=bool)
        _, lo, hi = _runs(full[None, :])
        j = int(np.argmax(hi - lo))
        out.append((b - a, int(hi[j] - lo[j]), (int(lo[j]), a, int(hi[j]), b)))
    return out


def _longest_rect(mask: npt.NDArray[np.bool_], min_width: int) -> Rect | None:
    """The all-True rectangle of ``mask`` with the longest long side (within ``min_width``), then the largest.

    Notes
    -----
    Along the rows: erode the mask by a ``min_width`` x 1 column, so that each True cell has ``min_width``
    cells of blob above and below it; the longest horizontal runs of the eroded mask are the longest
    rectangles ``min_width`` tall, which are then grown up and down as far as their columns stay full. The same
    on the transposed mask gives rectangles along the columns. Of the rectangles whose long side is within
    ``min_width`` cells of the longest, the largest wins: a rounded corner a cell short does not cut a wall
    run lengthwise into strips.
    """
    found = [(n, w, r) for n, w, r in _along_rows(mask, min_width, min_width)]
    found += [(n, w, (c0, r0, c1, r1)) for n, w, (r0, c0, r1, c1) in _along_rows(mask.T, min_width, min_width)]
    if not found:
        return None
    top = max(n for n, _, _ in found)
    return max((t for t in found if t[0] >= top - min_width), key=lambda t: (t[0] * t[1], t[0]))[2]


def split_joints(
    xs: npt.NDArray[np.int64], ys: npt.NDArray[np.int64], p: ShelfParams, res: float, trim: bool = False
) -> list[Cells]:
    """Cut a blob of cells (columns ``xs``, rows ``ys``) into its rectangular units.

    Parameters
    ----------
    xs, ys
        The blob's cells.
    p
        ``joint_max_fill`` (a blob filling its rectangle this well is one unit), ``joint_min_width_m`` (the
        narrowest unit), ``min_length_m`` (the shortest), ``joint_min_cover`` (the rectangles must cover this
        fraction of the blob, else it is not made of rectangles and stays whole).
    res
        Cell size in metres.
    trim
        A blob that is one rectangle and slivers too small to be units loses the slivers (wall shelving or a
        gondola joined to the wall, cut from the wall by an opening, takes bits of the wall beside a joint with
        it; they would widen its rectangle).

    Returns
    -------
    list
        The units' cells; ``[(xs, ys)]`` when the blob stays whole.

    Notes
    -----
    The blob is turned into the frame of its minimum-area rectangle (cell centres rotated about the centre and
    rounded, then closed by one cell against rounding holes). There, the longest all-blob rectangle is taken
    out repeatedly (:func:`_longest_rect`): at a T or comb joint the straight-through gondola is longer than the
    one that ends at it, and of twin gondolas back to back the longer one comes out whole. Every cell then goes
    to the nearest rectangle, so the units partition the blob.
    """
    n = len(xs)
    pts = np.stack([xs, ys], axis=1).astype(np.float64)
    (cx, cy), (rw, rh), angle = cv2.minAreaRect(pts.astype(np.float32))
    if n / ((rw + 1.0) * (rh + 1.0)) >= p.joint_max_fill or n < 4:
        return [(xs, ys)]
    a = math.radians(angle)
    rot = np.array([[math.cos(a), math.sin(a)], [-math.sin(a), math.cos(a)]])
    q = np.floor((pts - np.floor([cx, cy])) @ rot.T + 0.5).astype(np.int64)
    q0 = q.min(axis=0) - 1
    local = q - q0
    mask: npt.NDArray[np.uint8] = np.zeros((int(local[:, 1].max()) + 2, int(local[:, 0].max()) + 2), np.uint8)
    mask[local[:, 1], local[:, 0]] = 1
    if abs(math.sin(2 * a)) > 1e-6:
        mask = np.asarray(cv2.morphologyEx(mask, cv2.MORPH_CLOSE, np.ones((3, 3), np.uint8)), dtype=np.uint8)
    left = mask.astype(bool)
    min_w = max(1, round(p.joint_min_width_m / res))
    min_len = max(min_w, round(p.min_length_m / res))
    rects: list[Rect] = []
    covered = 0
    while len(rects) < p.joint_max_units:
        r = _longest_rect(left, min_w)
        if r is None or max(r[2] - r[0], r[3] - r[1]) < min_len:
            break
        rects.append(r)
        covered += int(left[r[0] : r[2], r[1] : r[3]].sum())
        left[r[0] : r[2], r[1] : r[3]] = False
    if trim and len(rects) == 1 and covered >= p.joint_min_cover * mask.sum() and covered < n:
        r0, c0, r1, c1 = rects[0]
        lx, ly = local[:, 0], local[:, 1]
        inside = (lx >= c0) & (lx < c1) & (ly >= r0) & (ly < r1)
        return [(xs[inside], ys[inside])]
    if len(rects) < 2 or covered < p.joint_min_cover * mask.sum():
        return [(xs, ys)]
    # nearest rectangle of each cell (distance from a point to an axis-aligned box)
    px, py = local[:, 0].astype(np.float64), local[:, 1].astype(np.float64)
    dist = np.empty((len(rects), n))
    for k, (r0, c0, r1, c1) in enumerate(rects):
        dx = np.maximum(np.maximum(c0 - px, px - (c1 - 1)), 0.0)
        dy = np.maximum(np.maximum(r0 - py, py - (r1 - 1)), 0.0)
        dist[k] = np.hypot(dx, dy)
    owner = dist.argmin(axis=0)
    return [(xs[owner == k], ys[owner == k]) for k in range(len(rects)) if (owner == k).any()]


def _rect(xs: npt.NDArray[np.int64], ys: npt.NDArray[np.int64]) -> tuple[npt.NDArray[np.float64], float, float]:
    """Unit long axis, long side and short side (cells) of the minimum-area rectangle of some cells."""
    pts = np.stack([xs, ys], axis=1).astype(np.float32)
    box = cv2.boxPoints(cv2.minAreaRect(pts)).astype(np.float64)
    e1, e2 = box[1] - box[0], box[2] - box[1]
    n1, n2 = float(np.hypot(*e1)) + 1.0, float(np.hypot(*e2)) + 1.0
    e = e1 if n1 >= n2 else e2
    return e / max(float(np.hypot(*e)), 1e-12), max(n1, n2), min(n1, n2)


def split_twins(xs: npt.NDArray[np.int64], ys: npt.NDArray[np.int64], p: ShelfParams, res: float) -> list[Cells]:
    """Cut a SLAM outline into twin gondolas back to back, or leave it whole.

    A twin gondola (two single-sided units back to back, of different lengths) shows in a laser map as one
    closed contour with a step in one long side. SLAM insides are ragged by a cell or two, so of the cuts of
    :func:`split_joints` only this one is taken: exactly two units, both along the blob's long axis (within 10
    degrees), side by side, each between a third and two thirds of the blob's depth and at least
    ``joint_min_width_m`` deep, the blob at least ``shelf_min_length_m`` long.

    Returns
    -------
    list
        The two units' cells, or ``[(xs, ys)]``.
    """
    whole = [(xs, ys)]
    axis, length, depth = _rect(xs, ys)
    if length * res < p.shelf_min_length_m:
        return whole
    parts = split_joints(xs, ys, p, res)
    if len(parts) != 2:
        return whole
    cos_tol = math.cos(math.radians(10.0))
    for px, py in parts:
        a, _, d = _rect(px, py)
        if abs(float(a @ axis)) < cos_tol or not depth / 3 <= d <= 2 * depth / 3 or d * res < p.joint_min_width_m:
            return whole
    return parts
