"""Template resolution does not bias labels: templates of 200-2,000 px give the labels of one common size."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from retailmap.catalog import load_catalog
from retailmap.recognition import RecognitionParams, build_library, recognize
from retailmap.recognition.photo_preset import PHOTO_PRESET
from retailmap.recognition.scenes import shelf_scene

# Two brand families (Arla milks, Tropicana juices) where a resolution bias would pull labels to one variant.
IDS = (
    "Arla-Ecological-Medium-Fat-Milk",
    "Arla-Medium-Fat-Milk",
    "Arla-Standard-Milk",
    "Tropicana-Apple-Juice",
    "Tropicana-Golden-Grapefruit",
    "Tropicana-Mandarin-Morning",
)
PARAMS = RecognitionParams(**{**PHOTO_PRESET, "descriptors_per_class": 1500, "vocabulary_size": 64})


def _catalog(root, faces, heights):
    for (pid, img), h in zip(faces.items(), heights, strict=True):
        folder = root / "templates" / pid
        folder.mkdir(parents=True)
        f = h / img.shape[0]
        big = cv2.resize(img, (round(img.shape[1] * f), round(h)), interpolation=cv2.INTER_CUBIC)
        cv2.imwrite(str(folder / "front.png"), big)
    return load_catalog(root)


@pytest.fixture(scope="module")
def faces(shared_data):
    root = shared_data / "products/grocery_store/templates"
    return {pid: cv2.imread(str(next((root / pid).glob("*_Iconic.jpg")))) for pid in IDS}


def test_labels_independent_of_template_resolution(faces, tmp_path):
    """Templates from 200 to 2,000 px (the large ones on the Arla/Tropicana variants first) and the same
    templates all at 400 px give the same label for at least 95 % of matched detections on medium shelves."""
    mixed = _catalog(tmp_path / "mixed", faces, (2000, 200, 1200, 240, 2000, 600))
    same = _catalog(tmp_path / "same", faces, (400,) * len(IDS))
    lib_m = build_library(mixed, PARAMS, cache=False)
    lib_s = build_library(same, PARAMS, cache=False)
    agree = total = right = placed = 0
    for seed in (0, 1):
        scene = shelf_scene(faces, IDS, (), "medium", seed)
        a, b = recognize(scene.image, lib_m), recognize(scene.image, lib_s)
        for d in a:
            near = [e for e in b if np.hypot(*np.subtract(d.centre, e.centre)) < 0.3 * d.h]
            if near:
                total += 1
                agree += near[0].label == d.label
            on = [x for x in scene.boxes if x.full and x.contains(*d.centre)]
            placed += bool(on)
            right += any(x.product_id == d.label for x in on)
    assert total >= 10 and agree >= 0.95 * total
    assert right >= 0.8 * placed
