"""Ground-truth boxes of rendered frames: poses face the shelf and boxes match what the camera sees."""

from __future__ import annotations

import numpy as np

from retailmap.camera import CameraModel, project_points
from retailmap.sim import generate_store, preset
from retailmap.sim.frame_truth import face_poses, product_boxes


def test_pose_looks_at_the_face_from_the_offset():
    """The face point opposite each pose projects to the image centre column, 0.61 m from the camera."""
    store = generate_store(preset("model"), 0)
    camera = CameraModel()
    face = next(f for f in store.faces if store.face_placements(f.id))
    poses = face_poses(face, 0.61, 0.3)
    assert len(poses) == int(np.ceil((face.length_m - 0.15) / 0.3))
    for pose in poses:
        foot = np.array([pose.x, pose.y]) + 0.61 * face.normal
        px, vis = project_points(camera, pose, [[*foot, camera.mount.z]])
        assert vis[0]
        assert abs(px[0, 0] - camera.cx) < 1e-6 and abs(px[0, 1] - camera.cy) < 1e-6
        d, v = face.direction, foot - face.face_start
        assert abs(d[0] * v[1] - d[1] * v[0]) < 1e-9  # on the face line


def test_boxes_are_products_of_the_face_with_full_flag_matching_the_image():
    """Every box belongs to the face, overlaps the image, and is ``full`` exactly when inside the image."""
    store = generate_store(preset("model"), 0)
    camera = CameraModel()
    face = next(f for f in store.faces if store.face_placements(f.id))
    pose = face_poses(face, 0.61, 0.3)[2]
    boxes = product_boxes(store, camera, pose, face)
    ids = {p.product_id for p in store.face_placements(face.id)}
    assert boxes and all(b.product_id in ids for b in boxes)
    for b in boxes:
        inside = b.x0 >= 0 and b.y0 >= 0 and b.x1 <= camera.width and b.y1 <= camera.height
        assert b.full == inside
        assert b.x1 > 0 and b.x0 < camera.width
    assert sum(b.full for b in boxes) >= 3
