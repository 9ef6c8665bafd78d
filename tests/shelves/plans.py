"""Hand-built drawn-plan grids for the shelf tests (filled rectangles in map metres)."""

from __future__ import annotations

import numpy as np

from retailmap.geometry import GridFrame, Pose2D
from retailmap.maps import FREE, OCCUPIED, OccupancyGrid

RES = 0.05


def paint(data: np.ndarray, x0: float, y0: float, x1: float, y1: float, value: int = OCCUPIED) -> None:
    """Set the cells covering the map rectangle [x0, x1] x [y0, y1] (origin at 0, 0, no rotation)."""
    h = data.shape[0]
    c0, c1 = round(x0 / RES), round(x1 / RES)
    r0, r1 = h - round(y1 / RES), h - round(y0 / RES)
    data[r0:r1, c0:c1] = value


def room(width_m: float, height_m: float, wall_m: float) -> np.ndarray:
    """A free room with walls ``wall_m`` thick along the image border."""
    data = np.full((round(height_m / RES), round(width_m / RES)), FREE, dtype=np.int8)
    paint(data, 0, 0, width_m, wall_m)
    paint(data, 0, height_m - wall_m, width_m, height_m)
    paint(data, 0, 0, wall_m, height_m)
    paint(data, width_m - wall_m, 0, width_m, height_m)
    return data


def grid_of(data: np.ndarray, name: str = "plan") -> OccupancyGrid:
    return OccupancyGrid(data, GridFrame(RES, Pose2D(0.0, 0.0, 0.0), data.shape[0], data.shape[1]), name=name)


def drawn_plan() -> OccupancyGrid:
    """15 x 10 m store, 0.2 m walls, two gondolas and two stretches of perimeter shelving.

    - gondola A: x 3-6, y 3-4; gondola B: x 8-9, y 2-7;
    - perimeter shelf C, a thickening of the bottom wall: x 2-7, 0.6 m deep in front of the wall (y 0.2-0.8);
    - perimeter shelf D, a protrusion of the right wall: x 13.8-14.8, y 4-8.
    """
    data = room(15.0, 10.0, 0.2)
    paint(data, 3.0, 3.0, 6.0, 4.0)
    paint(data, 8.0, 2.0, 9.0, 7.0)
    paint(data, 2.0, 0.2, 7.0, 0.8)
    paint(data, 13.8, 4.0, 14.8, 8.0)
    return grid_of(data)


def outlined(data: np.ndarray, margin_m: float = 1.0) -> np.ndarray:
    """The grid as the SLAM-style plan family draws it: every solid an occupied outline around unknown cells,
    inside a ``margin_m`` unknown border (the laser saw both faces of a thick wall, nothing beyond)."""
    import cv2

    from retailmap.maps import UNKNOWN

    m = round(margin_m / RES)
    padded = np.pad(data, m, constant_values=UNKNOWN)
    solid = (padded == OCCUPIED).astype(np.uint8)
    inner = cv2.erode(solid, np.ones((3, 3), np.uint8), borderType=cv2.BORDER_CONSTANT, borderValue=0)
    padded[inner > 0] = UNKNOWN
    return padded
