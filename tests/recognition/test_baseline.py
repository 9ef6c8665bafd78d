import cv2
import numpy as np

from retailmap.recognition.baseline import build_baseline, rank_baseline, recognize_baseline

from .synth import canvas, face_at_scale, paste


def test_baseline_finds_pasted_product_at_other_scale(synth_catalog):
    """Sparse SIFT + RANSAC finds a product pasted at 1.5x its template size, box around the paste."""
    templates = build_baseline(synth_catalog)
    face = cv2.resize(face_at_scale(2), None, fx=1.5, fy=1.5)
    img = paste(canvas(shape=(300, 400)), face, (200, 150))
    found = recognize_baseline(img, templates)
    assert found and found[0].label == "p2"
    assert np.hypot(found[0].centre[0] - 200, found[0].centre[1] - 150) < 6
    assert abs(found[0].h - face.shape[0]) < 10
    assert rank_baseline(img, templates)[0] == "p2"
