"""The side-facing camera: intrinsics (pinhole + plumb_bob), mount on the robot, projection both ways.

Frames (REP 103 / REP 105):

- **map**: metres, x right, y up (as :mod:`retailmap.geometry`), **z up from the floor**.
- **base_link**: the robot, x forward, y left, z up, origin on the floor; its planar pose in the map is the
  robot's :class:`~retailmap.geometry.Pose2D`.
- **camera body** (``camera_link``): placed on base_link by :class:`MountPose` (x, y, z, roll, pitch, yaw;
  ``R = Rz(yaw) Ry(pitch) Rx(roll)``); its x axis is the viewing direction, y left, z up. The default mount
  is 0.46 m above the floor looking to the robot's **right** (``yaw = -pi/2``), horizontal.
- **optical frame** (``camera_optical_frame``): z forward along the optical axis, x right in the image, y down
  in the image. It is the camera body rotated by the fixed REP 103 rotation :data:`R_BODY_OPTICAL`.

Pixels are OpenCV ``(u, v)`` = (column, row) with pixel centres on integers, so the image spans
``[-0.5, width - 0.5] x [-0.5, height - 0.5]`` and its centre is ``((width - 1) / 2, (height - 1) / 2)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import cv2
import numpy as np
import numpy.typing as npt

from .config import check
from .geometry import Pose2D

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]

#: Columns are the optical frame's x (right), y (down), z (forward) axes expressed in the camera body frame.
R_BODY_OPTICAL: FloatArray = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])

#: Default horizontal field of view of the side camera (radians), a common webcam / RGB-D value.
DEFAULT_HFOV = math.radians(60.0)
_DEFAULT_F = 320.0 / math.tan(DEFAULT_HFOV / 2.0)
#: The identity planar pose (a laser at the base_link origin).
BASE_ORIGIN = Pose2D(0.0, 0.0, 0.0)
#: Points closer than this in front of the camera (metres) are not projected.
MIN_DEPTH_M = 1e-3


def rotation_rpy(roll: float, pitch: float, yaw: float) -> FloatArray:
    """Rotation matrix ``Rz(yaw) Ry(pitch) Rx(roll)`` (ROS fixed-axis roll-pitch-yaw), ``(3, 3)``."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    return np.asarray(rz @ ry @ rx, dtype=np.float64)


def rpy_from_rotation(rot: npt.ArrayLike) -> tuple[float, float, float]:
    """Roll, pitch, yaw of a rotation matrix (inverse of :func:`rotation_rpy`, pitch in ``[-pi/2, pi/2]``)."""
    r = np.asarray(rot, dtype=np.float64)
    pitch = math.asin(max(-1.0, min(1.0, -r[2, 0])))
    roll = math.atan2(r[2, 1], r[2, 2])
    yaw = math.atan2(r[1, 0], r[0, 0])
    return roll, pitch, yaw


@dataclass(frozen=True, slots=True)
class MountPose:
    """Pose of the camera body frame on ``base_link``: metres and radians (default: 0.46 m up, facing right)."""

    x: float = 0.0
    y: float = 0.0
    z: float = 0.46
    roll: float = 0.0
    pitch: float = 0.0
    yaw: float = -math.pi / 2.0

    def __post_init__(self) -> None:
        vals = (self.x, self.y, self.z, self.roll, self.pitch, self.yaw)
        check(all(math.isfinite(v) for v in vals), f"camera mount must be finite numbers, got {vals}")

    def rotation_optical(self) -> FloatArray:
        """``(3, 3)`` rotation of the optical frame in base_link (columns: optical x, y, z axes)."""
        return np.asarray(rotation_rpy(self.roll, self.pitch, self.yaw) @ R_BODY_OPTICAL, dtype=np.float64)

    def translation(self) -> FloatArray:
        """``(3,)`` camera centre in base_link, metres."""
        return np.array([self.x, self.y, self.z], dtype=np.float64)

    @classmethod
    def from_optical(cls, rotation: npt.ArrayLike, translation: npt.ArrayLike) -> MountPose:
        """Mount from the optical frame's rotation and translation in base_link (e.g. a ``/tf_static`` entry)."""
        r_body = np.asarray(rotation, dtype=np.float64) @ R_BODY_OPTICAL.T
        vals = [*np.asarray(translation, dtype=np.float64).tolist(), *rpy_from_rotation(r_body)]
        # snap float round-off (quaternion round trips) so that a default mount reads back equal
        x, y, z, roll, pitch, yaw = (0.0 if abs(v) < 1e-12 else float(v) for v in vals)
        return cls(x, y, z, roll, pitch, yaw)


