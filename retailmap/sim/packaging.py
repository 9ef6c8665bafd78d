"""Generated packaging art: the front faces of made-up products, drawn with OpenCV.

What a pack looks like is drawn from a seed in :mod:`.designs` (a :class:`~.designs.BrandDesign` shared by a brand's
variants, a :class:`~.designs.PackagingDesign` per product); this module paints a design: background gradient and
pattern, colour field, logo, the brand name's lettering and the variant's band. :func:`render_packaging` is
deterministic and draws at any resolution, in proportions given by the product's physical size.
"""

from __future__ import annotations

import math

import cv2
import numpy as np
import numpy.typing as npt

from .designs import BGR, BrandDesign, PackagingDesign, luma

Image = npt.NDArray[np.uint8]

#: OpenCV draws one typeface (its weight follows the thickness); brands differ by weight, width and slant.
FONT = cv2.FONT_HERSHEY_SIMPLEX
#: Text is drawn at this scale on a scratch canvas, then warped and fitted into its box.
TEXT_SCALE = 2.0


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


def text_mask(
    text: str, box_w: float, box_h: float, weight: float, stretch: float = 1.0, slant: float = 0.0
) -> npt.NDArray[np.float32]:
    """Draw ``text`` as a coverage mask ``(round(box_h), round(box_w))`` in ``[0, 1]``, fitted and centred.

    Notes
    -----
    The text is drawn large on a scratch canvas, stretched horizontally by ``stretch`` (condensed < 1 <
    extended), sheared by ``slant`` (``x' = x + slant (h - y)``, an oblique face), then scaled to fit the box
    with its aspect ratio kept, so one typeface gives many styles.
    """
    bw, bh = max(1, round(box_w)), max(1, round(box_h))
    out = np.zeros((bh, bw), np.float32)
    if not text or bw < 3 or bh < 3:
        return out
    (tw, th), base = cv2.getTextSize(text, FONT, TEXT_SCALE, 1)
    thick = max(1, round(weight * th))
    pad = thick + 2
    canvas = np.zeros((th + base + 2 * pad, tw + 2 * pad + thick), np.uint8)
    cv2.putText(canvas, text, (pad, pad + th), FONT, TEXT_SCALE, 255, thick, cv2.LINE_AA)
    ch, cw = canvas.shape
    shear = np.array([[stretch, slant, 0.0], [0.0, 1.0, 0.0]], np.float32)
    warped = cv2.warpAffine(canvas, shear, (round(cw * stretch + slant * ch) + 1, ch), flags=cv2.INTER_LINEAR)
    ys, xs = np.nonzero(warped)
    if ys.size == 0:
        return out
    crop = warped[ys.min() : ys.max() + 1, xs.min() : xs.max() + 1]
    k = min(bw / crop.shape[1], bh / crop.shape[0])
    nw, nh = max(1, round(crop.shape[1] * k)), max(1, round(crop.shape[0] * k))
    small = cv2.resize(crop, (nw, nh), interpolation=cv2.INTER_AREA if k < 1 else cv2.INTER_LINEAR)
    y0, x0 = (bh - nh) // 2, (bw - nw) // 2
    out[y0 : y0 + nh, x0 : x0 + nw] = small.astype(np.float32) / 255.0
    return out


def _paint(img: Image, mask: npt.NDArray[np.float32], cx: float, cy: float, colour: BGR) -> None:
    """Blend ``colour`` into ``img`` through ``mask`` centred at ``(cx, cy)`` (clipped at the borders)."""
    mh, mw = mask.shape
    h, w = img.shape[:2]
    x0, y0 = round(cx - mw / 2), round(cy - mh / 2)
    ix0, iy0, ix1, iy1 = max(x0, 0), max(y0, 0), min(x0 + mw, w), min(y0 + mh, h)
    if ix1 <= ix0 or iy1 <= iy0:
        return
    a = mask[iy0 - y0 : iy1 - y0, ix0 - x0 : ix1 - x0, None]
    region = img[iy0:iy1, ix0:ix1].astype(np.float32)
    img[iy0:iy1, ix0:ix1] = np.round(region * (1 - a) + np.array(colour, np.float32) * a).astype(np.uint8)


def draw_text(
    img: Image, text: str, cx: float, cy: float, box_w: float, box_h: float, colour: BGR, weight: float,
    stretch: float = 1.0, slant: float = 0.0, outline: BGR | None = None, vertical: bool = False,
) -> None:  # fmt: skip
    """Draw ``text`` fitted into a ``box_w x box_h`` box centred at ``(cx, cy)``, optionally outlined.

    With ``vertical`` the text runs bottom to top (the box is given as it lies on the pack).
    """
    mask = text_mask(text, box_h if vertical else box_w, box_w if vertical else box_h, weight, stretch, slant)
    if vertical:
        mask = np.ascontiguousarray(np.rot90(mask))
    if outline is not None:
        r = max(1, round(0.06 * min(mask.shape)))
        ring = cv2.dilate(mask, cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * r + 1, 2 * r + 1)))
        _paint(img, np.asarray(ring, dtype=np.float32), cx, cy, outline)
    _paint(img, mask, cx, cy, colour)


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
    name = d.name.upper() if d.upper else d.name
    tall = h > 1.8 * w
    if tall:  # narrow packs (bottles, tubes) carry the brand name vertically
        draw_text(img, name, w / 2, 0.38 * h, 0.8 * w, 0.5 * h, d.text_colour, d.weight, d.stretch, d.slant,
                  d.outline_colour, vertical=True)  # fmt: skip
    else:
        draw_text(img, name, w / 2, d.name_y * h, 0.88 * w, 0.2 * h, d.text_colour, d.weight, d.stretch, d.slant,
                  d.outline_colour)  # fmt: skip
        draw_text(img, d.tagline, w / 2, (d.name_y + 0.14) * h, 0.5 * w, 0.05 * h, d.text_colour, 0.06)
    by = design.band_y * h
    bh = 0.1 * h if not tall else 0.07 * h
    cv2.rectangle(img, (0, round(by - bh)), (w, round(by + bh)), design.band_colour, -1, cv2.LINE_AA)
    text_col = (20, 20, 20) if luma(design.band_colour) > 128 else (240, 240, 240)
    draw_text(img, design.variant, w * 0.45, by, 0.7 * w, 1.4 * bh, text_col, 0.1)
    draw_shape(img, design.icon, w * 0.88, by, 0.8 * bh, design.icon_colour, text_col)
    draw_text(img, "NET WT", w * 0.2, 0.95 * h, 0.25 * w, 0.04 * h, d.text_colour, 0.08)
    return img
