"""Poses, SE(2) transforms and the one conversion between map metres and grid cells.

Conventions (used by every module of the package):

- **Map frame**: metres, x to the right, y up, yaw counter-clockwise from +x, in radians wrapped to
  ``[-pi, pi)``.
- **Grid cells**: ``(row, col)`` integers of the map image, row 0 at the *top* of the image (as the PGM is
  stored). Only image-facing code (map loading, shelf extraction on masks, rendering) uses cells, and it converts
  with :class:`GridFrame` and nothing else.

A ROS ``map_server`` origin is the pose of the lower-left corner of the lower-left pixel; the grid may be rotated
by the origin's yaw.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]


class Pose2D(NamedTuple):
    """A planar pose in the map frame: position in metres, heading in radians (CCW from +x)."""

    x: float
    y: float
    yaw: float


def wrap_angle(angle: npt.ArrayLike) -> FloatArray:
    """Wrap angles to ``[-pi, pi)``.

    Parameters
    ----------
    angle
        Angles in radians, any shape.

    Returns
    -------
    numpy.ndarray
        The same angles in ``[-pi, pi)``, float64, same shape.
    """
    a = np.asarray(angle, dtype=np.float64)
    return np.asarray((a + np.pi) % (2.0 * np.pi) - np.pi, dtype=np.float64)


def compose(a: Pose2D, b: Pose2D) -> Pose2D:
    """Return ``a ⊕ b``: pose ``b`` given in the frame of ``a``, expressed in ``a``'s parent frame."""
    c, s = math.cos(a.yaw), math.sin(a.yaw)
    return Pose2D(
        a.x + c * b.x - s * b.y,
        a.y + s * b.x + c * b.y,
        float(wrap_angle(a.yaw + b.yaw)),
    )


def inverse(a: Pose2D) -> Pose2D:
    """Return the inverse transform of ``a`` (so that ``compose(a, inverse(a))`` is the identity)."""
    c, s = math.cos(a.yaw), math.sin(a.yaw)
    return Pose2D(-c * a.x - s * a.y, s * a.x - c * a.y, float(wrap_angle(-a.yaw)))


def transform_points(pose: Pose2D, points: npt.ArrayLike) -> FloatArray:
    """Map points from the frame of ``pose`` to its parent frame.

    Parameters
    ----------
    pose
        The child frame's pose in the parent frame.
    points
        ``(N, 2)`` or ``(2,)`` coordinates in metres in the child frame.

    Returns
    -------
    numpy.ndarray
        The points in the parent frame, same shape, float64.
    """
    p = np.asarray(points, dtype=np.float64)
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    rot = np.array([[c, -s], [s, c]])
    return np.asarray(p @ rot.T + np.array([pose.x, pose.y]), dtype=np.float64)


def interpolate_pose(t: float, t0: float, p0: Pose2D, t1: float, p1: Pose2D) -> Pose2D:
    """Interpolate between two timestamped poses on SE(2), yaw along the shorter arc.

    Notes
    -----
    With ``u = (t - t0) / (t1 - t0)`` the position is ``(1 - u) p0 + u p1`` and the yaw is
    ``yaw0 + u * wrap(yaw1 - yaw0)``, which never turns the long way round through ``±pi``.
    """
    u = 0.0 if t1 == t0 else (t - t0) / (t1 - t0)
    dyaw = float(wrap_angle(p1.yaw - p0.yaw))
    return Pose2D(
        p0.x + u * (p1.x - p0.x),
        p0.y + u * (p1.y - p0.y),
        float(wrap_angle(p0.yaw + u * dyaw)),
    )


@dataclass(frozen=True, slots=True)
class GridFrame:
    """Placement of an image grid in the map frame: the one world <-> cell conversion.

    Parameters
    ----------
    resolution
        Cell size in metres.
    origin
        Pose of the lower-left corner of the lower-left cell (ROS ``map_server`` ``origin``).
    height, width
        Grid size in cells (image rows and columns).

    Notes
    -----
    Cell ``(row, col)`` has its centre at grid coordinates
    ``gx = (col + 0.5) r``, ``gy = (height - row - 0.5) r``; the map position is ``origin ⊕ (gx, gy)``.
    Fractional cells are allowed in both directions, so ``world_to_cell(cell_to_world(rc)) == rc``.
    """

    resolution: float
    origin: Pose2D
    height: int
    width: int

    def __post_init__(self) -> None:
        if not (self.resolution > 0 and math.isfinite(self.resolution)):
            raise ValueError(f"resolution must be a positive number, got {self.resolution!r}")
        if self.height <= 0 or self.width <= 0:
            raise ValueError(f"grid size must be positive, got {self.height} x {self.width}")

    def cell_to_world(self, rows: npt.ArrayLike, cols: npt.ArrayLike) -> FloatArray:
        """Map-frame ``(N, 2)`` metres of cell centres (or fractional cells) ``rows``, ``cols``."""
        r = np.asarray(rows, dtype=np.float64)
        c = np.asarray(cols, dtype=np.float64)
        g = np.stack([(c + 0.5) * self.resolution, (self.height - r - 0.5) * self.resolution], axis=-1)
        return transform_points(self.origin, g)

    def world_to_cell(self, points: npt.ArrayLike) -> FloatArray:
        """Fractional ``(N, 2)`` ``(row, col)`` of map-frame points ``(N, 2)`` (inverse of ``cell_to_world``)."""
        g = transform_points(inverse(self.origin), points)
        col = g[..., 0] / self.resolution - 0.5
        row = self.height - g[..., 1] / self.resolution - 0.5
        return np.stack([row, col], axis=-1)

    def world_to_index(self, points: npt.ArrayLike) -> npt.NDArray[np.int64]:
        """Integer ``(N, 2)`` ``(row, col)`` of the cells containing map-frame points (may be off the grid)."""
        return np.floor(self.world_to_cell(points) + 0.5).astype(np.int64)

    def world_to_pixel(self, points: npt.ArrayLike, scale: float = 1.0) -> FloatArray:
        """Image ``(N, 2)`` ``(x, y)`` pixel coordinates for drawing (OpenCV order), at ``scale`` px per cell.

        Pixel ``(0, 0)`` is the top-left corner of the top-left cell, so cell centres land on ``k + 0.5``.
        """
        rc = self.world_to_cell(points)
        return np.stack([(rc[..., 1] + 0.5) * scale, (rc[..., 0] + 0.5) * scale], axis=-1)

    def contains(self, points: npt.ArrayLike) -> npt.NDArray[np.bool_]:
        """Whether each map-frame point ``(N, 2)`` falls on the grid."""
        idx = self.world_to_index(points)
        return np.asarray(
            (idx[..., 0] >= 0) & (idx[..., 0] < self.height) & (idx[..., 1] >= 0) & (idx[..., 1] < self.width)
        )

    def extent(self) -> FloatArray:
        """Map-frame ``(4, 2)`` corners of the grid: lower-left, lower-right, upper-right, upper-left."""
        w, h = self.width * self.resolution, self.height * self.resolution
        return transform_points(self.origin, np.array([[0.0, 0.0], [w, 0.0], [w, h], [0.0, h]]))
