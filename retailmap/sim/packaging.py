"""Generated packaging art: the front faces of made-up products, drawn with OpenCV.

A :class:`BrandDesign` fixes what a brand's packs share (background colours and gradient, a pattern, a colour
field, a logo, the brand name's font and colour); a :class:`PackagingDesign` adds what one variant changes (its
name in a colour band and a small icon). Variants of a brand therefore look alike, as real product families do:
that is the hard case for recognition, and nothing here is tuned to make recognition easy.

Designs are drawn from a generator, so a seed fixes every design; :func:`render_packaging` is deterministic and
draws at any resolution, in proportions given by the product's physical size.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np
import numpy.typing as npt

BGR = tuple[int, int, int]
Image = npt.NDArray[np.uint8]

FONTS = (
    cv2.FONT_HERSHEY_SIMPLEX,
    cv2.FONT_HERSHEY_DUPLEX,
    cv2.FONT_HERSHEY_COMPLEX,
    cv2.FONT_HERSHEY_TRIPLEX,
    cv2.FONT_HERSHEY_SCRIPT_SIMPLEX,
    cv2.FONT_HERSHEY_SCRIPT_COMPLEX,
    cv2.FONT_HERSHEY_PLAIN,
)
SHAPES = ("circle", "ring", "star", "triangle", "diamond", "hexagon", "square", "crescent", "leaf", "burst")
PATTERNS = ("none", "stripes", "dots", "checks", "waves", "diagonal", "rings")
GRADIENTS = ("flat", "vertical", "horizontal", "diagonal", "radial")
FIELDS = ("banner", "ellipse", "panel", "sidebar", "wedge")


@dataclass(frozen=True, slots=True)
class BrandDesign:
    """What every pack of a brand shares. Positions and sizes are fractions of the pack's width/height."""

    name: str
    tagline: str
    font: int
    italic: bool
    weight: float
    text_colour: BGR
    outline_colour: BGR | None
    bg_a: BGR
    bg_b: BGR
    gradient: str
    pattern: str
    pattern_colour: BGR
    pattern_period: float
    pattern_alpha: float
    field: str
    field_colour: BGR
    field_y: float
    logo: str
    logo_colour: BGR
    logo_xy: tuple[float, float]
    logo_size: float
    name_y: float


@dataclass(frozen=True, slots=True)
class PackagingDesign:
    """One product's pack: its brand's design plus the variant's name, colour band and icon."""

    brand: BrandDesign
    variant: str
    band_colour: BGR
    band_y: float
    icon: str
    icon_colour: BGR


def _colour(
    rng: np.random.Generator, sat: tuple[float, float] = (0.4, 1.0), val: tuple[float, float] = (0.3, 1.0)
) -> BGR:
    hsv = np.array([[[rng.uniform(0, 180), rng.uniform(*sat) * 255, rng.uniform(*val) * 255]]], dtype=np.float32)
    b, g, r = cv2.cvtColor(hsv.astype(np.uint8), cv2.COLOR_HSV2BGR)[0, 0]
    return int(b), int(g), int(r)


def _luma(c: BGR) -> float:
    return 0.114 * c[0] + 0.587 * c[1] + 0.299 * c[2]


def _contrast(c: BGR, rng: np.random.Generator) -> BGR:
    """Pick a text colour that reads on ``c``: dark on light grounds, light on dark ones."""
    if _luma(c) > 128:
        return _colour(rng, (0.3, 1.0), (0.0, 0.35))
    return _colour(rng, (0.0, 0.3), (0.85, 1.0))


