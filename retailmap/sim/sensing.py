"""Obstacle sensors for the controller: a local costmap (the default) and a coarse laser scan.

A navigation stack does not steer on the raw scan: its local costmap holds the static map's obstacles and
whatever the laser has marked (here the movable box, once it is within range). :func:`costmap_sensor` returns
the obstacle points within ``max_range_m`` of the robot from a KD-tree of the occupied cells that border free
space and of points along the outline of every extra obstacle, so a control step costs a ball query instead of
a ray cast (the recorded scans are still ray-cast by :mod:`.laser`). :func:`laser_sensor` ray-casts a
coarse, short scan every step instead (what the controller used before; slower).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
from scipy.spatial import cKDTree

from ..geometry import FloatArray, Pose2D, inverse, transform_points
from ..maps import OccupancyGrid
from .laser import LaserSimulator, Obstacle, obstacle_edges, scan_points

#: ``sense(pose) -> (P, 2)`` obstacle points in base_link (metres) seen from the true pose.
Sensor = Callable[[Pose2D], FloatArray]


def _border_cells(grid: OccupancyGrid) -> FloatArray:
    """Map centres ``(P, 2)`` of occupied cells with a 4-neighbour that is not occupied (or off the grid)."""
    occ = grid.occupied
    pad = np.pad(occ, 1, constant_values=False)
    inner = pad[:-2, 1:-1] & pad[2:, 1:-1] & pad[1:-1, :-2] & pad[1:-1, 2:]
    rows, cols = np.nonzero(occ & ~inner)
    return grid.frame.cell_to_world(rows, cols).reshape(-1, 2)


def _outline_points(obstacles: Sequence[Obstacle], step: float) -> FloatArray:
    """Points ``(Q, 2)`` every ``step`` metres along the edges of the obstacles."""
    edges = obstacle_edges(obstacles)
    out = [np.zeros((0, 2))]
    for x0, y0, x1, y1 in edges.reshape(-1, 4):
        n = max(2, int(np.ceil(np.hypot(x1 - x0, y1 - y0) / step)) + 1)
        u = np.linspace(0.0, 1.0, n)[:, None]
        out.append(np.array([x0, y0]) + u * np.array([x1 - x0, y1 - y0]))
    return np.concatenate(out)


def costmap_sensor(
    grid: OccupancyGrid, extra_obstacles: Sequence[Obstacle] = (), *, max_range_m: float = 3.0
) -> Sensor:
    """Make a :data:`Sensor` that returns costmap obstacle points near the robot, in base_link.

    Parameters
    ----------
    grid
        The static map.
    extra_obstacles
        Obstacles not in the map (shapely polygons or ``(K, 2)`` corners), sampled at half the map resolution.
    max_range_m
        Radius of the local costmap (m).
    """
    pts = np.concatenate([_border_cells(grid), _outline_points(extra_obstacles, 0.5 * grid.resolution)])
    tree = cKDTree(pts)

    def sense(pose: Pose2D) -> FloatArray:
        idx = tree.query_ball_point([pose.x, pose.y], max_range_m)
        return transform_points(inverse(pose), pts[np.sort(np.asarray(idx, dtype=np.int64))].reshape(-1, 2))

    return sense


def laser_sensor(
    laser: LaserSimulator,
    extra_obstacles: Sequence[Obstacle] = (),
    *,
    beam_step_rad: float = math.radians(2.0),
    max_range: float = 3.0,
) -> Sensor:
    """Make a :data:`Sensor` from a laser simulator: a coarse, short, noise-free scan is all a reactive step needs."""
    p = laser.params
    angles = np.arange(p.angle_min, p.angle_max + 1e-9, beam_step_rad)

    def sense(pose: Pose2D) -> FloatArray:
        r = laser.scan(pose, extra_obstacles, angles=angles, max_range=max_range, noise=False)
        return scan_points(angles, r, p.mount)

    return sense
