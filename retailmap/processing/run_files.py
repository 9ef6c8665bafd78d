"""The files of a processed run (``RUN_DIR``) and how they are written safely.

``virtual_map.json``
    :mod:`retailmap.documents.virtual_map` (products in catalog order, soft objects with top-5 probabilities).
``departments.json``
    :mod:`retailmap.documents.departments` (spans per side, totals per department).
``departments.csv``
    one row per span: ``side_id, shelf_id, department_id, department_name, start_m, end_m, length_m``
``report.json``
    :mod:`retailmap.documents.report` (inputs, frames used / skipped by reason, timings, metrics).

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
from ..documents.departments import DepartmentsDocument, DepartmentSpanDoc, SideDoc
from ..documents.virtual_map import VirtualMapDocument, VirtualObjectDoc
from ..mapping.departments import department_totals
from ..mapping.records import DepartmentSpan, SoftObject
from ..shelves.records import ShelfSide
from .staging import StagedDir as StagedDir


def _r(x: float, nd: int = 4) -> float:
    return round(float(x), nd)


def virtual_map_dict(objects: Sequence[SoftObject], catalog: Catalog, top_k: int = 5) -> VirtualMapDocument:
    """The ``virtual_map.json`` document."""
    ids = [p.id for p in catalog.products]
    out: list[VirtualObjectDoc] = []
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


def departments_dict(
    spans: Sequence[DepartmentSpan], sides: Sequence[ShelfSide], catalog: Catalog
) -> DepartmentsDocument:
    """The ``departments.json`` document: spans per side (sides without objects listed empty) and totals."""
    names = {d.id: d.name for d in catalog.departments}
    by_side: dict[int, list[DepartmentSpan]] = {}
    for s in spans:
        by_side.setdefault(s.side_id, []).append(s)
    doc_sides: list[SideDoc] = []
    for side in sides:
        dept_docs: list[DepartmentSpanDoc] = [
            {
                "department_id": s.department_id,
                "department_name": names.get(s.department_id, s.department_id),
                "start_m": _r(s.start_m),
                "end_m": _r(s.end_m),
                "length_m": _r(s.length_m),
            }
            for s in sorted(by_side.get(side.id, []), key=lambda s: s.start_m)
        ]
        doc_sides.append(
            {
                "side_id": side.id,
                "shelf_id": side.shelf_id,
                "face_start": [_r(v) for v in side.face_start],
                "face_end": [_r(v) for v in side.face_end],
                "length_m": _r(side.face_length),
                "departments": dept_docs,
            }
        )
    totals = department_totals(spans)
    return {
        "sides": doc_sides,
        "totals": {d.id: {"name": d.name, "length_m": _r(totals.get(d.id, 0.0))} for d in catalog.departments},
    }


def write_departments_csv(path: Path, doc: DepartmentsDocument | Mapping[str, Any]) -> None:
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
