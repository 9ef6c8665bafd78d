import cv2
import numpy as np

from retailmap.sim.catalog_gen import generate_catalog
from retailmap.sim.packaging import render_packaging
from retailmap.sim.params import preset


def _img(sim, i, px=600.0):
    p = sim.catalog.products[i]
    return render_packaging(sim.designs[i], p.width_m, p.height_m, px)


def test_render_is_deterministic_and_sized():
    """The same design renders the same pixels; the size is width x height at the resolution."""
    sim = generate_catalog(preset("model"), 0)
    a, b = _img(sim, 0), _img(sim, 0)
    np.testing.assert_array_equal(a, b)
    p = sim.catalog.products[0]
    assert a.shape == (round(p.height_m * 600), round(p.width_m * 600), 3) and a.dtype == np.uint8
    big = _img(sim, 0, 1200.0)
    assert big.shape[1] == round(p.width_m * 1200)


def test_variants_look_alike_brands_do_not():
    """Two variants of one brand differ in far fewer pixels than packs of two different brands (the hard case)."""
    sim = generate_catalog(preset("model"), 0)
    prods = sim.catalog.products
    imgs = [cv2.resize(_img(sim, i), (80, 80), interpolation=cv2.INTER_AREA).astype(int) for i in range(len(prods))]
    same, other = [], []
    for i in range(len(prods)):
        for j in range(i + 1, len(prods)):
            frac = float((np.abs(imgs[i] - imgs[j]).max(axis=2) > 40).mean())
            (same if prods[i].brand == prods[j].brand else other).append(frac)
    assert same and other
    assert np.median(same) < 0.3 < np.median(other)


def test_packs_are_textured():
    """Every pack has structure (text, logo, pattern): plenty of strong edges, not a flat colour."""
    sim = generate_catalog(preset("model"), 0)
    for i in range(len(sim.designs)):
        g = _img(sim, i).astype(float).mean(axis=2)
        edges = np.abs(np.diff(g, axis=1)) > 20
        assert edges.mean() > 0.01
