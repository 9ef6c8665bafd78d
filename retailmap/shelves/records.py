"""The shelf records every later stage shares."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..geometry import FloatArray


@dataclass(frozen=True, slots=True, eq=False)
class Shelf:
    """One shelving unit (a free-standing gondola or a stretch of perimeter shelving).

    Attributes
    ----------
    id
        Shelf number, unique within a map, from 0.
    polygon
        ``(N, 2)`` float64 corners in map metres, counter-clockwise, not closed (first != last).
    against_wall
        True for perimeter shelving, whose wall-facing sides are not visited.
    free_edges
        One flag per polygon edge ``polygon[i] -> polygon[i + 1]``: whether that edge faces free space and is a
        shelf face the robot should film.
    kind
        ``"shelf"`` (free-standing), ``"wall_shelf"`` (shelving against the wall) or ``"fixture"`` (not shelving:
        a checkout, a counter, a rail, a table...; kept in the shelf layer, not filmed by default).
    reason
        Why the blob got its kind, one line with the numbers.
    """

    id: int
    polygon: FloatArray
    against_wall: bool = False
    free_edges: tuple[bool, ...] = ()
    kind: str = "shelf"
    reason: str = ""

    @property
    def centroid(self) -> FloatArray:
        """``(2,)`` mean of the corners in metres."""
        return np.asarray(self.polygon.mean(axis=0), dtype=np.float64)


@dataclass(frozen=True, slots=True, eq=False)
class ShelfSide:
    """One shelf face to film, as the directed segment the robot drives along it.

    The robot drives from ``start`` to ``end`` at ``offset_m`` from the face ``face_start -> face_end``, the
    camera looking at the face (for a right-facing camera each shelf is circled clockwise).

    Attributes
    ----------
    id
        Side number, unique within a map, from 0.
    shelf_id
        The :class:`Shelf` it belongs to.
    edge
        Index of the shelf polygon edge the face lies on.
    start, end
        ``(2,)`` map metres: where the robot starts and ends driving along the face.
    face_start, face_end
        ``(2,)`` map metres: the filmed stretch of the face, in driving order (``face_start`` is seen first).
        Positions "along the side" are metres from ``face_start`` toward ``face_end``.
    offset_m
        Distance between the driving line and the face.
    """

    id: int
    shelf_id: int
    edge: int
    start: FloatArray
    end: FloatArray
    face_start: FloatArray
    face_end: FloatArray
    offset_m: float

    @property
    def length(self) -> float:
        """Length of the driving segment in metres."""
        return float(np.hypot(*(self.end - self.start)))

    @property
    def face_length(self) -> float:
        """Length of the filmed face in metres."""
        return float(np.hypot(*(self.face_end - self.face_start)))

    @property
    def heading(self) -> float:
        """Driving direction (yaw, radians CCW from +x)."""
        d = self.end - self.start
        return math.atan2(float(d[1]), float(d[0]))

    def along(self, points: FloatArray) -> FloatArray:
        """Metres along the face from ``face_start`` of map points ``(N, 2)`` projected onto the face line."""
        d = self.face_end - self.face_start
        u = d / max(float(np.hypot(*d)), 1e-12)
        return np.asarray((np.asarray(points, dtype=np.float64) - self.face_start) @ u, dtype=np.float64)
