"""Packaging designs drawn from a seed: what a brand's packs share and what each variant changes.

A :class:`BrandDesign` fixes what a brand's packs share (background colours and gradient, a pattern, a colour
field, a logo, the brand name's lettering and colour); a :class:`PackagingDesign` adds what one variant changes (its
name in a colour band and a small icon). Variants of a brand therefore look alike, as real product families do:
that is the hard case for recognition, and nothing here is tuned to make recognition easy. Designs are drawn from a
generator, so a seed fixes every design; :mod:`.packaging` paints them.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

BGR = tuple[int, int, int]

SHAPES = ("circle", "ring", "star", "triangle", "diamond", "hexagon", "square", "crescent", "leaf", "burst")
PATTERNS = ("none", "stripes", "dots", "checks", "waves", "diagonal", "rings")
GRADIENTS = ("flat", "vertical", "horizontal", "diagonal", "radial")
FIELDS = ("banner", "ellipse", "panel", "sidebar", "wedge")


@dataclass(frozen=True, slots=True)
class BrandDesign:
    """What every pack of a brand shares. Positions and sizes are fractions of the pack's width/height."""

    name: str
    tagline: str
    weight: float
    stretch: float
    slant: float
    upper: bool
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


def luma(c: BGR) -> float:
    """Perceived brightness of ``c`` (ITU-R BT.601 weights, 0-255)."""
    return 0.114 * c[0] + 0.587 * c[1] + 0.299 * c[2]


def _contrast(c: BGR, rng: np.random.Generator) -> BGR:
    """Pick a text colour that reads on ``c``: dark on light grounds, light on dark ones."""
    if luma(c) > 128:
        return _colour(rng, (0.3, 1.0), (0.0, 0.35))
    return _colour(rng, (0.0, 0.3), (0.85, 1.0))


def brand_design(rng: np.random.Generator, name: str, tagline: str) -> BrandDesign:
    """Draw a brand's shared design from ``rng``."""
    bg_a = _colour(rng)
    bg_b = _colour(rng) if rng.random() < 0.5 else (int(bg_a[0] * 0.6), int(bg_a[1] * 0.6), int(bg_a[2] * 0.6))
    outline = _colour(rng) if rng.random() < 0.4 else None
    text = _contrast(bg_a, rng)
    if outline is not None and abs(luma(outline) - luma(text)) < 80:  # a faint outline only blurs the name
        outline = None
    return BrandDesign(
        name=name,
        tagline=tagline,
        weight=float(rng.uniform(0.04, 0.16)),
        stretch=float(rng.choice((0.65, 0.8, 1.0, 1.0, 1.25, 1.5))),
        slant=float(rng.choice((0.0, 0.0, 0.2, 0.35))),
        upper=bool(rng.random() < 0.4),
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
