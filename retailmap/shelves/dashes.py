"""Join dashed racks: collinear short occupied strokes (rack legs seen by a low laser) into one line.

A warehouse rack often shows in a SLAM map only as a row of dashes with gaps about as long as the dashes. A
square closing wide enough for those gaps would also glue every shelf to a nearby wall, so only gaps *along*
a dash's own axis are closed: two dashes are joined when they point the same way, lie on one line and their
facing ends are close.
"""

from __future__ import annotations

import logging
import math
from typing import NamedTuple

import cv2
import numpy as np
import numpy.typing as npt

from ..geometry import GridFrame
from .masks import Mask, cells
from .params import ShelfParams

log = logging.getLogger(__name__)


class Dashes(NamedTuple):
    """Dash strokes in pixel coordinates ``(x = col, y = row)``.

    Attributes
    ----------
    ends
        ``(N, 2, 2)`` float64 end points of each stroke's centre line.
    direction
        ``(N, 2)`` unit vectors from ``ends[:, 0]`` to ``ends[:, 1]``.
    thickness
        ``(N,)`` stroke thickness in cells.
    """

    ends: npt.NDArray[np.float64]
    direction: npt.NDArray[np.float64]
    thickness: npt.NDArray[np.float64]


def find_dashes(mask: Mask, frame: GridFrame, params: ShelfParams) -> Dashes:
    """Find the short elongated components of ``mask`` (8-connected) that may be dashes of a rack."""
    n, labels, stats, _ = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=8)
    max_len = cells(params.dash_max_length_m, frame)
    ends, dirs, thick = [], [], []
    for k in range(1, n):
        x, y, w, h = stats[k, :4]
        if max(w, h) > max_len + 2:
            continue
        ys, xs = np.nonzero(labels[y : y + h, x : x + w] == k)
        pts = np.stack([xs + x, ys + y], axis=1).astype(np.float32)
        rect = cv2.minAreaRect(pts)
        (cx, cy), (rw, rh) = rect[0], rect[1]
        length, width = max(rw, rh) + 1.0, min(rw, rh) + 1.0
        if length > max_len or length < params.dash_min_aspect * width:
            continue
        box = cv2.boxPoints(rect).astype(np.float64)
        e1, e2 = box[1] - box[0], box[2] - box[1]
        e = e1 if np.hypot(*e1) >= np.hypot(*e2) else e2
        u = e / max(float(np.hypot(*e)), 1e-12)
        half = (length - 1.0) / 2.0
        c = np.array([cx, cy])
        ends.append([c - half * u, c + half * u])
        dirs.append(u)
        thick.append(width)
    if not ends:
        return Dashes(np.zeros((0, 2, 2)), np.zeros((0, 2)), np.zeros(0))
    return Dashes(np.asarray(ends, dtype=np.float64), np.asarray(dirs, dtype=np.float64), np.asarray(thick))


def join_dashes(mask: Mask, frame: GridFrame, params: ShelfParams) -> tuple[Mask, int]:
    """Bridge the gaps between collinear dashes of ``mask``.

    Returns
    -------
    mask
        ``mask`` with a straight bridge drawn between each joined pair of facing dash ends.
    joins
        How many bridges were drawn.

    Notes
    -----
    Dashes ``i`` and ``j`` are joined when (1) their directions differ by at most ``dash_angle_tol_deg``
    (modulo 180 degrees), (2) the closest pair of their end points is at most ``dash_gap_m`` apart, and (3) each
    of those two end points lies within ``dash_lateral_tol_m`` of the other dash's axis line. Only the closest
    end pair is bridged, so a row of dashes becomes one polyline without fattening it.
    """
    d = find_dashes(mask, frame, params)
    n = len(d.thickness)
    if n < 2 or params.dash_gap_m <= 0:
        return mask.copy(), 0
    gap = cells(params.dash_gap_m, frame)
    lateral = cells(params.dash_lateral_tol_m, frame) + 0.5
    cos_tol = math.cos(math.radians(params.dash_angle_tol_deg))
    # (n, n, 2, 2): distance between end a of dash i and end b of dash j
    diff = d.ends[:, None, :, None, :] - d.ends[None, :, None, :, :]
    dist = np.hypot(diff[..., 0], diff[..., 1])
    flat = dist.reshape(n, n, 4)
    best = flat.argmin(axis=2)
    closest = flat.min(axis=2)
    aligned = np.abs(d.direction @ d.direction.T) >= cos_tol
    out = mask.astype(np.uint8)
    joins = 0
    for i, j in zip(*np.nonzero(np.triu(aligned & (closest <= gap), k=1)), strict=True):
        ea, eb = divmod(int(best[i, j]), 2)
        p, q = d.ends[i, ea], d.ends[j, eb]
        if _off_axis(q, d.ends[i, 0], d.direction[i]) > lateral or _off_axis(p, d.ends[j, 0], d.direction[j]) > lateral:
            continue
        width = max(1, round(float(min(d.thickness[i], d.thickness[j]))))
        cv2.line(out, tuple(int(v) for v in np.rint(p)), tuple(int(v) for v in np.rint(q)), 1, width, cv2.LINE_8)
        joins += 1
    log.debug("%d dashes, %d joined gaps", n, joins)
    return np.asarray(out > 0), joins


def _off_axis(point: npt.NDArray[np.float64], origin: npt.NDArray[np.float64], u: npt.NDArray[np.float64]) -> float:
    """Distance of ``point`` from the line through ``origin`` along unit ``u``."""
    v = point - origin
    return abs(float(v[0] * u[1] - v[1] * u[0]))
