"""From image detections to positions on shelf sides (docs/design.md section 6, "Placement").

For each frame: which shelf side the camera looks at (its optical axis against the sides' faces in the map),
where that face is (the laser range along the camera's bearing, which corrects the pose estimate across the
aisle), and for each detection the map point where its pixel ray meets the face: position along the side and
shelf level from its height.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ..camera import CameraModel, pixel_rays
from ..config import check
from ..geometry import FloatArray, Pose2D
from ..planes import VerticalPlane, intersect_vertical_plane
from ..shelves.records import ShelfSide


@dataclass(frozen=True, slots=True)
class ProjectionParams:
    """How detections are placed on shelf sides.

    Attributes
    ----------
    max_view_m
        Farthest shelf face considered in view along the optical axis.
    range_tolerance_m
        Largest disagreement between the laser range and the map's distance to the face before the frame is
        judged occluded (something stands between camera and shelf).
    shelf_levels_m
        ``(z_min, z_max)`` of each shelf level from the bottom, metres above the floor; a detection's level is
        the one its centre height falls in (nearest if between).
    along_margin_m
        A detection further than this outside its side's face is dropped.
    """

    max_view_m: float = 2.5
    range_tolerance_m: float = 0.25
    shelf_levels_m: tuple[tuple[float, float], ...] = ((0.20, 0.45), (0.48, 0.73))
    along_margin_m: float = 0.10

    def __post_init__(self) -> None:
        check(self.max_view_m > 0, "max_view_m must be positive")
        check(self.range_tolerance_m > 0, "range_tolerance_m must be positive")
        check(all(a < b for a, b in self.shelf_levels_m), "each shelf level needs z_min < z_max")
        object.__setattr__(self, "shelf_levels_m", tuple(tuple(map(float, lv)) for lv in self.shelf_levels_m))


@dataclass(frozen=True, slots=True)
class FrameView:
    """What one frame looks at: the side, its face plane as the laser places it, and the viewing distance."""

    side: ShelfSide
    plane: VerticalPlane
    map_distance_m: float
    laser_range_m: float | None


def face_normal(side: ShelfSide) -> FloatArray:
    """Unit ``(2,)`` normal of the side's face pointing from the shelf toward the driving line."""
    d = side.face_end - side.face_start
    n: FloatArray = np.array([-d[1], d[0]], dtype=np.float64) / max(float(np.hypot(*d)), 1e-12)
    mid_drive = 0.5 * (side.start + side.end)
    return n if float((mid_drive - side.face_start) @ n) > 0 else -n


def _ray_hits(origin: FloatArray, u: FloatArray, sides: Sequence[ShelfSide]) -> list[tuple[float, ShelfSide]]:
    """Distances along the 2-D ray ``origin + t u`` to the faces it hits from their front."""
    hits = []
    for s in sides:
        a, b = s.face_start, s.face_end
        d = b - a
        den = u[0] * (-d[1]) + u[1] * d[0]
        if abs(den) < 1e-12 or float(u @ face_normal(s)) >= 0:
            continue  # parallel, or looking at the face from behind
        w = a - origin
        t = (w[0] * (-d[1]) + w[1] * d[0]) / den
        v = (u[0] * w[1] - u[1] * w[0]) / den
        if t > 0 and 0.0 <= v <= 1.0:
            hits.append((float(t), s))
    return sorted(hits, key=lambda h: h[0])


