import dataclasses

import cv2
import pytest

from retailmap.catalog import load_catalog
from retailmap.recognition import RecognitionParams, build_library, rank_classes, recognize_frame
from retailmap.recognition.photo_preset import PHOTO_PRESET

CLASSES = (
    "Bravo-Apple-Juice",
    "Oatly-Oat-Milk",
    "Tropicana-Mandarin-Morning",
    "Arla-Standard-Milk",
    "Yoggi-Vanilla-Yoghurt",
)
# The benchmark's photo settings (benchmarks/bench_recognition.py), with a smaller K_w to stay quick.
PARAMS = RecognitionParams(**{**PHOTO_PRESET, "descriptors_per_class": 1500})


@pytest.fixture(scope="module")
def grocery_library(shared_data, tmp_path_factory):
    cat = load_catalog(shared_data / "products/grocery_store")
    few = dataclasses.replace(cat, products=tuple(p for p in cat.products if p.id in CLASSES))
    return build_library(few, PARAMS, cache_dir=tmp_path_factory.mktemp("cache"))


def test_most_real_photos_right(shared_data, grocery_library):
    """With 5 iconic templates, at least 8 of 10 real store photos (2 per class) get the right top-1 label."""
    right = 0
    for cls in CLASSES:
        for path in sorted((shared_data / "products/grocery_store/photos" / cls).glob("*.jpg"))[:2]:
            img = cv2.imread(str(path))
            ranked = rank_classes(recognize_frame(img, grocery_library, PARAMS), grocery_library, img, PARAMS)
            right += ranked[0] == cls
            assert sorted(ranked) == sorted(CLASSES)
    assert right >= 8