def brand_design(rng: np.random.Generator, name: str, tagline: str) -> BrandDesign:
    """Draw a brand's shared design from ``rng``."""
    bg_a = _colour(rng)
    bg_b = _colour(rng) if rng.random() < 0.5 else (int(bg_a[0] * 0.6), int(bg_a[1] * 0.6), int(bg_a[2] * 0.6))
    outline = _colour(rng) if rng.random() < 0.4 else None
    text = _contrast(bg_a, rng)
    if outline is not None and abs(_luma(outline) - _luma(text)) < 80:  # a faint outline only blurs the name
        outline = None
    return BrandDesign(
        name=name,
        tagline=tagline,
        font=int(rng.choice(FONTS)),
        italic=bool(rng.random() < 0.3),
        weight=float(rng.uniform(0.04, 0.11)),
        text_colour=text,
        outline_colour=outline,
        bg_a=bg_a,
        bg_b=bg_b,
        gradient=str(rng.choice(GRADIENTS)),
        pattern=str(rng.choice(PATTERNS)),
        pattern_colour=_colour(rng),
        pattern_period=float(rng.uniform(0.06, 0.2)),
        pattern_alpha=float(rng.uniform(0.15, 0.5)),
        field=str(rng.choice(FIELDS)),
        field_colour=_colour(rng),
        field_y=float(rng.uniform(0.35, 0.65)),
        logo=str(rng.choice(SHAPES)),
        logo_colour=_colour(rng),
        logo_xy=(float(rng.uniform(0.2, 0.8)), float(rng.uniform(0.4, 0.75))),
        logo_size=float(rng.uniform(0.15, 0.3)),
        name_y=float(rng.uniform(0.12, 0.3)),
    )


def variant_design(rng: np.random.Generator, brand: BrandDesign, variant: str) -> PackagingDesign:
    """One variant of ``brand``: same design, its own name, band colour and icon."""
    return PackagingDesign(
        brand=brand,
        variant=variant,
        band_colour=_colour(rng),
        band_y=float(rng.uniform(0.72, 0.86)),
        icon=str(rng.choice(SHAPES)),
        icon_colour=_colour(rng),
    )


def _shape_points(shape: str, cx: float, cy: float, r: float) -> npt.NDArray[np.int32]:
    if shape == "star" or shape == "burst":
        n = 5 if shape == "star" else 12
        inner = 0.45 if shape == "star" else 0.75
        t = np.arange(2 * n) * math.pi / n - math.pi / 2
        rad = np.where(np.arange(2 * n) % 2 == 0, r, r * inner)
    else:
        n = {"triangle": 3, "diamond": 4, "square": 4, "hexagon": 6}.get(shape, 24)
        t = np.arange(n) * 2 * math.pi / n + (math.pi / 4 if shape == "square" else -math.pi / 2)
        rad = np.full(n, r)
    pts = np.stack([cx + rad * np.cos(t), cy + rad * np.sin(t)], axis=1)
    return np.asarray(np.round(pts * 16), dtype=np.int32)  # 4 fractional bits for smooth AA edges


def draw_shape(img: Image, shape: str, cx: float, cy: float, r: float, colour: BGR, edge: BGR) -> None:
    """Draw a filled logo/icon ``shape`` of radius ``r`` pixels centred at ``(cx, cy)``, with an edge."""
    if r < 1:
        return
    line = max(1, round(r / 8))
    if shape in ("ring", "crescent", "leaf"):
        c = (round(cx * 16), round(cy * 16))
        if shape == "leaf":
            cv2.ellipse(img, c, (round(r * 16), round(r * 7)), 35, 0, 360, colour, -1, cv2.LINE_AA, 4)
            cv2.ellipse(img, c, (round(r * 16), round(r * 7)), 35, 0, 360, edge, line, cv2.LINE_AA, 4)
            return
        cv2.circle(img, c, round(r * 16), colour, -1, cv2.LINE_AA, 4)
        cv2.circle(img, c, round(r * 16), edge, line, cv2.LINE_AA, 4)
        hole = (round((cx + (0.35 * r if shape == "crescent" else 0)) * 16), c[1])
        cv2.circle(img, hole, round(r * (0.6 if shape == "ring" else 0.8) * 16), edge, -1, cv2.LINE_AA, 4)
        return
    pts = _shape_points(shape, cx, cy, r)
    cv2.fillPoly(img, [pts], colour, cv2.LINE_AA, 4)
    cv2.polylines(img, [pts], True, edge, line, cv2.LINE_AA, 4)


