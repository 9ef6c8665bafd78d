"""Packaging designs: drawn from a seed, shared by a brand's variants, text that reads on its ground."""

from __future__ import annotations

import numpy as np

from retailmap.sim.designs import SHAPES, brand_design, luma, variant_design


def test_same_seed_same_design_other_seed_other_design() -> None:
    a = brand_design(np.random.default_rng(3), "Acme", "fresh")
    b = brand_design(np.random.default_rng(3), "Acme", "fresh")
    c = brand_design(np.random.default_rng(4), "Acme", "fresh")
    assert a == b
    assert a != c


def test_variants_share_their_brand_and_differ_in_their_own_fields() -> None:
    rng = np.random.default_rng(0)
    brand = brand_design(rng, "Acme", "fresh")
    v1, v2 = variant_design(rng, brand, "Lemon"), variant_design(rng, brand, "Mint")
    assert v1.brand is brand and v2.brand is brand
    assert v1.variant != v2.variant
    assert (v1.band_colour, v1.icon_colour) != (v2.band_colour, v2.icon_colour)
    assert v1.icon in SHAPES and 0.72 <= v1.band_y <= 0.86


def test_brand_text_contrasts_with_its_background() -> None:
    for seed in range(40):
        d = brand_design(np.random.default_rng(seed), "Acme", "fresh")
        # dark text on light grounds (value <= 0.35) and light text on dark ones (value >= 0.85)
        assert abs(luma(d.text_colour) - luma(d.bg_a)) > 20, seed


def test_luma_is_bt601_brightness() -> None:
    assert luma((0, 0, 0)) == 0
    assert abs(luma((255, 255, 255)) - 255) < 1e-9
    assert luma((0, 255, 0)) > luma((0, 0, 255)) > luma((255, 0, 0))  # green, red, blue (BGR order)
