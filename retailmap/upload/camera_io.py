"""``camera.yaml`` (ROS camera_calibration_parsers layout + the mount pose) and ROS ``CameraInfo`` K/D/R/P arrays.

``camera.yaml``::

    image_width: 640
    image_height: 480
    camera_name: side_camera
    camera_matrix: {rows: 3, cols: 3, data: [fx, 0, cx, 0, fy, cy, 0, 0, 1]}
    distortion_model: plumb_bob
    distortion_coefficients: {rows: 1, cols: 5, data: [k1, k2, p1, p2, k3]}
    rectification_matrix: {rows: 3, cols: 3, data: [1, 0, 0, 0, 1, 0, 0, 0, 1]}
    projection_matrix: {rows: 3, cols: 4, data: [fx, 0, cx, 0, 0, fy, cy, 0, 0, 0, 1, 0]}
    mount: {parent_frame: base_link, x: 0.0, y: 0.0, z: 0.46, roll: 0.0, pitch: 0.0, yaw: -1.5707963}

The first block is what ROS calibration tools write; ``mount`` (metres, radians; the camera *body* frame on
base_link, see :mod:`retailmap.camera`) is ours and required, since processing cannot place a detection
without it. Rectification and projection matrices are written for ROS tools and ignored on reading.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import yaml

from ..camera import CameraModel, MountPose
from ..errors import ConfigError, UploadError
from ..inputs import MAX_IMAGE_PIXELS, finite_number, load_yaml

FloatArray = npt.NDArray[np.float64]

_MOUNT_KEYS = ("x", "y", "z", "roll", "pitch", "yaw")
_REQUIRED = ("image_width", "image_height", "camera_matrix", "distortion_coefficients", "mount")


#: Largest frame side accepted, pixels.
MAX_SIDE_PX = 16384


def camera_to_dict(camera: CameraModel, name: str = "side_camera") -> dict[str, Any]:
    """Return the ``camera.yaml`` document of ``camera`` as plain Python types."""
    k, d, r, p = camera_info_arrays(camera)
    m = camera.mount
    return {
        "image_width": camera.width,
        "image_height": camera.height,
        "camera_name": name,
        "camera_matrix": {"rows": 3, "cols": 3, "data": [float(v) for v in k]},
        "distortion_model": "plumb_bob",
        "distortion_coefficients": {"rows": 1, "cols": 5, "data": [float(v) for v in d]},
        "rectification_matrix": {"rows": 3, "cols": 3, "data": [float(v) for v in r]},
        "projection_matrix": {"rows": 3, "cols": 4, "data": [float(v) for v in p]},
        "mount": {"parent_frame": "base_link", **{key: float(getattr(m, key)) for key in _MOUNT_KEYS}},
    }


def save_camera_yaml(path: str | Path, camera: CameraModel) -> Path:
    """Write ``camera.yaml`` atomically (temporary name, then rename); returns the path."""
    out = Path(path)
    tmp = out.with_name(f".{out.name}.partial")
    tmp.write_text(yaml.safe_dump(camera_to_dict(camera), sort_keys=False, default_flow_style=None), encoding="utf-8")
    os.replace(tmp, out)
    return out


def _matrix(doc: dict[str, Any], key: str, size: int, path: Path) -> list[float]:
    block = doc[key]
    data = block.get("data") if isinstance(block, dict) else block
    if not isinstance(data, list) or len(data) != size:
        raise UploadError(f"{path}: '{key}' must hold {size} numbers (a list or {{data: [...]}})")
    try:
        vals = [float(v) for v in data]
    except (TypeError, ValueError):
        raise UploadError(f"{path}: '{key}' must hold numbers, got {data!r}") from None
    if not all(math.isfinite(v) for v in vals):
        raise UploadError(f"{path}: '{key}' must hold finite numbers")
    return vals


def camera_from_dict(doc: Any, path: Path = Path("camera.yaml")) -> CameraModel:
    """Build a :class:`CameraModel` from a ``camera.yaml`` document; ``path`` is named in errors.

    Raises
    ------
    UploadError
        Naming every missing field, or the first malformed one.
    """
    if not isinstance(doc, dict):
        raise UploadError(f"{path}: not a YAML mapping")
    missing = [k for k in _REQUIRED if k not in doc]
    mount_doc = doc.get("mount")
    if isinstance(mount_doc, dict):
        missing += [f"mount.{k}" for k in _MOUNT_KEYS if k not in mount_doc]
    elif "mount" in doc:
        raise UploadError(f"{path}: 'mount' must be a mapping with {', '.join(_MOUNT_KEYS)}")
    if missing:
        raise UploadError(f"{path}: missing field(s) {', '.join(missing)}")
    model = str(doc.get("distortion_model", "plumb_bob"))
    if model not in ("plumb_bob", "rational_polynomial"):
        raise UploadError(f"{path}: distortion_model '{model}' not supported (plumb_bob)")
    k = _matrix(doc, "camera_matrix", 9, path)
    d = _matrix(doc, "distortion_coefficients", 5, path)
    if not isinstance(mount_doc, dict):  # listed as missing above; this keeps the check local
        raise UploadError(f"{path}: 'mount' must be a mapping with {', '.join(_MOUNT_KEYS)}")
    mount_values = {key: finite_number(mount_doc[key], f"mount.{key}", path, error=UploadError) for key in _MOUNT_KEYS}
    width, height = (doc[k] for k in ("image_width", "image_height"))
    for key, value in (("image_width", width), ("image_height", height)):
        if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= MAX_SIDE_PX:
            raise UploadError(f"{path}: '{key}' must be an integer in [1, {MAX_SIDE_PX}], got {value!r}")
    if width * height > MAX_IMAGE_PIXELS:
        raise UploadError(f"{path}: {width} x {height} frames exceed the {MAX_IMAGE_PIXELS / 1e6:g} megapixel limit")
    try:
        mount = MountPose(**mount_values)
        return CameraModel(
            width=width,
            height=height,
            fx=k[0],
            fy=k[4],
            cx=k[2],
            cy=k[5],
            distortion=(d[0], d[1], d[2], d[3], d[4]),
            mount=mount,
        )
    except (TypeError, ValueError, ConfigError) as exc:
        raise UploadError(f"{path}: {exc}") from None


def load_camera_yaml(path: str | Path) -> CameraModel:
    """Read ``camera.yaml`` (see the module docstring).

    Raises
    ------
    UploadError
        If the file is missing, not YAML, or lacks a field (all missing fields are named).
    """
    p = Path(path)
    if not p.exists():
        raise UploadError(f"{p}: camera file not found")
    return camera_from_dict(load_yaml(p, error=UploadError), p)


def camera_info_arrays(camera: CameraModel) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """ROS ``sensor_msgs/CameraInfo`` arrays: ``K (9,)``, ``D (5,)``, ``R (9,)``, ``P (12,)``, row-major.

    ``R`` is the identity (monocular, unrectified) and ``P = [K | 0]``.
    """
    k = camera.K.reshape(9)
    p = np.concatenate([camera.K, np.zeros((3, 1))], axis=1).reshape(12)
    return k, camera.D.copy(), np.eye(3).reshape(9), p


def camera_from_info(
    width: int, height: int, k: npt.ArrayLike, d: npt.ArrayLike, mount: MountPose, *, where: str = "CameraInfo"
) -> CameraModel:
    """Build a :class:`CameraModel` from ``CameraInfo`` fields (``K (9,)``, ``D`` with 0-8 values) and a mount.

    Raises
    ------
    UploadError
        If ``K`` is not 9 numbers or the intrinsics are invalid; ``where`` is named in the message.
    """
    kk = np.asarray(k, dtype=np.float64).reshape(-1)
    if kk.size != 9:
        raise UploadError(f"{where}: K must hold 9 numbers, got {kk.size}")
    dd = np.zeros(5)
    dv = np.asarray(d, dtype=np.float64).reshape(-1)[:5]
    dd[: dv.size] = dv
    try:
        return CameraModel(
            width=int(width),
            height=int(height),
            fx=float(kk[0]),
            fy=float(kk[4]),
            cx=float(kk[2]),
            cy=float(kk[5]),
            distortion=(float(dd[0]), float(dd[1]), float(dd[2]), float(dd[3]), float(dd[4])),
            mount=mount,
        )
    except ConfigError as exc:
        raise UploadError(f"{where}: {exc}") from None
