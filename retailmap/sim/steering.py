"""The controller's steering rule (after Guzzi et al., ICRA 2013): the heading and speed toward a goal.

Given the obstacle points the robot senses (base_link) and a goal (the carrot of :mod:`.carrot`), the robot
drives toward the *free point nearest the goal* among the headings in front of it, braking in time for what is
ahead; :func:`integrate_unicycle` moves it for one control step.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from ..geometry import wrap_angle

if TYPE_CHECKING:
    from .controller import ControllerParams

FloatArray = npt.NDArray[np.float64]


def free_distances(points: FloatArray, headings: FloatArray, radius: float, horizon: float) -> FloatArray:
    """How far ``(A,)`` the robot centre can move along each heading before touching an inflated point.

    Notes
    -----
    For a point ``o`` and unit heading ``u``: ``a = o . u``, lateral ``d^2 = |o|^2 - a^2``; the disc of
    radius ``R`` around ``o`` is entered at ``a - sqrt(R^2 - d^2)`` when ``d < R`` and ``a > 0``.
    """
    if len(points) == 0:
        return np.full(headings.size, horizon)
    u = np.stack([np.cos(headings), np.sin(headings)], axis=1)
    a = u @ points.T
    d2 = np.sum(points * points, axis=1)[None, :] - a * a
    inside = (d2 < radius * radius) & (a > 0)
    entry = np.where(inside, a - np.sqrt(np.maximum(radius * radius - d2, 0.0)), np.inf)
    return np.asarray(np.clip(entry.min(axis=1), 0.0, horizon), dtype=np.float64)


def velocity_command(
    goal: FloatArray, pts: FloatArray, headings: FloatArray, v_prev: float, dt: float, prm: ControllerParams
) -> tuple[float, float]:
    """Velocity command toward the free point nearest ``goal`` (Guzzi et al.'s heading choice)."""
    dist = float(np.hypot(goal[0], goal[1]))
    bearing = math.atan2(goal[1], goal[0])
    free = free_distances(pts, headings, prm.inflation, prm.horizon_m)
    ux, uy = np.cos(headings), np.sin(headings)
    # the free point nearest the goal along each heading: the goal's projection, clipped to the free stretch
    reach = np.clip(goal[0] * ux + goal[1] * uy, 0.0, free)
    miss = np.hypot(goal[0] - reach * ux, goal[1] - reach * uy)
    # ties (e.g. a clear path) go to the heading closest to the goal's bearing
    best = int(np.argmin(miss + 1e-6 * np.abs(headings - bearing)))
    alpha = float(headings[best])
    if abs(bearing) > abs(alpha) + prm.heading_step_rad and reach[best] < 1e-9:
        alpha = bearing  # no heading gets nearer (the goal is behind): face it first
    w = float(np.clip(prm.heading_gain * alpha, -prm.max_angular_speed, prm.max_angular_speed))
    if abs(alpha) > prm.turn_in_place_rad and dist > prm.waypoint_tolerance_m:
        # turn on the spot toward the *chosen* free heading, not toward the goal itself: turning toward a goal
        # behind an obstacle while the free heading points elsewhere makes the robot dither in place
        return 0.0, w
    ahead = float(free[int(np.argmin(np.abs(headings)))])
    v = prm.max_speed * max(0.0, 1.0 - abs(alpha) / prm.turn_in_place_rad)
    # brake in time for the obstacle ahead and for the carrot (a stop point when it is one); braking is not
    # acceleration-limited, speeding up is
    brake = min(ahead - prm.safety_margin, dist)
    v = min(v, math.sqrt(2.0 * prm.max_accel * max(brake, 0.0)), float(reach[best]) / dt, v_prev + prm.max_accel * dt)
    return max(v, 0.0), w


def integrate_unicycle(x: float, y: float, yaw: float, v: float, w: float, dt: float) -> tuple[float, float, float]:
    """Exact unicycle motion over ``dt`` with constant ``v`` (m/s) and ``w`` (rad/s)."""
    if abs(w) < 1e-9:
        return x + v * dt * math.cos(yaw), y + v * dt * math.sin(yaw), yaw
    ny = yaw + w * dt
    return (
        x + v / w * (math.sin(ny) - math.sin(yaw)),
        y - v / w * (math.cos(ny) - math.cos(yaw)),
        float(wrap_angle(ny)),
    )