@dataclass(frozen=True, slots=True)
class CameraModel:
    """A calibrated pinhole camera with plumb_bob distortion, mounted on the robot.

    Parameters
    ----------
    width, height
        Image size in pixels.
    fx, fy, cx, cy
        Focal lengths and principal point in pixels (OpenCV / ROS ``K``).
    distortion
        plumb_bob coefficients ``(k1, k2, p1, p2, k3)`` (OpenCV / ROS ``D``).
    mount
        Camera body pose on base_link.

    Notes
    -----
    The defaults are a 640 x 480 camera with a 60 degree horizontal field of view
    (``fx = 320 / tan(30 deg) = 554.3``), no distortion, principal point at the image centre.
    """

    width: int = 640
    height: int = 480
    fx: float = _DEFAULT_F
    fy: float = _DEFAULT_F
    cx: float = 319.5
    cy: float = 239.5
    distortion: tuple[float, float, float, float, float] = (0.0, 0.0, 0.0, 0.0, 0.0)
    mount: MountPose = field(default_factory=MountPose)

    def __post_init__(self) -> None:
        check(self.width > 0 and self.height > 0, f"image size must be positive, got {self.width} x {self.height}")
        check(self.fx > 0 and self.fy > 0, f"focal lengths must be positive, got fx={self.fx}, fy={self.fy}")
        check(len(self.distortion) == 5, f"distortion needs 5 plumb_bob coefficients, got {len(self.distortion)}")
        vals = (self.fx, self.fy, self.cx, self.cy, *self.distortion)
        check(all(math.isfinite(v) for v in vals), f"camera intrinsics must be finite, got {vals}")

    @property
    def K(self) -> FloatArray:
        """``(3, 3)`` camera matrix."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    @property
    def D(self) -> FloatArray:
        """``(5,)`` plumb_bob distortion coefficients."""
        return np.asarray(self.distortion, dtype=np.float64)

    @property
    def hfov(self) -> float:
        """Horizontal field of view in radians (pinhole, ignoring distortion)."""
        return 2.0 * math.atan2(self.width / 2.0, self.fx)

    def optical_in_map(self, pose: Pose2D) -> tuple[FloatArray, FloatArray]:
        """Rotation ``(3, 3)`` and centre ``(3,)`` of the optical frame in the map frame at robot pose ``pose``."""
        c, s = math.cos(pose.yaw), math.sin(pose.yaw)
        rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        rot = rz @ self.mount.rotation_optical()
        centre = np.array([pose.x, pose.y, 0.0]) + rz @ self.mount.translation()
        return np.asarray(rot, dtype=np.float64), np.asarray(centre, dtype=np.float64)

    def bearing_in_base(self) -> float:
        """Yaw in base_link of the optical axis projected on the floor (``-pi/2`` for the default mount)."""
        z = self.mount.rotation_optical()[:, 2]
        return math.atan2(float(z[1]), float(z[0]))


def distort_normalized(camera: CameraModel, xy: npt.ArrayLike) -> FloatArray:
    """Apply plumb_bob distortion to normalized image coordinates ``(N, 2)`` (``x = X/Z``, ``y = Y/Z``).

    Notes
    -----
    ``r^2 = x^2 + y^2``, radial factor ``1 + k1 r^2 + k2 r^4 + k3 r^6``,
    ``x' = x f + 2 p1 x y + p2 (r^2 + 2 x^2)``, ``y' = y f + p1 (r^2 + 2 y^2) + 2 p2 x y`` (OpenCV's model).
    """
    p = np.asarray(xy, dtype=np.float64)
    k1, k2, p1, p2, k3 = camera.distortion
    x, y = p[..., 0], p[..., 1]
    r2 = x * x + y * y
    f = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3))
    xd = x * f + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x)
    yd = y * f + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y
    return np.stack([xd, yd], axis=-1)


def project_points(camera: CameraModel, pose: Pose2D, points: npt.ArrayLike) -> tuple[FloatArray, BoolArray]:
    """Project map-frame 3-D points into the image taken at robot pose ``pose``.

    Parameters
    ----------
    camera
        The camera and its mount.
    pose
        The robot (base_link) pose in the map.
    points
        ``(N, 3)`` map-frame points in metres (z up from the floor).

    Returns
    -------
    pixels
        ``(N, 2)`` float64 ``(u, v)`` pixel coordinates (NaN for points behind the camera).
    visible
        ``(N,)`` bool: in front of the camera and inside the image.

    Notes
    -----
    ``X_c = R^T (X - C)`` with ``(R, C)`` from :meth:`CameraModel.optical_in_map`; then the pinhole
    ``(x, y) = (X_c / Z_c, Y_c / Z_c)``, plumb_bob distortion, ``u = fx x' + cx``, ``v = fy y' + cy``.
    Far outside the field of view polynomial distortion can fold points back into the image, so a point
    counts as visible only if its *undistorted* pinhole pixel also lies within the image enlarged by half.
    """
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    rot, centre = camera.optical_in_map(pose)
    cam = (pts - centre) @ rot
    z = cam[:, 2]
    front = z > MIN_DEPTH_M
    with np.errstate(divide="ignore", invalid="ignore"):
        xy = cam[:, :2] / np.where(front, z, np.nan)[:, None]
    xyd = distort_normalized(camera, xy)
    uv = np.stack([camera.fx * xyd[:, 0] + camera.cx, camera.fy * xyd[:, 1] + camera.cy], axis=1)
    u0, v0 = camera.fx * xy[:, 0] + camera.cx, camera.fy * xy[:, 1] + camera.cy
    w, h = camera.width, camera.height
    with np.errstate(invalid="ignore"):
        inside = (uv[:, 0] >= -0.5) & (uv[:, 0] <= w - 0.5) & (uv[:, 1] >= -0.5) & (uv[:, 1] <= h - 0.5)
        sane = (np.abs(u0 - camera.cx) <= 0.75 * w + abs(camera.cx - w / 2)) & (
            np.abs(v0 - camera.cy) <= 0.75 * h + abs(camera.cy - h / 2)
        )
    return uv, np.asarray(front & inside & sane)


def undistort_pixels(camera: CameraModel, pixels: npt.ArrayLike) -> FloatArray:
    """Normalized image coordinates ``(N, 2)`` of pixels ``(N, 2)``, distortion removed (OpenCV iteration)."""
    px = np.asarray(pixels, dtype=np.float64).reshape(-1, 1, 2)
    if not any(camera.distortion):
        flat = px.reshape(-1, 2)
        return np.stack([(flat[:, 0] - camera.cx) / camera.fx, (flat[:, 1] - camera.cy) / camera.fy], axis=1)
    crit = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 50, 1e-12)
    out = cv2.undistortPoints(px, camera.K, camera.D, None, None, None, crit)
    return np.asarray(out, dtype=np.float64).reshape(-1, 2)


def pixel_rays(camera: CameraModel, pose: Pose2D, pixels: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Back-project pixels to rays in the map frame.

    Parameters
    ----------
    camera, pose
        The camera and the robot pose when the frame was taken.
    pixels
        ``(N, 2)`` ``(u, v)`` pixel coordinates.

    Returns
    -------
    origin
        ``(3,)`` camera centre in the map frame (metres).
    directions
        ``(N, 3)`` unit ray directions in the map frame.
    """
    xy = undistort_pixels(camera, pixels)
    d_cam = np.concatenate([xy, np.ones((len(xy), 1))], axis=1)
    d_cam /= np.linalg.norm(d_cam, axis=1, keepdims=True)
    rot, centre = camera.optical_in_map(pose)
    return centre, np.asarray(d_cam @ rot.T, dtype=np.float64)


def distortion_maps(camera: CameraModel) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.float32]]:
    """Build ``cv2.remap`` maps that turn a pinhole (undistorted) rendering into the camera's distorted image.

    Returns ``(map_x, map_y)``, each ``(height, width) float32``: distorted pixel ``(u, v)`` takes the pinhole
    image's value at ``(map_x[v, u], map_y[v, u])``. With zero distortion they are the identity.
    """
    u, v = np.meshgrid(np.arange(camera.width, dtype=np.float64), np.arange(camera.height, dtype=np.float64))
    xy = undistort_pixels(camera, np.stack([u.ravel(), v.ravel()], axis=1))
    mx = (camera.fx * xy[:, 0] + camera.cx).reshape(camera.height, camera.width)
    my = (camera.fy * xy[:, 1] + camera.cy).reshape(camera.height, camera.width)
    return mx.astype(np.float32), my.astype(np.float32)
