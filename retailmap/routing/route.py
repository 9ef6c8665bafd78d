"""The planned route record and its files: ``route.json`` and a nav2-style waypoint YAML.

``route.json`` is the typed, versioned document of :mod:`retailmap.documents.route` (schema there; read it
back with :func:`retailmap.documents.route.read_route`).

The waypoint YAML uses the ``poses: - pose: {position, orientation}`` layout of the ROS route-manager /
waypoint-follower tools (quaternion orientation, frame ``map``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import numpy as np
import yaml

from ..documents.route import route_document, write_route_document
from ..geometry import FloatArray, Pose2D


class DroppedSide(NamedTuple):
    """A shelf edge the route does not film, and why (``side_id`` is -1 when no side was made for it)."""

    shelf_id: int
    edge: int
    side_id: int
    reason: str


@dataclass(frozen=True, slots=True, eq=False)
class RouteSegment:
    """One shelf side in route order: drive ``start -> end`` (map metres) filming shelf ``shelf_id``."""

    side_id: int
    shelf_id: int
    start: FloatArray
    end: FloatArray

    @property
    def length(self) -> float:
        """Segment length in metres."""
        return float(np.hypot(*(self.end - self.start)))


@dataclass(frozen=True, slots=True, eq=False)
class Route:
    """A planned shelf-scanning route.

    Attributes
    ----------
    cost_m
        Closed-route driving length the solver optimized: sides plus free-space connections, metres.
    lower_bound_m
        Proven lower bound on ``cost_m`` (``None`` when the solver gives none).
    optimal
        Whether ``cost_m`` is proven optimal (gap 0).
    greedy_cost_m
        The paper's greedy baseline (nearest unvisited side) on the same costs, for comparison.
    waypoints
        ``(N, 3)`` ``x, y, yaw`` poses along the whole route, spaced for a waypoint follower.
    path
        ``(M, 2)`` the whole drivable polyline in metres, from the start back to the start.
    warnings
        What degraded the plan (a coarsened path graph, a solver out of time), one line each.
    """

    map_name: str
    solver: str
    cost_m: float
    lower_bound_m: float | None
    optimal: bool
    greedy_cost_m: float
    start: Pose2D
    start_source: str
    segments: tuple[RouteSegment, ...]
    waypoints: FloatArray
    path: FloatArray
    seconds: float
    dropped_sides: tuple[DroppedSide, ...] = field(default=())
    warnings: tuple[str, ...] = field(default=())

    @property
    def path_length_m(self) -> float:
        """Length of the drawn (string-pulled) polyline, at most ``cost_m``."""
        return float(np.hypot(*np.diff(self.path, axis=0).T).sum()) if len(self.path) > 1 else 0.0

    @property
    def improvement_over_greedy_pct(self) -> float:
        """How much shorter than the greedy baseline the route is, in percent of the greedy length."""
        return 100.0 * (self.greedy_cost_m - self.cost_m) / self.greedy_cost_m if self.greedy_cost_m else 0.0


def _r(x: float, nd: int = 4) -> float:
    return round(float(x), nd)


def waypoints_yaml(waypoints: FloatArray, frame_id: str = "map") -> str:
    """Waypoints ``(N, 3)`` as a route-manager / waypoint-follower YAML document."""
    poses = []
    for x, y, yaw in waypoints:
        poses.append(
            {
                "pose": {
                    "position": {"x": _r(x), "y": _r(y), "z": 0.0},
                    "orientation": {"x": 0.0, "y": 0.0, "z": _r(math.sin(yaw / 2), 6), "w": _r(math.cos(yaw / 2), 6)},
                }
            }
        )
    doc = {"frame_id": frame_id, "mode": "sequential", "poses": poses}
    return "# retailmap shelf-scanning route: follow in order\n" + yaml.safe_dump(doc, sort_keys=False)


def write_route(route: Route, json_path: str | Path) -> tuple[Path, Path]:
    """Write ``route.json`` (:mod:`retailmap.documents.route`) and ``<stem>_waypoints.yaml`` beside it.

    Returns both paths.
    """
    jp = write_route_document(route_document(route), json_path)
    yp = jp.with_name(jp.stem + "_waypoints.yaml")
    yp.write_text(waypoints_yaml(route.waypoints), encoding="utf-8")
    return jp, yp


def discretize(points: FloatArray, spacing_m: float, yaw: float | None = None) -> FloatArray:
    """Poses ``(K, 3)`` every ``spacing_m`` along a polyline ``(N, 2)``, ends included.

    The yaw is the local direction of travel unless a fixed ``yaw`` is given (a shelf side is driven straight).
    """
    pts = np.asarray(points, dtype=np.float64)
    if len(pts) == 1:
        return np.array([[pts[0, 0], pts[0, 1], 0.0 if yaw is None else yaw]])
    seg = np.hypot(*np.diff(pts, axis=0).T)
    keep = np.concatenate([[True], seg > 1e-9])
    pts, seg = pts[keep], seg[seg > 1e-9]
    if len(pts) == 1:
        return np.array([[pts[0, 0], pts[0, 1], 0.0 if yaw is None else yaw]])
    s = np.concatenate([[0.0], np.cumsum(seg)])
    n = max(1, math.ceil(s[-1] / spacing_m))
    q = np.linspace(0.0, s[-1], n + 1)
    xy = np.stack([np.interp(q, s, pts[:, 0]), np.interp(q, s, pts[:, 1])], axis=1)
    if yaw is None:
        k = np.clip(np.searchsorted(s, q, side="right") - 1, 0, len(seg) - 1)
        d = pts[k + 1] - pts[k]
        yaws = np.arctan2(d[:, 1], d[:, 0])
    else:
        yaws = np.full(len(q), yaw)
    return np.column_stack([xy, yaws])
