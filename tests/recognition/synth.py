"""Synthetic products for recognition tests: seeded textured packs on white margins, pasted into canvases."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from retailmap.catalog import Catalog, Department, Product
from retailmap.catalog_writer import save_catalog
from retailmap.recognition import RecognitionParams
from retailmap.recognition.templates import crop_to_product

PPM = 800.0  # pixels per metre of the test "camera"
SIZE_M = (0.10, 0.15)  # every test product: 80 x 120 px at PPM
PARAMS = RecognitionParams(descriptors_per_class=600, vocabulary_size=32)


def pack_image(seed: int, size=(150, 100)) -> np.ndarray:
    """A product face: coloured rectangles, circles, lines and text on a coloured base, on a white margin."""
    rng = np.random.default_rng(seed)
    h, w = size
    face = np.empty((h, w, 3), np.uint8)
    face[:] = rng.integers(40, 220, 3)
    for _ in range(14):
        c = tuple(int(v) for v in rng.integers(0, 255, 3))
        x, y = int(rng.integers(0, w)), int(rng.integers(0, h))
        kind = rng.integers(3)
        if kind == 0:
            cv2.rectangle(face, (x, y), (x + int(rng.integers(8, 30)), y + int(rng.integers(8, 30))), c, -1)
        elif kind == 1:
            cv2.circle(face, (x, y), int(rng.integers(4, 16)), c, -1)
        else:
            cv2.line(face, (x, y), (int(rng.integers(0, w)), int(rng.integers(0, h))), c, 3)
    cv2.putText(face, f"P{seed}", (5, h // 2), cv2.FONT_HERSHEY_SIMPLEX, 0.9, (255, 255, 255), 2)
    out = np.full((h + 40, w + 40, 3), 255, np.uint8)
    out[20 : 20 + h, 20 : 20 + w] = face
    return out


def write_catalog(root: Path, seeds=(1, 2, 3)) -> Catalog:
    """Write a planogram catalog with one template per seed; product ids ``p<seed>``."""
    (root / "templates").mkdir(parents=True, exist_ok=True)
    products = []
    for s in seeds:
        folder = root / "templates" / f"p{s}"
        folder.mkdir(exist_ok=True)
        cv2.imwrite(str(folder / "front.png"), pack_image(s))
        products.append(Product(f"p{s}", f"Product {s}", "Test", *SIZE_M, ("d",)))
    save_catalog(Catalog(root, (Department("d", "Dept", "#336699"),), tuple(products)), root)
    from retailmap.catalog import load_catalog

    return load_catalog(root)


def face_at_scale(seed: int) -> np.ndarray:
    """The product face resized to its frame size at PPM (80 x 120 px)."""
    crop, _ = crop_to_product(pack_image(seed), PARAMS.white_level)
    return cv2.resize(crop, (round(SIZE_M[0] * PPM), round(SIZE_M[1] * PPM)), interpolation=cv2.INTER_AREA)


def canvas(shape=(240, 320), seed: int = 0, noise: float = 8.0) -> np.ndarray:
    """A mid-grey canvas with seeded Gaussian noise."""
    rng = np.random.default_rng(seed)
    img = 128 + rng.normal(0, noise, (*shape, 3))
    return np.clip(img, 0, 255).astype(np.uint8)


def paste(img: np.ndarray, face: np.ndarray, centre: tuple[float, float]) -> np.ndarray:
    """Paste ``face`` with its centre at integer ``centre`` (x, y); returns a new image."""
    out = img.copy()
    h, w = face.shape[:2]
    x0, y0 = round(centre[0] - w / 2), round(centre[1] - h / 2)
    out[y0 : y0 + h, x0 : x0 + w] = face
    return out
