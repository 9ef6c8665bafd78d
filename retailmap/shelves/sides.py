"""Shelf sides: each free shelf edge becomes the directed segment the robot drives to film it.

The driving line lies ``offset_m`` outside the edge. With the camera on the robot's right the robot keeps the
shelf on its right, so it circles each shelf clockwise; with the camera on the left, counter-clockwise. Where the
driving line is not drivable (obstacles inflated by the robot radius) it is clipped to its longest drivable
stretch, or dropped; every clip, drop and skip is reported.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..maps import OccupancyGrid
from .masks import Mask, inflated_free_mask
from .params import CameraSide, ShelfParams
from .records import Shelf, ShelfSide

log = logging.getLogger(__name__)


@dataclass(frozen=True, slots=True)
class SideIssue:
    """A shelf edge whose side was skipped, clipped or dropped.

    Attributes
    ----------
    shelf_id, edge
        The shelf and its polygon edge.
    action
        ``"skipped"`` (edge too short), ``"clipped"`` (kept its longest drivable stretch) or ``"dropped"``.
    reason
        One line saying why, with the numbers.
    kept_m
        Length of driving line kept (0 when skipped or dropped).
    """

    shelf_id: int
    edge: int
    action: str
    reason: str
    kept_m: float = 0.0


@dataclass(frozen=True, slots=True, eq=False)
class SideResult:
    """The result of :func:`shelf_sides`.

    Attributes
    ----------
    sides
        Sides with ids ``0 .. n-1``, grouped by shelf, in driving order around each shelf.
    issues
        Every skipped, clipped or dropped side.
    drivable
        ``(H, W)`` bool: the inflated free-space mask the lines were checked against.
    """

    sides: tuple[ShelfSide, ...]
    issues: tuple[SideIssue, ...]
    drivable: Mask


def _runs(ok: np.ndarray) -> list[tuple[int, int]]:
    """``(start, stop)`` of every run of True in a 1-D bool array, longest first."""
    padded = np.concatenate([[False], ok, [False]]).astype(np.int8)
    d = np.diff(padded)
    starts, stops = np.nonzero(d == 1)[0], np.nonzero(d == -1)[0]
    return sorted(zip(starts.tolist(), stops.tolist(), strict=True), key=lambda r: r[0] - r[1])


def shelf_sides(shelves: Sequence[Shelf], grid: OccupancyGrid, params: ShelfParams | None = None) -> SideResult:
    """Make the directed shelf sides of every free shelf edge.

    Parameters
    ----------
    shelves
        Shelves with CCW polygons and ``free_edges`` flags (from :func:`extract_shelves`).
    grid
        The map the drivable mask is built on (see :func:`inflated_free_mask`; the shelves count as obstacles).
    params
        ``offset_m``, ``camera_side``, ``robot_radius_m``, ``min_edge_m``, ``min_side_m``.

    Returns
    -------
    SideResult
        Sides, issues and the drivable mask.

    Notes
    -----
    For a CCW edge ``p -> q`` of length ``L`` the outer normal is ``n = (dy, -dx) / L`` and the driving line runs
    from ``p + o n`` to ``q + o n``, shelf on the robot's left. A right-facing camera needs the shelf on the right,
    so the line is reversed (``q + o n -> p + o n``) and the edges are taken in reverse order: clockwise around
    the shelf. The line is sampled every half cell; the longest run of samples on drivable cells is kept, and so
    is every other run at least ``free_min_stretch_m`` long (a side each); the filmed face is a run's projection
    back onto the edge.
    """
    p = params or ShelfParams()
    drivable = inflated_free_mask(grid, p.robot_radius_m, shelves)
    frame = grid.frame
    step = 0.5 * frame.resolution
    sides: list[ShelfSide] = []
    issues: list[SideIssue] = []
    for shelf in shelves:
        poly = shelf.polygon
        n = len(poly)
        flags = shelf.free_edges or (True,) * n
        order = range(n - 1, -1, -1) if p.camera_side is CameraSide.RIGHT else range(n)
        for e in order:
            if not flags[e]:
                continue
            a, b = poly[e], poly[(e + 1) % n]
            if p.camera_side is CameraSide.RIGHT:
                a, b = b, a
            d = b - a
            length = float(np.hypot(*d))
            if length < p.min_edge_m:
                issues.append(SideIssue(shelf.id, e, "skipped", f"edge {length:.2f} m < min_edge_m {p.min_edge_m} m"))
                continue
            u = d / length
            # outward normal: right of the CCW direction; in driving order for a right camera it is on the left
            normal = np.array([u[1], -u[0]]) if p.camera_side is CameraSide.LEFT else np.array([-u[1], u[0]])
            m = max(2, math.ceil(length / step) + 1)
            t = np.linspace(0.0, length, m)
            line = a + p.offset_m * normal + t[:, None] * u
            idx = frame.world_to_index(line)
            inside = (idx[:, 0] >= 0) & (idx[:, 0] < frame.height) & (idx[:, 1] >= 0) & (idx[:, 1] < frame.width)
            ok = np.zeros(m, dtype=bool)
            ok[inside] = drivable[idx[inside, 0], idx[inside, 1]]
            runs = _runs(ok)
            # the longest drivable stretch, and any other at least free_min_stretch_m long (a face interrupted
            # by a unit joined to it, e.g. the bar of a T either side of its stem), in driving order
            keep = [
                r
                for k, r in enumerate(runs)
                if float(t[r[1] - 1] - t[r[0]]) >= (p.min_side_m if k == 0 else p.free_min_stretch_m)
            ]
            if not keep:
                kept = float(t[runs[0][1] - 1] - t[runs[0][0]]) if runs else 0.0
                issues.append(
                    SideIssue(shelf.id, e, "dropped", f"drivable stretch {kept:.2f} m < min_side_m {p.min_side_m} m")
                )
                continue
            for i0, i1 in sorted(keep):
                t0, t1 = float(t[i0]), float(t[i1 - 1])
                if i0 > 0 or i1 < m:
                    issues.append(
                        SideIssue(
                            shelf.id,
                            e,
                            "clipped",
                            f"{t1 - t0:.2f} of {length:.2f} m drivable at {p.offset_m} m",
                            t1 - t0,
                        )
                    )
                face_start, face_end = a + t0 * u, a + t1 * u
                sides.append(
                    ShelfSide(
                        len(sides),
                        shelf.id,
                        e,
                        face_start + p.offset_m * normal,
                        face_end + p.offset_m * normal,
                        face_start,
                        face_end,
                        p.offset_m,
                    )
                )
    log.info("%d sides on %d shelves, %d issues", len(sides), len(shelves), len(issues))
    return SideResult(tuple(sides), tuple(issues), drivable)
