"""A locally reactive path-following controller (after Guzzi et al., ICRA 2013) for a unicycle robot.

Each control step the robot (1) advances its progress along the planned polyline, (2) puts a carrot a
lookahead ahead on the path (moved further on while it lies inside an obstacle, so the goal is always beyond
it), (3) inflates the obstacle points of the current laser scan by the robot radius plus a margin and, among
headings in front of it, drives toward the *free point nearest the carrot*, and (4) integrates the unicycle.
Sharp corners of the path are stop points: the robot reaches them and turns in place (toward the free heading
the reactive rule chose, never toward a goal behind an obstacle). Obstacles not in the map are avoided because
they are sensed; once past them the carrot pulls the robot back to its path. A stop point an obstacle covers
counts as reached at the last free point before it. When the robot makes no progress for ``stuck_timeout_s``
it gives the stop point up, and the time limit ends the drive: both are :class:`DriveEvent` records, and such a
drive is not ``completed``.

This module holds the drive loop (:func:`follow_path`), its parameters and records; the carrot and blocked stop
points are :mod:`.carrot`, the heading choice and unicycle motion :mod:`.steering`.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ..config import check
from ..geometry import Pose2D, wrap_angle
from .carrot import blocked_stop_reached, carrot
from .path_line import PathLine
from .sensing import Sensor
from .steering import integrate_unicycle, velocity_command

log = logging.getLogger(__name__)

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class ControllerParams:
    """Controller settings (paper: the robot tops at 1.4 m/s; 0.5 m/s keeps frames sharp).

    Parameters
    ----------
    max_speed, max_angular_speed, max_accel
        Limits in m/s, rad/s and m/s^2.
    control_rate_hz
        Control (and trajectory sampling) rate.
    robot_radius, safety_margin
        Obstacles are inflated by their sum (m).
    lookahead_m
        Carrot distance ahead along the path (m).
    waypoint_tolerance_m
        Distance at which a stop point (a sharp corner, the end) counts as reached.
    corner_angle_rad
        A path vertex turning by more than this is a stop point.
    turn_in_place_rad
        Heading errors above this are corrected by turning on the spot.
    heading_gain
        Angular speed per radian of heading error (1/s).
    heading_step_rad, heading_span_rad
        Candidate headings for the reactive step: ``-span .. span`` in steps of ``step``.
    horizon_m
        Free distance considered along each candidate heading (m).
    yaw_tolerance_rad
        Final alignment to the last waypoint's yaw.
    max_duration_s
        Give up after this much simulated time.
    stuck_timeout_s
        Recovery: when the robot has made no progress along the path for this long (e.g. a box right at a stop
        point makes it dither), it gives up that stop point and carries on toward the next one.
    """

    max_speed: float = 0.5
    max_angular_speed: float = 1.0
    max_accel: float = 0.5
    control_rate_hz: float = 10.0
    robot_radius: float = 0.2
    safety_margin: float = 0.05
    lookahead_m: float = 0.5
    waypoint_tolerance_m: float = 0.05
    corner_angle_rad: float = math.radians(30.0)
    turn_in_place_rad: float = math.radians(35.0)
    heading_gain: float = 2.0
    heading_step_rad: float = math.radians(2.0)
    heading_span_rad: float = math.radians(100.0)
    horizon_m: float = 2.5
    yaw_tolerance_rad: float = math.radians(2.0)
    max_duration_s: float = 7200.0
    stuck_timeout_s: float = 6.0

    def __post_init__(self) -> None:
        for name in (
            "max_speed",
            "max_angular_speed",
            "max_accel",
            "control_rate_hz",
            "lookahead_m",
            "waypoint_tolerance_m",
            "heading_gain",
            "heading_step_rad",
            "horizon_m",
            "max_duration_s",
            "yaw_tolerance_rad",
            "stuck_timeout_s",
        ):
            value = getattr(self, name)
            check(value > 0 and math.isfinite(value), f"{name} must be a positive number, got {value}")
        check(self.robot_radius >= 0 and self.safety_margin >= 0, "robot_radius and safety_margin must be >= 0")
        check(
            0 < self.turn_in_place_rad < math.pi, f"turn_in_place_rad must be in (0, pi), got {self.turn_in_place_rad}"
        )
        check(0 < self.heading_span_rad <= math.pi, f"heading_span_rad must be in (0, pi], got {self.heading_span_rad}")

    @property
    def inflation(self) -> float:
        """Obstacle inflation radius (m)."""
        return self.robot_radius + self.safety_margin


@dataclass(frozen=True, slots=True)
class DriveEvent:
    """Something that kept the robot from following its path exactly, at time ``t`` (s) and map ``x, y``.

    ``kind`` is ``stuck`` (no progress for ``stuck_timeout_s``: the stop point ``target`` was given up) or
    ``time_limit`` (``max_duration_s`` ran out).
    """

    t: float
    x: float
    y: float
    kind: str
    target: tuple[float, float]


@dataclass(frozen=True, slots=True)
class Trajectory:
    """The true motion: ``stamps (N,)`` s at the control rate, ``poses (N, 3)`` x, y, yaw in the map.

    ``completed`` is true only when the end of the path was reached within ``max_duration_s`` *and* no stop
    point was given up on the way; ``events`` says where and why otherwise.
    """

    stamps: FloatArray
    poses: FloatArray
    completed: bool
    events: tuple[DriveEvent, ...] = ()

    @property
    def stop_reason(self) -> str | None:
        """``None`` for a completed drive, else a one-line account of the first thing that went wrong."""
        if self.completed:
            return None
        if not self.events:
            return "the end of the path was not reached"
        e = self.events[0]
        what = {"stuck": "stuck, gave up the stop point", "time_limit": "time limit reached before the end"}
        more = f" (+{len(self.events) - 1} more)" if len(self.events) > 1 else ""
        return (
            f"{what.get(e.kind, e.kind)} at ({e.x:.2f}, {e.y:.2f}) after {e.t:.0f} s, "
            f"heading for ({e.target[0]:.2f}, {e.target[1]:.2f}){more}"
        )


def follow_path(
    path: npt.ArrayLike,
    sense: Sensor,
    params: ControllerParams | None = None,
    *,
    start: Pose2D | None = None,
    t0: float = 0.0,
) -> Trajectory:
    """Drive a unicycle robot along a path with the locally reactive controller.

    Parameters
    ----------
    path
        ``(K, 2)`` or ``(K, 3)`` waypoints (x, y[, yaw]) in the map; consecutive points form the polyline.
        A yaw column sets the final heading; otherwise the robot keeps the heading of the last segment.
    sense
        Obstacle points in base_link seen from a pose (see :func:`laser_sensor`).
    params
        Controller settings.
    start
        Start pose (default: the first waypoint, facing along the first segment).
    t0
        Time stamp of the first pose (s).

    Returns
    -------
    Trajectory
        True poses at the control rate.
    """
    prm = params or ControllerParams()
    wp = np.asarray(path, dtype=np.float64)
    if wp.ndim != 2 or wp.shape[1] not in (2, 3) or len(wp) < 1:
        raise ValueError(f"path must be (K, 2) or (K, 3) with K >= 1, got {wp.shape}")
    line = PathLine(wp[:, :2], prm.corner_angle_rad) if len(wp) > 1 else None
    if start is None:
        yaw0 = wp[0, 2] if wp.shape[1] == 3 else 0.0
        if line is not None and line.total > 0:
            d = line.point(min(0.1, line.total)) - line.xy[0]
            yaw0 = math.atan2(d[1], d[0])
        start = Pose2D(float(wp[0, 0]), float(wp[0, 1]), float(yaw0))
    final_yaw = float(wp[-1, 2]) if wp.shape[1] == 3 else None
    dt = 1.0 / prm.control_rate_hz
    headings = np.arange(-prm.heading_span_rad, prm.heading_span_rad + 1e-9, prm.heading_step_rad)
    x, y, yaw = start
    v = 0.0
    s = 0.0
    stop_i = 0
    out = [(t0, x, y, yaw)]
    steps = int(prm.max_duration_s * prm.control_rate_hz)
    completed = False
    events: list[DriveEvent] = []
    best_progress, best_k = (-1, -1.0), 0
    stuck_steps = max(1, round(prm.stuck_timeout_s * prm.control_rate_hz))
    for k in range(1, steps + 1):
        pose = Pose2D(x, y, yaw)
        pts = sense(pose)
        here = np.array([x, y])
        if line is not None:
            stop_s = float(line.stops[stop_i])
            s = line.project(here, s, min(stop_s, s + 2.0 * prm.lookahead_m + prm.horizon_m))
            if (stop_i, s) > (best_progress[0], best_progress[1] + 0.01):
                best_progress, best_k = (stop_i, s), k
            stuck = k - best_k > stuck_steps
            if stuck:
                target = line.point(stop_s)
                log.info("controller: no progress for %.0f s near (%.2f, %.2f)", prm.stuck_timeout_s, x, y)
                events.append(DriveEvent(t0 + k * dt, x, y, "stuck", (float(target[0]), float(target[1]))))
                best_k = k
            if (
                stuck
                or np.linalg.norm(line.point(stop_s) - here) < prm.waypoint_tolerance_m
                or blocked_stop_reached(line, s, stop_s, pose, pts, prm)
            ):
                s = stop_s
                if stop_i + 1 < len(line.stops):
                    stop_i += 1
            at_end = stop_i == len(line.stops) - 1 and s >= line.total - 1e-9
            goal = None if at_end else carrot(line, s, float(line.stops[stop_i]), pose, pts, prm)
        else:
            goal = None
        if goal is None:  # at the end: align the heading and stop
            err = 0.0 if final_yaw is None else float(wrap_angle(final_yaw - yaw))
            if abs(err) < prm.yaw_tolerance_rad and abs(v) < 1e-6:
                completed = not events
                break
            v, w = 0.0, float(np.clip(prm.heading_gain * err, -prm.max_angular_speed, prm.max_angular_speed))
        else:
            v, w = velocity_command(goal, pts, headings, v, dt, prm)
        x, y, yaw = integrate_unicycle(x, y, yaw, v, w, dt)
        out.append((t0 + k * dt, x, y, yaw))
    else:
        end = wp[-1]
        events.append(DriveEvent(out[-1][0], x, y, "time_limit", (float(end[0]), float(end[1]))))
        log.warning("controller stopped after %.0f s without reaching the end of the path", prm.max_duration_s)
    arr = np.asarray(out, dtype=np.float64)
    return Trajectory(arr[:, 0].copy(), np.ascontiguousarray(arr[:, 1:]), completed, tuple(events))
