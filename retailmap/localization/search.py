"""Coarse correlative search: the pose near a guess where most scan returns land on a wall.

Used when ICP from the recorded pose fails (a large heading error or a re-localization jump puts the start
outside ICP's basin): every pose of a grid of headings and positions around the guess is scored by how many
returns fall within a tolerance of a wall (a distance-field look-up per return), and the best one starts ICP.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from ..geometry import Pose2D
from .walls import WallModel

FloatArray = npt.NDArray[np.float64]


def _steps(half: float, step: float) -> FloatArray:
    n = math.floor(half / step + 1e-9)
    return step * np.arange(-n, n + 1, dtype=np.float64)


def correlative_search(
    model: WallModel,
    points: FloatArray,
    guess: Pose2D,
    xy_half_m: float,
    xy_step_m: float,
    yaw_half_rad: float,
    yaw_step_rad: float,
    tolerance_m: float,
    max_points: int = 90,
) -> tuple[Pose2D, float]:
    """Best pose on the search grid around ``guess`` and the fraction of returns near a wall there.

    Parameters
    ----------
    model
        The map's walls.
    points
        ``(K, 2)`` scan returns on base_link (m).
    guess
        Centre of the search.
    xy_half_m, xy_step_m
        Half-width and step of the position grid (m), both axes.
    yaw_half_rad, yaw_step_rad
        Half-width and step of the heading grid (rad).
    tolerance_m
        A return within this distance of a wall counts as matched.
    max_points
        At most this many returns (evenly spaced over the scan) are scored.

    Notes
    -----
    For each heading the returns are rotated once, then every position offset is a shift of the same rotated
    points, so the cost is one distance-field look-up per (pose, return). Ties go to the candidate nearest the
    guess (offsets are visited from the centre outward).
    """
    dxy = _steps(xy_half_m, xy_step_m)
    dyaw = _steps(yaw_half_rad, yaw_step_rad)
    dyaw = dyaw[np.argsort(np.abs(dyaw), kind="stable")]
    ox, oy = np.meshgrid(dxy, dxy, indexing="ij")
    shifts = np.stack([ox.ravel(), oy.ravel()], axis=1)
    shifts = shifts[np.argsort(np.hypot(shifts[:, 0], shifts[:, 1]), kind="stable")]
    if len(points) > max_points:
        points = points[np.linspace(0, len(points) - 1, max_points).astype(np.int64)]
    best, best_score = guess, -1.0
    for a in dyaw:
        yaw = guess.yaw + float(a)
        c, s = math.cos(yaw), math.sin(yaw)
        rot = points @ np.array([[c, s], [-s, c]]) + np.array([guess.x, guess.y])
        world = rot[None, :, :] + shifts[:, None, :]
        near = (model.distance_at(world) <= tolerance_m).mean(axis=1)
        k = int(np.argmax(near))
        if near[k] > best_score:
            best_score = float(near[k])
            best = Pose2D(guess.x + float(shifts[k, 0]), guess.y + float(shifts[k, 1]), yaw)
    return best, best_score
