"""What a simulated drive really did, for the run section of ``truth.json`` and the drive benchmark.

Three honest figures of one drive: whether it **completed** (and if not, where and why: the controller's
events), the share of the route's **planned waypoints** the robot passed within :data:`WAYPOINT_PASS_M`, and
per side with products the share of its length the camera **saw** from the true trajectory
(:func:`retailmap.mapping.coverage.side_coverage` with the store's walls, shelves and box as occluders).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt
from scipy.spatial import cKDTree

from ..camera import CameraModel
from ..mapping.coverage import CoverageParams, CoverageSide, OcclusionGrid, SideCoverage, side_coverage
from .controller import Trajectory
from .records import Store

#: A planned waypoint counts as passed when the true trajectory comes within this distance of it (m).
WAYPOINT_PASS_M = 0.35


def waypoint_pass_rate(
    waypoints: npt.ArrayLike, trajectory_xy: npt.ArrayLike, radius: float = WAYPOINT_PASS_M
) -> float:
    """Share of waypoints ``(K, 2+)`` that the trajectory ``(N, 2+)`` passes within ``radius`` metres."""
    wp = np.atleast_2d(np.asarray(waypoints, dtype=np.float64))[:, :2]
    tr = np.atleast_2d(np.asarray(trajectory_xy, dtype=np.float64))[:, :2]
    if wp.size == 0:
        return 1.0
    dist, _ = cKDTree(tr).query(wp)
    return float(np.mean(dist <= radius))


def coverage_params(store: Store, base: CoverageParams | None = None) -> CoverageParams:
    """Coverage settings for ``store``: a stretch is seen when the middle of each of its shelf levels is."""
    b = base or CoverageParams()
    mids = tuple(0.5 * (z0 + z1) for z0, z1 in store.params.shelf_levels)
    return CoverageParams(b.step_m, mids, b.max_view_m, b.max_incidence_rad, b.filmed_fraction)


def true_coverage(
    store: Store, camera: CameraModel, frame_poses: npt.ArrayLike, params: CoverageParams | None = None
) -> tuple[SideCoverage, ...]:
    """Per side of ``store`` that carries products, what the camera saw from the true poses ``(F, 3)`` of its frames.

    End panels (sides without departments) are left out: there is nothing on them to film.
    """
    sides = [CoverageSide(f.id, f.face_start, f.face_end, -f.normal) for f in store.faces if f.departments]
    extra = () if store.obstacle is None else (store.obstacle.footprint,)
    occlusion = OcclusionGrid.from_grid(store.grid, extra)
    return side_coverage(camera, frame_poses, sides, coverage_params(store, params), occlusion=occlusion)


def coverage_document(coverage: tuple[SideCoverage, ...], threshold: float) -> dict[str, Any]:
    """JSON form: ``{sides_total, sides_filmed, filmed_threshold, per_side: [{side_id, filmed_fraction, seen}]}``."""
    return {
        "sides_total": len(coverage),
        "sides_filmed": sum(c.filmed(threshold) for c in coverage),
        "filmed_threshold": threshold,
        "per_side": [
            {"side_id": c.side_id, "filmed_fraction": c.filmed_fraction, "seen": [list(iv) for iv in c.seen]}
            for c in coverage
        ],
    }


def drive_document(truth: Trajectory, planned_waypoints: npt.ArrayLike) -> dict[str, Any]:
    """JSON form of how the drive went: ``completed``, ``stop_reason``, ``events``, ``waypoints_passed``."""
    return {
        "completed": bool(truth.completed),
        "stop_reason": truth.stop_reason,
        "events": [{"t": e.t, "x": e.x, "y": e.y, "kind": e.kind, "target": list(e.target)} for e in truth.events],
        "waypoints_passed": waypoint_pass_rate(planned_waypoints, truth.poses),
    }
