"""Where the controller aims on its path: the carrot, and stop points an obstacle covers.

The carrot is a point a lookahead ahead on the planned polyline (:class:`.path_line.PathLine`), moved past an
obstacle that blocks the path (a goal just behind an obstacle would trap the steering rule of :mod:`.steering`)
and never past the current stop point.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt
from scipy.spatial import cKDTree

from ..geometry import Pose2D, transform_points
from .path_line import PathLine

if TYPE_CHECKING:
    from .controller import ControllerParams

FloatArray = npt.NDArray[np.float64]


def blocked_stop_reached(
    line: PathLine, s: float, stop_s: float, pose: Pose2D, pts: FloatArray, prm: ControllerParams
) -> bool:
    """Whether a stop point an obstacle sits on counts as reached: the robot is at the last free point before it.

    Notes
    -----
    A stop point inside an inflated obstacle (a box at the end of a filming line) cannot be reached. Counting it
    reached as soon as the obstacle is *seen* would let the carrot run ahead and the robot cut the corner,
    leaving the rest of the line unfilmed; so the robot first drives along the path to where the blocked
    stretch begins (within ``safety_margin`` plus 0.1 m, where its braking stops it).
    """
    if not bool(near_obstacle(line.point(stop_s), pose, pts, prm.inflation)[0]):
        return False
    step = 0.5 * max(prm.waypoint_tolerance_m, 0.05)
    ahead = np.arange(s, stop_s + 1e-9, step)
    if ahead.size == 0:
        return True
    blocked = near_obstacle(line.points(ahead), pose, pts, prm.inflation)
    first = float(ahead[int(np.argmax(blocked))]) if blocked.any() else stop_s
    return s >= first - (0.1 + prm.safety_margin)


def near_obstacle(p: FloatArray, pose: Pose2D, pts: FloatArray, radius: float) -> npt.NDArray[np.bool_]:
    """Which map points ``(M, 2)`` lie within ``radius`` of a sensed obstacle point (base_link ``pts``)."""
    q = np.asarray(p, dtype=np.float64).reshape(-1, 2)
    if len(pts) == 0:
        return np.zeros(len(q), dtype=bool)
    world = transform_points(pose, pts)
    dist, _ = cKDTree(world).query(q, distance_upper_bound=radius)
    return np.asarray(dist < radius)


def carrot(line: PathLine, s: float, stop_s: float, pose: Pose2D, pts: FloatArray, prm: ControllerParams) -> FloatArray:
    """Carrot in base_link: a lookahead ahead on the path, or well beyond an obstacle blocking the path.

    Notes
    -----
    A goal just behind an obstacle is a local minimum of the nearest-free-point rule, so when the path within
    the horizon is blocked the carrot goes ``inflation + lookahead`` past the blocked stretch: deviating
    around the obstacle then brings the robot closer to its goal than stopping in front of it. The carrot never
    passes the current stop point: when the obstacle covers the stop point itself, the carrot waits at the last
    free point before it (the robot films the line as far as it can; the stop point then counts as reached).
    """
    step = 0.5 * max(prm.waypoint_tolerance_m, 0.05)
    ahead = np.arange(s, min(s + prm.horizon_m, line.total) + 1e-9, step)
    samples = line.points(ahead)
    blocked = near_obstacle(samples, pose, pts, prm.inflation)
    cs = min(s + prm.lookahead_m, stop_s)
    if blocked.any():
        j0 = int(np.argmax(blocked))
        if float(ahead[j0]) < stop_s:
            if bool(near_obstacle(line.point(stop_s), pose, pts, prm.inflation)[0]) and (
                stop_s > float(ahead[-1]) or blocked[j0 : int(np.searchsorted(ahead, stop_s))].all()
            ):
                cs = min(cs, max(float(ahead[j0]) - step, s))
            else:
                j1 = j0 + int(np.argmin(blocked[j0:])) if not blocked[j0:].all() else len(ahead) - 1
                cs = min(float(ahead[j1]) + prm.inflation + prm.lookahead_m, stop_s)
                while cs < stop_s and bool(near_obstacle(line.point(cs), pose, pts, prm.inflation)[0]):
                    cs = min(cs + step, stop_s)
    world = line.point(cs)
    c, sn = math.cos(pose.yaw), math.sin(pose.yaw)
    d = world - np.array([pose.x, pose.y])
    return np.array([c * d[0] + sn * d[1], -sn * d[0] + c * d[1]])
