"""Ground truth of one side-camera frame: where each product on the filmed face lands in the image.

Used to score recognition on rendered frames (``benchmarks/bench_recognition_sim.py``,
``tests/recognition/test_sim_frames.py``). Boxes come from projecting the 4 corners of each placement's
front rectangle (:meth:`~retailmap.sim.records.Face.texture_quad`) with
:func:`~retailmap.camera.project_points`, the same geometry the renderer uses.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..camera import CameraModel, project_points
from ..geometry import Pose2D
from .records import Face, Store


@dataclass(frozen=True, slots=True)
class TrueBox:
    """A product's image box ``(x0, y0, x1, y1)`` pixels; ``full`` when all 4 corners are inside the image."""

    product_id: str
    x0: float
    y0: float
    x1: float
    y1: float
    full: bool

    def contains(self, x: float, y: float) -> bool:
        """Whether pixel ``(x, y)`` lies inside the box."""
        return self.x0 <= x < self.x1 and self.y0 <= y < self.y1


def face_poses(face: Face, offset_m: float, step_m: float) -> list[Pose2D]:
    """Robot poses every ``step_m`` along ``face``, ``offset_m`` out in the aisle, driving along it.

    The default side camera (facing the robot's right) then looks straight at the face: the face normal points
    into the unit, so the robot stands at ``point(a) - offset_m * normal`` with the face's heading.
    """
    along = np.arange(step_m / 2.0, face.length_m, step_m) if face.length_m > step_m else [face.length_m / 2.0]
    out = []
    for a in along:
        p = face.point(float(a)) - offset_m * face.normal
        out.append(Pose2D(float(p[0]), float(p[1]), face.heading))
    return out


def product_boxes(store: Store, camera: CameraModel, pose: Pose2D, face: Face) -> list[TrueBox]:
    """Image boxes of the products on ``face`` seen from ``pose`` that overlap the image (front of the camera)."""
    out = []
    for pl in store.face_placements(face.id):
        quad = face.texture_quad(pl.start_m, pl.end_m, pl.z_min_m, pl.z_max_m)
        px, vis = project_points(camera, pose, quad)
        if not np.isfinite(px).all():
            continue
        (x0, y0), (x1, y1) = px.min(axis=0), px.max(axis=0)
        if x1 <= 0 or y1 <= 0 or x0 >= camera.width or y0 >= camera.height:
            continue
        out.append(TrueBox(pl.product_id, float(x0), float(y0), float(x1), float(y1), bool(vis.all())))
    return out
