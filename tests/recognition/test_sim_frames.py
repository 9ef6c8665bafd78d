"""Recognition on frames rendered by the simulator, scored against the projected true product boxes."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from retailmap.camera import CameraModel
from retailmap.catalog import load_catalog
from retailmap.recognition import RecognitionParams, build_library, recognize
from retailmap.recognition.scoring import Score, score_frame
from retailmap.sim import FrameRenderer, generate_store, preset, write_store
from retailmap.sim.frame_truth import face_poses, product_boxes

OFFSET_M = 0.61


@pytest.fixture(scope="module")
def sim_setup(tmp_path_factory):
    store = generate_store(preset("model"), 0)
    paths = write_store(store, tmp_path_factory.mktemp("sim_store"))
    camera = CameraModel()
    params = RecognitionParams()
    library = build_library(load_catalog(paths.catalog), params, pixels_per_metre=camera.fx / OFFSET_M, cache=False)
    return store, camera, params, library


def test_most_fully_visible_products_are_found_with_the_right_label(sim_setup):
    """On 3 rendered frames (3 faces, robot 0.61 m out, motion blur) recall > 0.8 and precision > 0.85.

    Measured on the whole model store (benchmarks/RESULTS.md): both ~0.97.
    """
    store, camera, params, library = sim_setup
    renderer = FrameRenderer(store, camera)
    faces = [f for f in store.faces if store.face_placements(f.id)]
    total = Score()
    for i, face in enumerate(faces[:: max(1, len(faces) // 3)][:3]):
        poses = face_poses(face, OFFSET_M, 0.3)
        pose = poses[len(poses) // 2]
        truth = product_boxes(store, camera, pose, face)
        frame = renderer.render(pose, rng=i, speed_mps=0.5)
        total = total + score_frame(recognize(frame, library, params), truth)
    assert total.tp + total.fn >= 12, "too few fully visible products to judge"
    assert total.recall > 0.8
    assert total.precision > 0.85
    assert total.accuracy > 0.85


def test_labels_do_not_depend_on_the_sub_mesh_position_of_the_shelf(sim_setup):
    """Shifting 2 rendered frames down by 0-4 px keeps >= 95 % of their products found with the right label.

    Two model-store frames with sibling variants (the benchmark's views 0 and 12): with the paper's equal frame
    and template steps (5 / 5) the 3 and 4 px shifts lose 5 of 22 products to a sibling whose template mesh
    lines up better; with coprime steps every shift keeps all 22 (benchmarks/RESULTS.md).
    """
    store, camera, params, library = sim_setup
    renderer = FrameRenderer(store, camera)
    views = [(f, pose) for f in store.faces if store.face_placements(f.id) for pose in face_poses(f, OFFSET_M, 0.3)]
    frames = [
        (renderer.render(pose, rng=j, speed_mps=0.5), product_boxes(store, camera, pose, face))
        for j, (face, pose) in enumerate((views[0], views[12]))
    ]
    for dy in range(5):
        total = Score()
        for frame, truth in frames:
            shifted = np.concatenate([np.repeat(frame[:1], dy, axis=0), frame[: len(frame) - dy]])
            moved = [dataclasses.replace(b, y0=b.y0 + dy, y1=b.y1 + dy) for b in truth]
            total = total + score_frame(recognize(shifted, library, params), moved)
        assert total.tp + total.fn >= 20, "too few fully visible products to judge"
        assert total.recall >= 0.95, f"shift {dy} px"
        assert total.accuracy >= 0.95, f"shift {dy} px"
