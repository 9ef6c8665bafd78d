"""The files of a processed run (``RUN_DIR``) and how they are written safely.

``virtual_map.json``
    ``{"products": [ids in catalog order], "objects": [{"id", "side_id", "start_m", "end_m", "along_m",
    "level", "position": [x, y], "label", "confidence", "probs": {product_id: p} (top 5), "observations"}]}``
``departments.json``
    ``{"sides": [{"side_id", "shelf_id", "face_start", "face_end", "length_m", "departments": [{"department_id",
    "department_name", "start_m", "end_m", "length_m"}]}], "totals": {department_id: {"name", "length_m"}}}``
``departments.csv``
    one row per span: ``side_id, shelf_id, department_id, department_name, start_m, end_m, length_m``
``report.json``
    inputs, ``frames`` ``{"total", "used", "skipped": {reason: count}}``, ``seconds``, timings, metrics.

A run is assembled in a staging folder beside ``RUN_DIR`` and moved into place at the end
(:class:`~.staging.StagedDir`), so an interrupted or failed run never leaves half-written files in ``RUN_DIR``.
"""

from __future__ import annotations

import csv
import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..catalog import Catalog
from ..mapping.departments import department_totals
from ..mapping.records import DepartmentSpan, SoftObject
from ..shelves.records import ShelfSide
from .staging import StagedDir as StagedDir


def _r(x: float, nd: int = 4) -> float:
    return round(float(x), nd)


def virtual_map_dict(objects: Sequence[SoftObject], catalog: Catalog, top_k: int = 5) -> dict[str, Any]:
    """The ``virtual_map.json`` document."""
    ids = [p.id for p in catalog.products]
    out = []
    for o in objects:
        order = np.argsort(-o.probs)[:top_k]
        out.append(
            {
                "id": o.id,
                "side_id": o.side_id,
                "start_m": _r(o.start_m),
                "end_m": _r(o.end_m),
                "along_m": _r(o.along_m),
                "level": o.level,
                "position": [_r(v) for v in o.position],
                "label": ids[o.label],
                "confidence": _r(o.confidence),
                "probs": {ids[i]: _r(o.probs[i]) for i in order if o.probs[i] > 0},
                "observations": o.observations,
            }
        )
    return {"products": ids, "objects": out}


def departments_dict(spans: Sequence[DepartmentSpan], sides: Sequence[ShelfSide], catalog: Catalog) -> dict[str, Any]:
    """The ``departments.json`` document: spans per side (sides without objects listed empty) and totals."""
    names = {d.id: d.name for d in catalog.departments}
    by_side: dict[int, list[DepartmentSpan]] = {}
    for s in spans:
        by_side.setdefault(s.side_id, []).append(s)
    doc_sides = []
    for side in sides:
        doc_sides.append(
            {
                "side_id": side.id,
                "shelf_id": side.shelf_id,
                "face_start": [_r(v) for v in side.face_start],
                "face_end": [_r(v) for v in side.face_end],
                "length_m": _r(side.face_length),
                "departments": [
                    {
                        "department_id": s.department_id,
                        "department_name": names.get(s.department_id, s.department_id),
                        "start_m": _r(s.start_m),
                        "end_m": _r(s.end_m),
                        "length_m": _r(s.length_m),
                    }
                    for s in sorted(by_side.get(side.id, []), key=lambda s: s.start_m)
                ],
            }
        )
    totals = department_totals(spans)
    return {
        "sides": doc_sides,
        "totals": {d.id: {"name": d.name, "length_m": _r(totals.get(d.id, 0.0))} for d in catalog.departments},
    }


def write_departments_csv(path: Path, doc: Mapping[str, Any]) -> None:
    """Write the spans of a ``departments.json`` document as ``departments.csv``."""
    with path.open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(["side_id", "shelf_id", "department_id", "department_name", "start_m", "end_m", "length_m"])
        for side in doc["sides"]:
            for s in side["departments"]:
                w.writerow(
                    [
                        side["side_id"],
                        side["shelf_id"],
                        s["department_id"],
                        s["department_name"],
                        s["start_m"],
                        s["end_m"],
                        s["length_m"],
                    ]
                )


def write_json(path: Path, doc: Any) -> None:
    """Write ``doc`` as indented JSON."""
    path.write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
