"""Shelf faces as vertical planes: ray-plane intersection, the plane from a laser range, plane homographies.

This is the geometry processing uses to put a detection onto the shelf (docs/design.md section 6, "Placement"):
back-project the pixel (:func:`~retailmap.camera.pixel_rays`), intersect the ray with the shelf face
found by the laser (:func:`shelf_plane_at_range`). The frame renderer uses the inverse direction: a textured
planar patch drawn into the image with :func:`plane_homography`.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from .camera import BASE_ORIGIN, CameraModel, pixel_rays
from .geometry import Pose2D

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]


class VerticalPlane(NamedTuple):
    """A vertical plane (a shelf face) in the map frame: a point ``(2,)`` on it and its unit normal ``(2,)``."""

    point: FloatArray
    normal: FloatArray


def intersect_vertical_plane(
    origin: npt.ArrayLike, directions: npt.ArrayLike, plane: VerticalPlane
) -> tuple[FloatArray, BoolArray]:
    """Intersect rays from ``origin`` with a vertical plane.

    Parameters
    ----------
    origin
        ``(3,)`` ray origin (map frame, metres).
    directions
        ``(N, 3)`` ray directions (need not be unit).
    plane
        The plane.

    Returns
    -------
    points
        ``(N, 3)`` intersection points (NaN where there is none).
    valid
        ``(N,)`` bool: the ray hits the plane in front of the origin.

    Notes
    -----
    With the 3-D normal ``n = (n_x, n_y, 0)`` and a point ``p0`` on the plane, ``s = n . (p0 - o) / n . d``
    and the hit is ``o + s d``; rays parallel to the plane (``|n . d| ~ 0``) or with ``s <= 0`` miss.
    """
    o = np.asarray(origin, dtype=np.float64).reshape(3)
    d = np.asarray(directions, dtype=np.float64).reshape(-1, 3)
    n = np.array([plane.normal[0], plane.normal[1], 0.0], dtype=np.float64)
    p0 = np.array([plane.point[0], plane.point[1], 0.0], dtype=np.float64)
    den = d @ n
    ok = np.abs(den) > 1e-12
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(ok, float(n @ (p0 - o)) / np.where(ok, den, 1.0), np.nan)
    valid = ok & (s > 0)
    pts = o + np.where(valid, s, np.nan)[:, None] * d
    return pts, np.asarray(valid)


def shelf_plane_at_range(
    camera: CameraModel, pose: Pose2D, range_m: float, laser_mount: Pose2D = BASE_ORIGIN
) -> VerticalPlane:
    """Return the shelf face seen by the camera, from the laser range along the camera's bearing.

    Parameters
    ----------
    camera, pose
        The camera and the robot pose.
    range_m
        Laser range (metres) from the laser origin along the camera's bearing (see
        :meth:`CameraModel.bearing_in_base`; in the laser frame that is ``bearing - laser_mount.yaw``).
    laser_mount
        The laser's planar pose on base_link.

    Returns
    -------
    VerticalPlane
        Through the laser hit point, facing the robot: normal ``-(cos b, sin b)`` for the map-frame bearing
        ``b``. The shelf is assumed perpendicular to the bearing (the robot drives along it).
    """
    b = pose.yaw + camera.bearing_in_base()
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    lx = pose.x + c * laser_mount.x - s * laser_mount.y
    ly = pose.y + s * laser_mount.x + c * laser_mount.y
    u = np.array([math.cos(b), math.sin(b)])
    return VerticalPlane(np.array([lx, ly]) + range_m * u, -u)


def pixels_to_shelf(
    camera: CameraModel,
    pose: Pose2D,
    pixels: npt.ArrayLike,
    range_m: float,
    laser_mount: Pose2D = BASE_ORIGIN,
) -> tuple[FloatArray, BoolArray]:
    """Map-frame 3-D points ``(N, 3)`` where pixels ``(N, 2)`` meet the shelf face at laser range ``range_m``.

    This is the placement of docs/design.md section 6: back-project (:func:`pixel_rays`), then intersect with
    :func:`shelf_plane_at_range`. Returns the points and a ``(N,)`` validity mask.
    """
    origin, dirs = pixel_rays(camera, pose, pixels)
    return intersect_vertical_plane(origin, dirs, shelf_plane_at_range(camera, pose, range_m, laser_mount))


def plane_homography(
    camera: CameraModel,
    pose: Pose2D,
    origin: npt.ArrayLike,
    u_axis: npt.ArrayLike,
    v_axis: npt.ArrayLike,
) -> tuple[FloatArray, FloatArray]:
    """Homography from plane coordinates to (undistorted) pixels, for drawing a planar patch into a frame.

    Parameters
    ----------
    camera, pose
        The camera and the robot pose.
    origin
        ``(3,)`` map-frame point of plane coordinate ``(0, 0)`` (e.g. a texture's top-left corner).
    u_axis, v_axis
        ``(3,)`` map-frame vectors of one plane unit along u and v (e.g. metres per texture pixel times the
        texture's right and down directions).

    Returns
    -------
    H
        ``(3, 3)``: ``[u_img, v_img, 1] ~ H [a, b, 1]`` for the point ``origin + a u_axis + b v_axis``; use it
        with ``cv2.warpPerspective(texture, H, (width, height))`` (pinhole image; apply distortion after, see
        :func:`~retailmap.camera.distortion_maps`).
    front
        ``(3,)`` the third row of ``H`` in camera depth units: plane points with ``front @ [a, b, 1] <= 0``
        are behind the camera. Clip the patch to the part in front before warping, because a homography
        also maps points behind the camera into the image.

    Notes
    -----
    In the optical frame a plane point is ``X_c = R^T (o - C) + a R^T u + b R^T v``, so
    ``K X_c = K [R^T u | R^T v | R^T (o - C)] [a, b, 1]^T``; the depth is the third row before ``K``.
    """
    rot, centre = camera.optical_in_map(pose)
    cols = np.stack(
        [
            rot.T @ np.asarray(u_axis, dtype=np.float64),
            rot.T @ np.asarray(v_axis, dtype=np.float64),
            rot.T @ (np.asarray(origin, dtype=np.float64) - centre),
        ],
        axis=1,
    )
    return np.asarray(camera.K @ cols, dtype=np.float64), np.asarray(cols[2], dtype=np.float64)
