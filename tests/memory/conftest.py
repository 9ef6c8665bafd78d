"""A model store (seed 0) with its truth, map and catalog written once per session."""

from __future__ import annotations

from typing import Any

import pytest

from retailmap.maps import save_map
from retailmap.sim import generate_store, preset
from retailmap.sim.truth import truth_document
from tests.conftest import REPO


@pytest.fixture(scope="session")
def store0(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """Seed-0 model store: ``truth`` document, ``map`` YAML, ``catalog`` (the committed copy), ``root``."""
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
