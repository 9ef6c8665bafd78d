"""Seeded synthetic shelf photos: real product images composited on shelves, with their true boxes.

Test and benchmark data for photos of unknown scale: product images (e.g. the Grocery Store iconic images)
are cropped to the product, resized to a height drawn from the scene kind's band and stood side by side in
several facings on shelf boards with price strips, beside products that are not in the catalog. The whole
photo then gets a slight perspective, uneven lighting, blur, sensor noise and JPEG compression. Every random
step draws from one ``numpy.random.Generator`` seeded by the caller, so a seed gives the same scene.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import cv2
import numpy as np
from numpy.typing import NDArray

from ..config import check
from .templates import crop_to_product

SceneKind = Literal["wide", "medium", "close"]

_BANDS: dict[str, tuple[tuple[float, float], tuple[int, int]]] = {
    # kind: (product height band in px, (min, max) number of shelf rows)
    "wide": ((60.0, 110.0), (3, 3)),
    "medium": ((120.0, 240.0), (1, 2)),
    "close": ((390.0, 470.0), (1, 1)),
}


@dataclass(frozen=True, slots=True)
class SceneBox:
    """A product in a scene: pixel box ``(x, y, w, h)``, its id, whether it is in the catalog and fully in view."""

    x: float
    y: float
    w: float
    h: float
    product_id: str
    in_catalog: bool
    full: bool

    def contains(self, x: float, y: float) -> bool:
        """Whether pixel ``(x, y)`` lies in the box."""
        return self.x <= x <= self.x + self.w and self.y <= y <= self.y + self.h


@dataclass(frozen=True, slots=True)
class Scene:
    """A synthetic shelf photo (BGR uint8) and its true product boxes."""

    image: NDArray[np.uint8]
    boxes: tuple[SceneBox, ...]
    kind: str
    seed: int


def _shelf_background(rng: np.random.Generator, size: tuple[int, int]) -> NDArray[np.uint8]:
    h, w = size
    base = rng.integers(150, 215, 3).astype(np.float32)
    img = np.empty((h, w, 3), np.float32)
    img[:] = base
    img += rng.normal(0, 6, (h, w, 1)).astype(np.float32)  # grain of the back panel
    smooth = cv2.GaussianBlur(img, (0, 0), 1.5)
    return np.asarray(np.clip(smooth, 0, 255), np.uint8)


def _price_strip(img: NDArray[np.uint8], y0: int, height: int, rng: np.random.Generator) -> None:
    """Draw a shelf edge with white price labels (text and barcode-like bars) at rows ``y0:y0+height``."""
    h, w = img.shape[:2]
    y1 = min(h, y0 + height)
    if y1 <= y0:
        return
    img[y0:y1] = rng.integers(60, 120, 3).astype(np.uint8)
    x = int(rng.integers(0, max(1, height)))
    lab_w = max(12, int(height * 2.2))
    while x < w:
        lx1 = min(w, x + lab_w)
        ly0, ly1 = y0 + max(1, height // 8), y1 - max(1, height // 8)
        if ly1 > ly0:
            img[ly0:ly1, x:lx1] = 245
            fs = max(0.25, height / 60.0)
            cv2.putText(
                img,
                f"{rng.integers(5, 99)}.{rng.integers(0, 99):02d}",
                (x + 2, ly0 + (ly1 - ly0) * 2 // 3),
                cv2.FONT_HERSHEY_SIMPLEX,
                fs,
                (20, 20, 20),
                max(1, round(fs * 1.5)),
                cv2.LINE_AA,
            )
            for bx in range(x + lab_w * 2 // 3, lx1 - 2, 3):
                if rng.random() < 0.6:
                    img[ly0 + 2 : ly1 - 2, bx : bx + 1] = 10
        x += lab_w + int(rng.integers(lab_w, 4 * lab_w))


def _dress(crop: NDArray[np.uint8], size: tuple[int, int], rng: np.random.Generator) -> NDArray[np.uint8]:
    """Return one facing: the crop resized to ``size``, tilted, with print colour, gamma and a highlight varied.

    The tilt is up to 3 degrees and the highlight a soft specular stripe: a real package never matches its
    catalog image exactly.
    """
    w, h = size
    face = cv2.resize(crop, (w, h), interpolation=cv2.INTER_AREA if h < crop.shape[0] else cv2.INTER_CUBIC)
    m = cv2.getRotationMatrix2D((w / 2, h / 2), float(rng.uniform(-3, 3)), 1.0)
    face = cv2.warpAffine(face, m, (w, h), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    f = face.astype(np.float32) / 255.0
    f = f ** rng.uniform(0.8, 1.25) * rng.uniform(0.9, 1.1, 3).astype(np.float32)
    xs = np.arange(w, dtype=np.float32)[None, :]
    ys = np.arange(h, dtype=np.float32)[:, None]
    cx, slope = rng.uniform(0, w), rng.uniform(-0.5, 0.5)
    stripe = np.exp(-(((xs - cx - slope * ys) / max(2.0, 0.08 * w)) ** 2)) * rng.uniform(0.0, 0.35)
    f = f + stripe[:, :, None]
    return np.asarray(np.clip(f * 255.0, 0, 255), np.uint8)


def _paste(canvas: NDArray[np.uint8], face: NDArray[np.uint8], x: int, y: int) -> None:
    h, w = canvas.shape[:2]
    fh, fw = face.shape[:2]
    x0, y0, x1, y1 = max(0, x), max(0, y), min(w, x + fw), min(h, y + fh)
    if x1 > x0 and y1 > y0:
        canvas[y0:y1, x0:x1] = face[y0 - y : y1 - y, x0 - x : x1 - x]


def _photo_effects(img: NDArray[np.uint8], rng: np.random.Generator) -> tuple[NDArray[np.uint8], NDArray[np.float64]]:
    """Perspective, lighting, blur, noise and JPEG; returns the image and the 3 x 3 homography applied."""
    h, w = img.shape[:2]
    src = np.array([[0, 0], [w, 0], [w, h], [0, h]], np.float32)
    jitter = rng.uniform(-0.03, 0.03, (4, 2)) * np.array([w, h])
    hom = np.asarray(cv2.getPerspectiveTransform(src, (src + jitter).astype(np.float32)), np.float64)
    out = cv2.warpPerspective(img, hom, (w, h), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    f = out.astype(np.float32)
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    gx, gy = rng.uniform(-0.25, 0.25, 2)
    gain = rng.uniform(0.75, 1.15) * (1 + gx * (xx / w - 0.5) + gy * (yy / h - 0.5))
    vign = 1 - rng.uniform(0.0, 0.3) * (((xx / w - 0.5) ** 2 + (yy / h - 0.5) ** 2) * 2)
    f *= (gain * vign)[:, :, None]
    f *= rng.uniform(0.92, 1.08, 3).astype(np.float32)  # white balance
    sigma = float(rng.uniform(0.4, 1.3))
    blurred = np.asarray(cv2.GaussianBlur(f, (0, 0), sigma), np.float32)
    blurred += rng.normal(0, rng.uniform(2, 6), blurred.shape).astype(np.float32)
    photo: NDArray[np.uint8] = np.asarray(np.clip(blurred, 0, 255), np.uint8)
    ok, enc = cv2.imencode(".jpg", photo, [cv2.IMWRITE_JPEG_QUALITY, int(rng.integers(60, 92))])
    if ok:
        photo = np.asarray(cv2.imdecode(enc, cv2.IMREAD_COLOR), np.uint8)
    return photo, hom


def _warp_box(b: SceneBox, hom: NDArray[np.float64], size: tuple[int, int]) -> SceneBox:
    pts = np.array([[[b.x, b.y], [b.x + b.w, b.y], [b.x + b.w, b.y + b.h], [b.x, b.y + b.h]]], np.float32)
    q = cv2.perspectiveTransform(pts, hom)[0]
    x0, y0 = q.min(axis=0)
    x1, y1 = q.max(axis=0)
    h, w = size
    full = b.full and x0 >= 0 and y0 >= 0 and x1 <= w and y1 <= h
    return SceneBox(float(x0), float(y0), float(x1 - x0), float(y1 - y0), b.product_id, b.in_catalog, full)


def shelf_scene(
    faces: dict[str, NDArray[np.uint8]],
    catalog_ids: Sequence[str],
    other_ids: Sequence[str],
    kind: SceneKind,
    seed: int,
    *,
    size: tuple[int, int] = (480, 640),
    other_share: float = 0.25,
    white_level: int = 235,
) -> Scene:
    """Compose one shelf photo.

    Parameters
    ----------
    faces
        Product image per id (BGR; a white margin around the product is cropped away).
    catalog_ids, other_ids
        Products in the catalog and products that are not (drawn with probability ``other_share``).
    kind
        ``wide`` (3-4 shelf rows of 60-110 px products, 30-40 boxes at 640 x 480), ``medium`` (120-240 px) or
        ``close`` (one row of 390-470 px products, 1-5 boxes).
    seed
        Seed of every random choice.
    size
        ``(rows, cols)`` of the photo.

    Returns
    -------
    Scene
        The image and every product box after the photo's perspective (``full`` False when cut by the border).
    """
    check(kind in _BANDS, f"unknown scene kind {kind!r}")
    check(len(catalog_ids) > 0, "catalog_ids must not be empty")
    rng = np.random.default_rng(seed)
    crops = {pid: crop_to_product(img, white_level)[0] for pid, img in faces.items()}
    (lo, hi), (r_lo, r_hi) = _BANDS[kind]
    h, w = size
    img = _shelf_background(rng, size)
    n_rows = int(rng.integers(r_lo, r_hi + 1))
    prod_h = float(rng.uniform(lo, hi))  # one shelf's products share a scale band
    strip = max(6, int(0.12 * prod_h))
    gap_top = max(4, int(0.08 * prod_h))
    row_h = prod_h + strip + gap_top
    y = (h - n_rows * row_h) / 2 + rng.uniform(-0.3, 0.3) * max(0.0, h - n_rows * row_h) / 2
    boxes: list[SceneBox] = []
    for _ in range(n_rows):
        base = y + gap_top + prod_h  # shelf board top
        x = float(rng.uniform(-0.3, 0.1) * prod_h)
        while x < w:
            pool = other_ids if (other_ids and rng.random() < other_share) else catalog_ids
            pid = str(pool[int(rng.integers(len(pool)))])
            crop = crops[pid]
            for _ in range(int(rng.integers(1, 4))):  # facings
                ph = prod_h * rng.uniform(0.9, 1.0)
                pw = ph * crop.shape[1] / crop.shape[0] * rng.uniform(0.8, 1.0)  # turned a little
                face = _dress(crop, (max(1, round(pw)), max(1, round(ph))), rng)
                fx, fy = round(x), round(base - face.shape[0])
                _paste(img, np.asarray(face, np.uint8), fx, fy)
                inside = fx >= 0 and fy >= 0 and fx + face.shape[1] <= w and fy + face.shape[0] <= h
                boxes.append(SceneBox(fx, fy, face.shape[1], face.shape[0], pid, pid not in other_ids, inside))
                x += face.shape[1] + rng.uniform(0.01, 0.08) * prod_h
                if x >= w:
                    break
            x += rng.uniform(0.0, 0.25) * prod_h  # an occasional gap between products
        _price_strip(img, int(base), strip, rng)
        y += row_h
    out, hom = _photo_effects(img, rng)
    warped = tuple(_warp_box(b, hom, size) for b in boxes)
    return Scene(out, warped, kind, seed)


@dataclass(frozen=True, slots=True)
class ProductSplit:
    """Which products a shelf-scene evaluation uses where.

    Attributes
    ----------
    catalog
        Products in the catalog (tuning and held-out ones).
    tuning_catalog, tuning_others
        Products of the tuning scenes: in the catalog / not in it.
    held_catalog, held_others
        Products of the held-out scenes (never used for tuning): in the catalog / not in it.
    """

    catalog: tuple[str, ...]
    tuning_catalog: tuple[str, ...]
    tuning_others: tuple[str, ...]
    held_catalog: tuple[str, ...]
    held_others: tuple[str, ...]


def split_products(ids: Sequence[str]) -> ProductSplit:
    """Split product ids (sorted first) into tuning and held-out halves, a quarter of each outside the catalog.

    Alternate products go to the tuning and the held-out half, so brand families are spread over both; in each
    half every 4th product is left out of the catalog.
    """
    names = sorted(ids)
    tuning, held = names[0::2], names[1::2]
    t_out, h_out = tuple(tuning[3::4]), tuple(held[3::4])
    t_in = tuple(p for p in tuning if p not in t_out)
    h_in = tuple(p for p in held if p not in h_out)
    return ProductSplit(tuple(sorted(t_in + h_in)), t_in, t_out, h_in, h_out)
