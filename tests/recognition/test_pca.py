"""PCA-projected libraries (``pca_dims``): the projection's algebra, the cache round trip, recognition still works."""

from __future__ import annotations

import dataclasses

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from retailmap.recognition import recognize
from retailmap.recognition.cache import load_library
from retailmap.recognition.library import build_library
from retailmap.recognition.pca import fit_projection

from .synth import PARAMS, PPM, canvas, face_at_scale, paste


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), dims=st.integers(1, 12), n=st.integers(20, 200))
def test_projection_orthonormal_and_shrinks_distances(seed, dims, n):
    rng = np.random.default_rng(seed)
    x = (rng.normal(size=(n, 12)) * np.linspace(3, 0.1, 12)).astype(np.float32)
    p = fit_projection(x, dims, seed=0)
    assert p.basis.shape == (12, dims)
    np.testing.assert_allclose(p.basis.T @ p.basis, np.eye(dims), atol=1e-4)
    y = p.apply(x)
    d_full = ((x[: n // 2] - x[n // 2 : 2 * (n // 2)]) ** 2).sum(axis=1)
    d_proj = ((y[: n // 2] - y[n // 2 : 2 * (n // 2)]) ** 2).sum(axis=1)
    assert np.all(d_proj <= d_full * (1 + 1e-4) + 1e-4)
    assert 0 < p.kept_variance <= 1 + 1e-9
    if dims == 12:
        np.testing.assert_allclose(d_proj, d_full, rtol=1e-3, atol=1e-3)


def test_leading_axes_found_and_deterministic():
    rng = np.random.default_rng(3)
    x = np.zeros((500, 6), np.float32)
    x[:, 4] = rng.normal(scale=5.0, size=500)  # by far the largest variance
    x[:, 1] = rng.normal(scale=2.0, size=500)
    x += rng.normal(scale=0.05, size=x.shape).astype(np.float32)
    p = fit_projection(x, 2, seed=0)
    assert abs(p.basis[4, 0]) > 0.99 and abs(p.basis[1, 1]) > 0.99
    assert p.kept_variance > 0.99
    q = fit_projection(x, 2, seed=0)
    np.testing.assert_array_equal(p.basis, q.basis)


def test_projected_library_cached_and_recognizes(synth_catalog, tmp_path):
    params = dataclasses.replace(PARAMS, pca_dims=32)
    lib = build_library(synth_catalog, params, pixels_per_metre=PPM, cache_dir=tmp_path)
    again = load_library(lib.cache_file)
    full = build_library(synth_catalog, PARAMS, pixels_per_metre=PPM, cache_dir=tmp_path / "full")
    assert lib.key != full.key  # part of the cache key
    assert lib.descriptors.shape == (len(full.descriptors), 32)
    assert lib.projection is not None and 0.5 < lib.projection.kept_variance < 1
    assert again.projection is not None
    np.testing.assert_array_equal(again.projection.basis, lib.projection.basis)
    np.testing.assert_array_equal(again.descriptors, lib.descriptors)
    img = canvas(seed=5)
    for seed, centre in ((1, (70.0, 120.0)), (2, (160.0, 110.0)), (3, (250.0, 125.0))):
        img = paste(img, face_at_scale(seed), centre)
    got = {d.label: d.centre for d in recognize(img, again, params)}
    want = {d.label: d.centre for d in recognize(img, full, PARAMS)}
    assert set(got) >= {"p1", "p2", "p3"}
    assert set(got) == set(want)
    for label, (x, y) in got.items():
        assert abs(x - want[label][0]) < 10 and abs(y - want[label][1]) < 10