def _background(d: BrandDesign, h: int, w: int) -> Image:
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    if d.gradient == "vertical":
        t = yy / max(h - 1, 1)
    elif d.gradient == "horizontal":
        t = xx / max(w - 1, 1)
    elif d.gradient == "diagonal":
        t = (xx / max(w - 1, 1) + yy / max(h - 1, 1)) / 2
    elif d.gradient == "radial":
        t = np.clip(np.hypot(xx - w / 2, yy - h / 2) / (0.6 * math.hypot(w, h)), 0, 1)
    else:
        t = np.zeros((h, w), np.float32)
    a, b = np.array(d.bg_a, np.float32), np.array(d.bg_b, np.float32)
    img = a * (1 - t[..., None]) + b * t[..., None]
    period = max(d.pattern_period * min(w, h) * 2, 4.0)
    phase = 2 * math.pi / period
    if d.pattern == "stripes":
        m = (np.sin(yy * phase) > 0.3).astype(np.float32)
    elif d.pattern == "diagonal":
        m = (np.sin((xx + yy) * phase) > 0.3).astype(np.float32)
    elif d.pattern == "waves":
        m = (np.sin(yy * phase + 2 * np.sin(xx * phase / 2)) > 0.5).astype(np.float32)
    elif d.pattern == "checks":
        m = (((xx // (period / 2)) + (yy // (period / 2))) % 2).astype(np.float32)
    elif d.pattern == "dots":
        m = (np.hypot((xx % period) - period / 2, (yy % period) - period / 2) < period / 4).astype(np.float32)
    elif d.pattern == "rings":
        m = (np.sin(np.hypot(xx - w * 0.8, yy - h * 0.2) * phase) > 0.4).astype(np.float32)
    else:
        m = np.zeros((h, w), np.float32)
    pc = np.array(d.pattern_colour, np.float32)
    img = img * (1 - d.pattern_alpha * m[..., None]) + pc * (d.pattern_alpha * m[..., None])
    return np.asarray(np.clip(np.round(img), 0, 255), dtype=np.uint8)


def _field(img: Image, d: BrandDesign) -> None:
    h, w = img.shape[:2]
    c, y = d.field_colour, d.field_y * h
    if d.field == "banner":
        cv2.rectangle(img, (0, round(y - 0.12 * h)), (w, round(y + 0.12 * h)), c, -1, cv2.LINE_AA)
    elif d.field == "ellipse":
        cv2.ellipse(img, (w // 2, round(y)), (round(0.45 * w), round(0.2 * h)), 0, 0, 360, c, -1, cv2.LINE_AA)
    elif d.field == "panel":
        cv2.rectangle(img, (round(0.08 * w), round(y)), (round(0.92 * w), round(0.92 * h)), c, -1, cv2.LINE_AA)
    elif d.field == "sidebar":
        cv2.rectangle(img, (0, 0), (round(0.18 * w), h), c, -1, cv2.LINE_AA)
    else:
        pts = np.array([[0, round(y)], [w, round(y - 0.25 * h)], [w, round(y + 0.05 * h)], [0, round(y + 0.3 * h)]])
        cv2.fillPoly(img, [pts.astype(np.int32)], c, cv2.LINE_AA)


def put_text_fit(
    img: Image, text: str, cx: float, cy: float, max_w: float, max_h: float, font: int, colour: BGR,
    weight: float = 0.08, outline: BGR | None = None,
) -> None:  # fmt: skip
    """Draw ``text`` centred at ``(cx, cy)``, scaled to fit a ``max_w`` x ``max_h`` pixel box."""
    if max_w < 4 or max_h < 4 or not text:
        return
    (tw, th), base = cv2.getTextSize(text, font, 1.0, 1)
    scale = min(max_w / max(tw, 1), max_h / max(th + base, 1))
    thick = max(1, round(weight * th * scale))
    (tw, th), base = cv2.getTextSize(text, font, scale, thick)
    org = (round(cx - tw / 2), round(cy + th / 2))
    if outline is not None:
        cv2.putText(img, text, org, font, scale, outline, thick + 2, cv2.LINE_AA)
    cv2.putText(img, text, org, font, scale, colour, thick, cv2.LINE_AA)


def render_packaging(design: PackagingDesign, width_m: float, height_m: float, px_per_m: float) -> Image:
    """Draw the front face of a pack.

    Parameters
    ----------
    design
        The pack's design.
    width_m, height_m
        Physical size of the front face; sets the image's proportions.
    px_per_m
        Resolution.

    Returns
    -------
    numpy.ndarray
        ``(H, W, 3) uint8`` BGR image, ``W = round(width_m * px_per_m)``, ``H = round(height_m * px_per_m)``
        (at least 8 pixels each). Column 0 is the pack's left edge as a shopper facing it sees it.
    """
    w = max(8, round(width_m * px_per_m))
    h = max(8, round(height_m * px_per_m))
    d = design.brand
    img = _background(d, h, w)
    _field(img, d)
    s = min(w, h)
    edge = d.text_colour
    draw_shape(img, d.logo, d.logo_xy[0] * w, d.logo_xy[1] * h, d.logo_size * s, d.logo_colour, edge)
    font = d.font | (cv2.FONT_ITALIC if d.italic else 0)
    tall = h > 1.8 * w
    if tall:  # narrow packs (bottles, tubes) carry the brand name vertically
        layer = np.zeros((w, h, 3), np.uint8)
        mask = np.zeros((w, h, 3), np.uint8)
        for target, col, out in ((layer, d.text_colour, d.outline_colour), (mask, (255, 255, 255), None)):
            put_text_fit(target, d.name, h * 0.62, w * 0.5, h * 0.5, w * 0.8, font, col, d.weight, out)
        if d.outline_colour is not None:
            put_text_fit(mask, d.name, h * 0.62, w * 0.5, h * 0.5, w * 0.8, font, (255, 255, 255), d.weight,
                         (255, 255, 255))  # fmt: skip
        turned = cv2.rotate(layer, cv2.ROTATE_90_COUNTERCLOCKWISE).astype(np.float32)
        a = cv2.rotate(mask, cv2.ROTATE_90_COUNTERCLOCKWISE).astype(np.float32) / 255.0
        img = np.asarray(np.round(img * (1 - a) + turned * a), dtype=np.uint8)
    else:
        put_text_fit(img, d.name, w / 2, d.name_y * h, 0.88 * w, 0.2 * h, font, d.text_colour, d.weight,
                     d.outline_colour)  # fmt: skip
        put_text_fit(img, d.tagline, w / 2, (d.name_y + 0.13) * h, 0.6 * w, 0.06 * h, cv2.FONT_HERSHEY_PLAIN,
                     d.text_colour, 0.08)  # fmt: skip
    by = design.band_y * h
    bh = 0.1 * h if not tall else 0.07 * h
    cv2.rectangle(img, (0, round(by - bh)), (w, round(by + bh)), design.band_colour, -1, cv2.LINE_AA)
    text_col = (20, 20, 20) if _luma(design.band_colour) > 128 else (240, 240, 240)
    put_text_fit(img, design.variant, w * 0.45, by, 0.7 * w, 1.5 * bh, cv2.FONT_HERSHEY_DUPLEX, text_col, 0.1)
    draw_shape(img, design.icon, w * 0.88, by, 0.8 * bh, design.icon_colour, text_col)
    put_text_fit(img, "NET WT", w * 0.2, 0.95 * h, 0.25 * w, 0.04 * h, cv2.FONT_HERSHEY_PLAIN, d.text_colour, 0.1)
    return img
