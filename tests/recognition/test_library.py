import dataclasses

import cv2
import numpy as np

from retailmap.catalog import load_catalog
from retailmap.recognition import build_library

from .synth import PARAMS, PPM, write_catalog


def test_same_seed_same_library(synth_catalog):
    """Same seed, same descriptors and selection; another seed selects differently."""
    p = dataclasses.replace(PARAMS, descriptors_per_class=200)
    a = build_library(synth_catalog, p, pixels_per_metre=PPM, cache=False)
    b = build_library(synth_catalog, p, pixels_per_metre=PPM, cache=False)
    c = build_library(synth_catalog, dataclasses.replace(p, seed=7), pixels_per_metre=PPM, cache=False)
    np.testing.assert_array_equal(a.descriptors, b.descriptors)
    np.testing.assert_array_equal(a.dist, b.dist)
    assert not np.array_equal(a.offsets, c.offsets)
    assert np.bincount(a.labels).tolist() == [200, 200, 200]


def test_boxes_and_offsets_at_frame_scale(synth_library):
    """Product boxes are the catalog size at the given pixels per metre; offsets stay within the box."""
    np.testing.assert_allclose(synth_library.boxes_px[:, 0], [[80, 120]] * 3, atol=0.6)
    assert np.all(np.abs(synth_library.offsets[:, 0]) <= 40.5) and np.all(np.abs(synth_library.offsets[:, 1]) <= 60.5)
    assert np.all(synth_library.dist > 0)


def test_cache_reused_and_invalidated(tmp_path):
    """A second build loads the cache; changing a template changes the key and rebuilds, removing the stale file."""
    cat = write_catalog(tmp_path / "cat", seeds=(4, 5))
    cache = tmp_path / "cache"
    cache.mkdir()
    a = build_library(cat, PARAMS, pixels_per_metre=PPM, cache_dir=cache)
    files = list(cache.glob("library-*.npz"))
    assert len(files) == 1
    b = build_library(cat, PARAMS, pixels_per_metre=PPM, cache_dir=cache)
    assert b.key == a.key and b.product_ids == a.product_ids
    np.testing.assert_array_equal(a.descriptors, b.descriptors)
    img = cv2.imread(str(cat.product("p4").templates[0]))
    cv2.imwrite(str(cat.product("p4").templates[0]), 255 - img)
    c = build_library(load_catalog(tmp_path / "cat"), PARAMS, pixels_per_metre=PPM, cache_dir=cache)
    assert c.key != a.key
    assert [f.name for f in cache.glob("library-*.npz")] == [f"library-{files[0].name.split('-')[1]}-{c.key[:20]}.npz"]
    d = build_library(cat, dataclasses.replace(PARAMS, sigma_px=3.0), pixels_per_metre=PPM, cache_dir=cache)
    assert d.key == c.key  # sigma is a frame-time parameter, not part of the library


def test_default_cache_in_user_cache_dir(tmp_path, monkeypatch):
    """Without cache_dir the cache lives in $XDG_CACHE_HOME/retailmap, never in the catalog folder."""
    monkeypatch.delenv("RETAILMAP_CACHE_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    cat = write_catalog(tmp_path / "cat", seeds=(6,))
    before = sorted(p.name for p in (tmp_path / "cat").rglob("*"))
    build_library(cat, PARAMS, pixels_per_metre=PPM)
    assert len(list((tmp_path / "xdg" / "retailmap").glob("library-*.npz"))) == 1
    assert sorted(p.name for p in (tmp_path / "cat").rglob("*")) == before


def test_hnsw_graph_cached_beside_library(tmp_path):
    """The shared HNSW index is saved next to the cached library and reloaded with identical answers."""
    from retailmap.recognition.nbnn import shared_index

    cat = write_catalog(tmp_path / "cat", seeds=(8, 9))
    cache = tmp_path / "cache"
    cache.mkdir()
    a = build_library(cat, PARAMS, pixels_per_metre=PPM, cache_dir=cache)
    ia = shared_index(a, PARAMS)
    assert len(list(cache.glob("*.hnsw3-*.bin"))) == 1  # the graph format generation is in the name
    assert not list(cache.glob("*.tmp"))
    b = build_library(cat, PARAMS, pixels_per_metre=PPM, cache_dir=cache)
    ib = shared_index(b, PARAMS)
    q = a.descriptors[::7]
    np.testing.assert_array_equal(ia.query(q, 5)[1], ib.query(q, 5)[1])


def test_cache_folder_created_and_unwritable_cache_tolerated(tmp_path, caplog):
    """A missing cache folder is created; a cache that cannot be written warns and still returns the library."""
    cat = write_catalog(tmp_path / "cat", seeds=(7,))
    lib = build_library(cat, PARAMS, pixels_per_metre=PPM, cache_dir=tmp_path / "new" / "cache")
    assert lib.cache_file is not None and lib.cache_file.exists()
    blocker = tmp_path / "file.txt"
    blocker.write_text("not a folder")
    kept = build_library(cat, PARAMS, pixels_per_metre=PPM, cache_dir=blocker / "cache")
    assert kept.cache_file is None and kept.key == lib.key and "cannot cache" in caplog.text
    np.testing.assert_array_equal(kept.descriptors, lib.descriptors)


def test_library_carries_its_settings(synth_catalog, tmp_path):
    """The library keeps the settings it was built with (also through the cache and by path alone);
    recognize uses them by default, refuses library settings that differ and accepts per-frame changes."""
    import pytest

    from retailmap.errors import ConfigError
    from retailmap.recognition import recognize
    from retailmap.recognition.cache import load_library

    from .synth import canvas, face_at_scale, paste

    lib = build_library(synth_catalog, PARAMS, pixels_per_metre=PPM, cache_dir=tmp_path)
    assert lib.params == PARAMS and lib.cache_file is not None
    again = load_library(lib.cache_file)
    assert again.params == PARAMS and again.key == lib.key
    img = paste(canvas(), face_at_scale(2), (150, 110))
    assert [d.label for d in recognize(img, again)] == [d.label for d in recognize(img, lib, PARAMS)] == ["p2"]
    assert recognize(img, lib, dataclasses.replace(PARAMS, threshold=1e9)) == []
    with pytest.raises(ConfigError, match="grid_step_px"):
        recognize(img, lib, dataclasses.replace(PARAMS, grid_step_px=7))
