"""Write a generated store to disk: map, catalog and truth; and the committed model-store example.

Store folder layout::

    <out>/map.yaml, map.pgm     the static occupancy map (map_server, trinary)
    <out>/planogram_db/         the catalog (departments.csv, products.csv, templates/<id>/front.png)
    <out>/truth.json            ground truth (schema in :mod:`retailmap.sim.truth`)

The repository carries the ``model`` preset (seed 0) as a ready example: ``planogram_db/model_store/`` and
``store_maps/model_store.yaml`` + ``.pgm``, written by :func:`write_committed_examples` (a test regenerates them
and fails if they drift from the generator).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from ..documents.truth import write_truth
from ..maps import save_map
from .catalog_gen import write_catalog
from .params import preset
from .records import Store
from .store import generate_store
from .truth import truth_document

MAP_NAME = "map.yaml"
CATALOG_NAME = "planogram_db"
TRUTH_NAME = "truth.json"
#: Seed of the committed example.
EXAMPLE_SEED = 0


@dataclass(frozen=True, slots=True)
class StorePaths:
    """Where :func:`write_store` put things."""

    root: Path
    map_yaml: Path
    catalog: Path
    truth: Path


def write_store(
    store: Store,
    out_dir: str | Path,
    progress: Callable[[int, int], None] | None = None,
) -> StorePaths:
    """Write the map, the catalog (with template images) and ``truth.json`` of ``store`` into ``out_dir``.

    Parameters
    ----------
    store
        A generated store.
    out_dir
        Folder to write into (created; existing files of the same names are replaced).
    progress
        Called as ``progress(done, total)`` while the template images are drawn.
    """
    root = Path(out_dir)
    root.mkdir(parents=True, exist_ok=True)
    map_yaml = save_map(store.grid, root / MAP_NAME)
    catalog = root / CATALOG_NAME
    write_catalog(store.catalog, catalog, store.params.template_px_per_m, progress)
    truth = write_truth(truth_document(store, MAP_NAME, CATALOG_NAME), root / TRUTH_NAME)
    return StorePaths(root, map_yaml, catalog, truth)


def write_committed_examples(repo_root: str | Path) -> tuple[Path, Path]:
    """Regenerate the committed ``model`` example under ``repo_root``; returns (map YAML, catalog folder).

    Run ``python -c "from retailmap.sim.write import write_committed_examples as w; w('.')"`` from the
    repository root after changing the generator on purpose.
    """
    root = Path(repo_root)
    store = generate_store(preset("model"), EXAMPLE_SEED)
    map_yaml = save_map(store.grid, root / "store_maps" / "model_store.yaml")
    catalog = root / "planogram_db" / "model_store"
    write_catalog(store.catalog, catalog, store.params.template_px_per_m)
    return map_yaml, catalog
