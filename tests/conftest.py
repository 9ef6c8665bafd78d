"""Shared fixtures: where the real data lives, small worlds built in code."""

from __future__ import annotations

import importlib
import os
import sys
from collections.abc import Callable, Iterator
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest
from hypothesis import settings

# shared, loaded machines make wall-clock deadlines flaky; correctness tests must not depend on timing
settings.register_profile("retailmap", deadline=None)
settings.load_profile("retailmap")

REPO = Path(__file__).resolve().parents[1]
TEST_DATA = Path(__file__).parent / "data"


def shared_data_dir() -> Path:
    """``../shared/data`` beside the checkout (or ``$RETAILMAP_SHARED_DATA``)."""
    return Path(os.environ.get("RETAILMAP_SHARED_DATA", REPO.parent / "shared" / "data"))


@pytest.fixture(scope="session", autouse=True)
def _library_cache(tmp_path_factory: pytest.TempPathFactory) -> None:
    """Template libraries are cached in a session folder, not the user's ~/.cache (worker processes inherit it)."""
    from retailmap.recognition.cache import CACHE_ENV

    if not os.environ.get(CACHE_ENV):
        os.environ[CACHE_ENV] = str(tmp_path_factory.mktemp("library_cache"))


@pytest.fixture(scope="session")
def shared_data() -> Path:
    path = shared_data_dir()
    if not path.is_dir():
        pytest.fail(f"shared data folder not found at {path}; set RETAILMAP_SHARED_DATA")
    return path


@pytest.fixture(scope="session")
def model_run(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """The model store (seed 0) with a whole simulated run at 2 frames/s: store, route, bundle, bag, truth."""
    from retailmap.sim import generate_store, preset
    from retailmap.sim.run import RunParams, simulate_run
    from retailmap.sim.write import write_store

    root = tmp_path_factory.mktemp("model_run")
    store = generate_store(preset("model"), 0)
    paths = write_store(store, root)
    run = simulate_run(store, paths.truth, root, params=RunParams(fps=2.0), rng=0)
    return {
        "root": root,
        "map": paths.map_yaml,
        "catalog": paths.catalog,
        "truth": paths.truth,
        "bundle": run.bundle,
        "bag": run.bag,  # type: ignore[dict-item]
        "route": run.route,
    }


@pytest.fixture(scope="session")
def store0(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """Seed-0 model store: ``truth`` document, ``map`` YAML, ``catalog`` (the committed copy), ``root``, ``store``.

    Written once per session; the store-memory tests and the revisit tests start from it.
    """
    from retailmap.maps import save_map
    from retailmap.sim import generate_store, preset
    from retailmap.sim.truth import truth_document

    root = tmp_path_factory.mktemp("store0")
    store = generate_store(preset("model"), 0)
    map_yaml = save_map(store.grid, root / "map.yaml")
    return {
        "truth": truth_document(store),
        "map": map_yaml,
        "catalog": REPO / "planogram_db" / "model_store",
        "root": root,
        "store": store,
    }


@pytest.fixture(scope="module")
def import_benchmark() -> Iterator[Callable[[str], ModuleType]]:
    """``import_benchmark("bench_x")`` imports ``benchmarks/bench_x.py``: the scripts are not a package, so
    ``benchmarks/`` is put on ``sys.path`` while the test module runs."""
    benchmarks = str(Path(__file__).resolve().parents[1] / "benchmarks")
    sys.path.insert(0, benchmarks)
    try:
        yield importlib.import_module
    finally:
        sys.path.remove(benchmarks)
