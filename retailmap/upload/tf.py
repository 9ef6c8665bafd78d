"""Static tf: quaternions and a small transform tree resolved from ``/tf_static`` messages.

Quaternions are ROS order ``(x, y, z, w)``. A transform ``parent -> child`` holds the child frame's rotation
``R`` and origin ``t`` in the parent frame, so ``p_parent = R p_child + t``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt

from ..geometry import Pose2D

FloatArray = npt.NDArray[np.float64]


def quaternion_from_matrix(rot: npt.ArrayLike) -> FloatArray:
    """Return the unit quaternion ``(x, y, z, w)`` of a rotation matrix ``(3, 3)`` (Shepperd's method, ``w >= 0``)."""
    r = np.asarray(rot, dtype=np.float64)
    tr = float(np.trace(r))
    if tr > 0:
        s = 2.0 * math.sqrt(tr + 1.0)
        q = [(r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s, 0.25 * s]
    else:
        i = int(np.argmax(np.diag(r)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(max(1.0 + r[i, i] - r[j, j] - r[k, k], 1e-300))
        q = [0.0, 0.0, 0.0, (r[k, j] - r[j, k]) / s]
        q[i] = 0.25 * s
        q[j] = (r[j, i] + r[i, j]) / s
        q[k] = (r[k, i] + r[i, k]) / s
    out = np.asarray(q, dtype=np.float64)
    out /= np.linalg.norm(out)
    return -out if out[3] < 0 else out


def matrix_from_quaternion(q: npt.ArrayLike) -> FloatArray:
    """Rotation matrix ``(3, 3)`` of a quaternion ``(x, y, z, w)`` (normalized first)."""
    x, y, z, w = np.asarray(q, dtype=np.float64) / np.linalg.norm(np.asarray(q, dtype=np.float64))
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


class TfTree:
    """Static transforms by child frame; :meth:`lookup` chains them up to an ancestor."""

    def __init__(self) -> None:
        self._up: dict[str, tuple[str, FloatArray, FloatArray]] = {}

    def add(self, transform: Any) -> None:
        """Add a ``geometry_msgs/TransformStamped`` (any object with the same fields); later ones win."""
        tr = transform.transform
        q = tr.rotation
        rot = matrix_from_quaternion([q.x, q.y, q.z, q.w])
        t = np.array([tr.translation.x, tr.translation.y, tr.translation.z], dtype=np.float64)
        self._up[str(transform.child_frame_id).lstrip("/")] = (str(transform.header.frame_id).lstrip("/"), rot, t)

    def frames(self) -> list[str]:
        """All frame names, sorted."""
        names = set(self._up) | {p for p, _, _ in self._up.values()}
        return sorted(names)

    def lookup(self, child: str, parent: str) -> tuple[FloatArray, FloatArray] | None:
        """Rotation ``(3, 3)`` and origin ``(3,)`` of ``child`` in ``parent``, or None if not linked."""
        child, parent = child.lstrip("/"), parent.lstrip("/")
        rot, t = np.eye(3), np.zeros(3)
        frame, seen = child, set()
        while frame != parent:
            if frame not in self._up or frame in seen:
                return None
            seen.add(frame)
            up, r_up, t_up = self._up[frame]
            rot, t = r_up @ rot, r_up @ t + t_up
            frame = up
        return rot, t

    def planar(self, child: str, parent: str) -> Pose2D | None:
        """``child``'s planar pose in ``parent`` (x, y and the yaw of its x axis), or None if not linked."""
        if child.lstrip("/") == parent.lstrip("/"):
            return Pose2D(0.0, 0.0, 0.0)
        found = self.lookup(child, parent)
        if found is None:
            return None
        rot, t = found
        return Pose2D(float(t[0]), float(t[1]), math.atan2(float(rot[1, 0]), float(rot[0, 0])))
