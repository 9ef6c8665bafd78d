"""The files of a processed run (``RUN_DIR``) and how they are written safely.

``virtual_map.json``
    :mod:`retailmap.documents.virtual_map` (products in catalog order, soft objects with top-5 probabilities).
``departments.json``
    :mod:`retailmap.documents.departments` (spans per side, totals per department; with coverage measured,
    each side's ``filmed_fraction`` and ``not_filmed`` stretches, and ``not_filmed_m``).
``departments.csv``
    one row per span: ``side_id, shelf_id, department_id, department_name, start_m, end_m, length_m``, and one
    per unfilmed stretch (``not_filmed``, ``not filmed``)
``poses.csv``
    ``timestamp,x,y,yaw``: the poses the run was processed with (recorded, corrected by scan matching)
``report.json``
    :mod:`retailmap.documents.report` (inputs, frames used / skipped by reason, localization, coverage,
    warnings, timings, metrics).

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
from ..upload.records import PoseTrack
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


#: ``department_id`` / ``department_name`` of the unfilmed-stretch rows of ``departments.csv``.
NOT_FILMED_ID, NOT_FILMED_NAME = "not_filmed", "not filmed"


def departments_dict(
    spans: Sequence[DepartmentSpan],
    sides: Sequence[ShelfSide],
    catalog: Catalog,
    *,
    filmed_fraction: Mapping[int, float] | None = None,
    not_filmed: Mapping[int, Sequence[tuple[float, float]]] | None = None,
) -> DepartmentsDocument:
    """The ``departments.json`` document: spans per side (sides without objects listed empty) and totals.

    With coverage measured, each side also carries its ``filmed_fraction`` and its ``not_filmed`` stretches
    (``[{"start_m", "end_m", "length_m"}]``), and ``not_filmed_m`` totals them.
    """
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
        if filmed_fraction is not None:
            doc_sides[-1]["filmed_fraction"] = _r(filmed_fraction.get(side.id, 0.0))
        if not_filmed is not None:
            doc_sides[-1]["not_filmed"] = [
                {"start_m": _r(a), "end_m": _r(b), "length_m": _r(b - a)} for a, b in not_filmed.get(side.id, ())
            ]
    totals = department_totals(spans)
    doc: DepartmentsDocument = {
        "sides": doc_sides,
        "totals": {d.id: {"name": d.name, "length_m": _r(totals.get(d.id, 0.0))} for d in catalog.departments},
    }
    if not_filmed is not None:
        doc["not_filmed_m"] = _r(sum(b - a for parts in not_filmed.values() for a, b in parts))
    return doc


def write_departments_csv(path: Path, doc: DepartmentsDocument | Mapping[str, Any]) -> None:
    """Write the spans of a ``departments.json`` document as ``departments.csv``.

    Unfilmed stretches are rows of their own, ``department_id`` ``not_filmed`` and name ``not filmed``, in order
    along the side with the department spans.
    """
    with path.open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(["side_id", "shelf_id", "department_id", "department_name", "start_m", "end_m", "length_m"])
        for side in doc["sides"]:
            rows = [(s["department_id"], s["department_name"], s) for s in side["departments"]]
            rows += [(NOT_FILMED_ID, NOT_FILMED_NAME, s) for s in side.get("not_filmed", [])]
            for dep, name, s in sorted(rows, key=lambda r: float(r[2]["start_m"])):
                w.writerow([side["side_id"], side["shelf_id"], dep, name, s["start_m"], s["end_m"], s["length_m"]])


def write_poses_csv(path: Path, track: PoseTrack) -> None:
    """Write the poses a run was processed with as ``poses.csv`` (``timestamp,x,y,yaw``, as in a bundle)."""
    rows = np.column_stack([track.stamps, track.poses]) if len(track) else np.zeros((0, 4))
    np.savetxt(path, rows, fmt=["%.9f", "%.6f", "%.6f", "%.9f"], delimiter=",", header="timestamp,x,y,yaw", comments="")


def write_json(path: Path, doc: Any) -> None:
    """Write ``doc`` as indented JSON."""
    path.write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
