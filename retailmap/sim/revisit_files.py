"""Files of simulated stores beyond the truth: the planogram of a store, and a revisit's folder.

``<store>/planogram_db/planogram.csv`` is the store's stocking as a plan (:mod:`retailmap.planogram`).
:func:`load_base_store` regenerates the store of a simulated folder from its truth (preset and seed) and checks
that it is the same store; :func:`write_revisit` writes the changed store beside it: the same map and catalog
(copied), ``truth.json`` with its ``changes``, and the base store's planogram (the plan the revisit is scored
against).
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Any

from ..documents.truth import TruthDocument, dumps_truth, read_truth, write_truth
from ..errors import TruthError
from ..maps import save_map
from ..planogram import PlanogramRow, write_planogram
from .params import StoreParams, preset
from .records import Store
from .store import generate_store
from .truth import truth_document
from .write import CATALOG_NAME, MAP_NAME, TRUTH_NAME, StorePaths

PLANOGRAM_NAME = "planogram.csv"


def planogram_rows(store: Store) -> list[PlanogramRow]:
    """The store's stocking as planogram rows: adjacent facings of one product on one level form one row.

    Side ids are the simulator's face ids; the ``x0, y0, x1, y1`` columns place rows on any numbering.
    """
    dept_at: dict[int, list[tuple[float, float, str]]] = {
        f.id: [(d.start_m, d.end_m, d.department_id) for d in f.departments] for f in store.faces
    }
    rows: list[PlanogramRow] = []
    key = None
    for q in sorted(store.placements, key=lambda q: (q.side_id, q.level, q.start_m)):
        c = (q.start_m + q.end_m) / 2
        dept = next((d for a, b, d in dept_at[q.side_id] if a <= c <= b), "")
        k = (q.side_id, q.level, q.product_id, dept)
        if rows and key == k and q.start_m - rows[-1].end_m < 0.03:
            last = rows[-1]
            face = store.faces[q.side_id]
            x0, y0 = last.ends[:2] if last.ends is not None else (float(v) for v in face.point(last.start_m))
            end = face.point(q.end_m)
            rows[-1] = PlanogramRow(last.side_id, last.start_m, q.end_m, last.level, last.product_id,
                                    last.facings + 1, dept, (x0, y0, float(end[0]), float(end[1])))  # fmt: skip
        else:
            a, b = store.faces[q.side_id].point(q.start_m), store.faces[q.side_id].point(q.end_m)
            ends = (float(a[0]), float(a[1]), float(b[0]), float(b[1]))
            rows.append(PlanogramRow(q.side_id, q.start_m, q.end_m, q.level, q.product_id, 1, dept, ends))
        key = k
    return rows


def write_store_planogram(store: Store, catalog_dir: Path) -> Path:
    """Write ``planogram.csv`` of ``store`` into its catalog folder."""
    return write_planogram(planogram_rows(store), catalog_dir / PLANOGRAM_NAME)


def load_base_store(base_dir: Path, params: StoreParams | None = None) -> tuple[Store, TruthDocument]:
    """Regenerate the store simulated in ``base_dir`` and check it matches that folder's truth.

    Raises
    ------
    TruthError
        If the truth is missing or malformed, or the regenerated store differs (other parameters: pass the
        same ``--config``).
    """
    truth_path = base_dir / TRUTH_NAME
    doc = read_truth(truth_path)
    seed = doc.get("seed")
    if seed is None:
        raise TruthError(f"{truth_path}: store has no integer seed; it cannot be regenerated")
    p = params or preset(str(doc.get("preset", "model")))
    store = generate_store(p, int(seed))
    again = json.loads(dumps_truth(truth_document(store, MAP_NAME, CATALOG_NAME)))
    for key in sorted(set(again) - {"run", "changes"}):
        if again[key] != doc.get(key):
            raise TruthError(f"{truth_path}: regenerated store differs in '{key}' (generated with another --config?)")
    return store, doc


def write_revisit(base_dir: Path, store: Store, changes: dict[str, Any], out_dir: Path) -> StorePaths:
    """Write the changed ``store`` into ``out_dir``: map, the base catalog and plan, truth with ``changes``."""
    out_dir.mkdir(parents=True, exist_ok=True)
    map_yaml = save_map(store.grid, out_dir / MAP_NAME)
    catalog = out_dir / CATALOG_NAME
    if catalog.exists():
        shutil.rmtree(catalog)
    shutil.copytree(base_dir / CATALOG_NAME, catalog)
    if not (catalog / PLANOGRAM_NAME).exists():  # a base simulated before planograms were written
        base, _ = load_base_store(base_dir, store.params)
        write_store_planogram(base, catalog)
    doc = truth_document(store, MAP_NAME, CATALOG_NAME)
    doc["changes"] = changes
    truth = write_truth(doc, out_dir / TRUTH_NAME)
    return StorePaths(out_dir, map_yaml, catalog, truth)