def view_of_frame(
    camera: CameraModel,
    pose: Pose2D,
    sides: Sequence[ShelfSide],
    laser_range_m: float | None,
    laser_origin: FloatArray,
    params: ProjectionParams,
) -> tuple[FrameView | None, str]:
    """Find the side a frame looks at and place its face.

    Parameters
    ----------
    camera, pose
        The camera and the robot pose at the frame's time.
    sides
        Candidate sides (map metres).
    laser_range_m
        Laser range along the camera's bearing, from ``laser_origin`` (``(2,)`` map metres); ``None`` if the
        scan had no usable beam there.
    laser_origin
        Where the laser is in the map.
    params
        Tolerances.

    Returns
    -------
    view, reason
        The view, or ``None`` with the reason to skip the frame: ``no_side``, ``no_range`` or ``occluded``.

    Notes
    -----
    The map says which face the optical axis meets first; the laser says how far it really is. The face plane
    keeps the map's orientation and is moved along the bearing to the laser's hit point, so a pose error
    across the aisle does not scale or shift the projected products.
    """
    rot, centre = camera.optical_in_map(pose)
    axis = rot[:2, 2]
    norm = float(np.hypot(*axis))
    if norm < 1e-9:
        return None, "no_side"
    u = axis / norm
    hits = [h for h in _ray_hits(centre[:2], u, sides) if h[0] <= params.max_view_m]
    if not hits:
        return None, "no_side"
    dist, side = hits[0]
    if laser_range_m is None:
        return None, "no_range"
    # laser distance to the same face along the same bearing
    n = face_normal(side)
    den = float(u @ -n)
    laser_to_face = float((laser_origin - side.face_start) @ n) / den if den > 1e-9 else math.inf
    if abs(laser_range_m - laser_to_face) > params.range_tolerance_m:
        return None, "occluded"
    hit = laser_origin + laser_range_m * u
    return FrameView(side, VerticalPlane(hit, n), dist, laser_range_m), ""


def view_depth(camera: CameraModel, pose: Pose2D, view: FrameView) -> float:
    """Distance in metres along the optical axis from the camera to the face plane of ``view``.

    Notes
    -----
    A face at depth D along the axis shows fx / D pixels per metre at the image centre, so D / offset is the
    factor by which a frame must be enlarged to show products at the scale of a library built for the shelf
    offset (infinite when the axis runs parallel to the face).
    """
    rot, centre = camera.optical_in_map(pose)
    axis = rot[:, 2]
    n = view.plane.normal
    den = float(axis[:2] @ n)
    if abs(den) < 1e-9:
        return math.inf
    return abs(float((view.plane.point - centre[:2]) @ n) / den)


def shelf_level(z: npt.ArrayLike, levels: tuple[tuple[float, float], ...]) -> npt.NDArray[np.int64]:
    """Shelf level index of heights ``z`` (metres): the level containing it, else the nearest one."""
    zz = np.atleast_1d(np.asarray(z, dtype=np.float64))
    lv = np.asarray(levels, dtype=np.float64)
    dist = np.maximum(lv[None, :, 0] - zz[:, None], 0) + np.maximum(zz[:, None] - lv[None, :, 1], 0)
    return np.asarray(np.argmin(dist, axis=1), dtype=np.int64)


def project_pixels(
    camera: CameraModel, pose: Pose2D, view: FrameView, pixels: npt.ArrayLike, params: ProjectionParams
) -> tuple[FloatArray, FloatArray, npt.NDArray[np.int64], npt.NDArray[np.bool_]]:
    """Place pixel positions ``(N, 2)`` on the viewed side.

    Returns
    -------
    points, along, level, valid
        ``(N, 3)`` map points on the face plane, ``(N,)`` metres along the side, ``(N,)`` shelf levels, and
        ``(N,)`` whether the point falls on the side's face (within ``along_margin_m``).
    """
    origin, dirs = pixel_rays(camera, pose, np.asarray(pixels, dtype=np.float64).reshape(-1, 2))
    pts, ok = intersect_vertical_plane(origin, dirs, view.plane)
    along = view.side.along(np.nan_to_num(pts[:, :2]))
    m = params.along_margin_m
    ok &= (along >= -m) & (along <= view.side.face_length + m)
    level = shelf_level(np.nan_to_num(pts[:, 2]), params.shelf_levels_m)
    return pts, along, level, np.asarray(ok)
