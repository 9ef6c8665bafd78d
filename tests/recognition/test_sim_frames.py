"""Recognition on frames rendered by the simulator, scored against the projected true product boxes."""

from __future__ import annotations

import pytest

from retailmap.catalog import load_catalog
from retailmap.recognition import RecognitionParams, build_library, recognize
from retailmap.recognition.scoring import Score, score_frame
from retailmap.sim import FrameRenderer, generate_store, preset, write_store
from retailmap.sim.frame_truth import face_poses, product_boxes
from retailmap.upload.camera import CameraModel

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
