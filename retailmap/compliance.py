"""Planogram compliance of one processed run: what is missing, misplaced or in the wrong department.

Every planned facing (a :class:`~retailmap.planogram.PlanogramRow` split into its ``facings``) is placed on
the run's shelf sides (by its map positions when the planogram has them, else by ``side_id``) and aligned with
the run's objects on the same level in order along the side (:func:`retailmap.memory.matching.match_objects`).
A planned facing is then

- **ok**: the planned product is there;
- **missing**: nothing is there (out of stock);
- **misplaced**: another product stands there, one its department may hold;
- **wrong department**: another product stands there that the catalog does not allow in the planned
  department;
- **not filmed**: it lies outside the stretch of its side the run saw (from its first to its last object; the
  ends of sides and sides without objects), so nothing can be said: not counted.

Compliance of a department = ok facings / checked (planned, filmed) facings, in percent.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .catalog import Catalog
from .memory.confidence import ConfidenceParams, Slot, filmed_intervals
from .memory.matching import match_objects, physical_objects
from .memory.run_docs import ObjectRecord, SideRecord
from .planogram import PlanogramRow

VERSION = 1
KINDS = ("ok", "missing", "misplaced", "wrong_department", "not_filmed")
SIDE_MATCH_M = 0.35


@dataclass(frozen=True, slots=True)
class FacingCheck:
    """One planned facing and what the run found there (``found`` is None when nothing was)."""

    kind: str
    side_id: int
    level: int
    start_m: float
    end_m: float
    position: tuple[float, float]
    planned: str
    found: str | None
    department_id: str


def place_row(row: PlanogramRow, sides: Sequence[SideRecord]) -> tuple[SideRecord, float, float] | None:
    """The run side a planogram row lies on and its interval along it."""
    if row.ends is None:
        side = next((s for s in sides if s.side_id == row.side_id), None)
        return None if side is None else (side, row.start_m, row.end_m)
    p0, p1 = np.array(row.ends[:2]), np.array(row.ends[2:])
    mid = (p0 + p1) / 2
    best, best_d = None, math.inf
    for s in sides:
        a, b = np.array(s.start), np.array(s.end)
        u = (b - a) / max(s.length_m, 1e-12)
        along = float((mid - a) @ u)
        off = abs(float((mid - a)[0] * u[1] - (mid - a)[1] * u[0]))
        if -0.05 <= along <= s.length_m + 0.05 and off < min(SIDE_MATCH_M, best_d):
            s0, s1 = sorted((float((p0 - a) @ u), float((p1 - a) @ u)))
            best, best_d = (s, s0, s1), off
    return best


def check_compliance(
    rows: Sequence[PlanogramRow],
    sides: Sequence[SideRecord],
    objects: Sequence[ObjectRecord],
    catalog: Catalog | None = None,
    params: ConfidenceParams | None = None,
) -> tuple[list[FacingCheck], list[str]]:
    """Check every planned facing against the run (rules in the module notes).

    Returns
    -------
    list of FacingCheck, list of str
        One check per planned facing; warnings (rows that lie on no side of the run).
    """
    p = params or ConfidenceParams()
    allowed = {} if catalog is None else {q.id: set(q.departments) for q in catalog.products}
    planned: list[Slot] = []
    meta: dict[int, tuple[str, SideRecord]] = {}
    warnings: list[str] = []
    for row in rows:
        got = place_row(row, sides)
        if got is None:
            warnings.append(
                f"planogram row side {row.side_id} {row.start_m:.2f}-{row.end_m:.2f} m lies on no side of the run"
            )
            continue
        side, a, b = got
        w = (b - a) / row.facings
        for k in range(row.facings):
            s0, s1 = a + k * w, a + (k + 1) * w
            sid = len(planned)
            planned.append(
                Slot(sid, side.side_id, row.level, s0, s1, side.point((s0 + s1) / 2), row.product_id, 1, 1.0, 0)
            )
            meta[sid] = (row.department_id, side)
    real = physical_objects(objects)
    matched = match_objects(planned, real, p)
    filmed = filmed_intervals(real)
    out = []
    for s in planned:
        dept = meta[s.slot][0]
        o = matched.get(s.slot)
        lo, hi = filmed.get(s.side_id, (math.inf, -math.inf))
        if o is None and not lo <= (s.start_m + s.end_m) / 2 <= hi:
            kind, found = "not_filmed", None
        elif o is None:
            kind, found = "missing", None
        elif o.product_id == s.product_id:
            kind, found = "ok", o.product_id
        elif dept and o.product_id in allowed and dept not in allowed[o.product_id]:
            kind, found = "wrong_department", o.product_id
        else:
            kind, found = "misplaced", o.product_id
        out.append(FacingCheck(kind, s.side_id, s.level, s.start_m, s.end_m, s.position, s.product_id, found, dept))
    return out, warnings


def compliance_document(checks: Sequence[FacingCheck], warnings: Sequence[str], **inputs: str) -> dict[str, Any]:
    """``compliance.json``: per-department and total counts and percentages, and every facing not ok."""

    def counts(items: Sequence[FacingCheck]) -> dict[str, Any]:
        c: dict[str, Any] = {k: sum(1 for x in items if x.kind == k) for k in KINDS}
        c["planned"] = len(items)
        checked = len(items) - c["not_filmed"]
        c["checked"] = checked
        c["compliance_pct"] = round(100.0 * c["ok"] / checked, 2) if checked else None
        return c

    depts = sorted({c.department_id for c in checks})
    return {
        "version": VERSION,
        "inputs": dict(inputs),
        "summary": counts(checks),
        "departments": {d or "(none)": counts([c for c in checks if c.department_id == d]) for d in depts},
        "issues": [
            {"kind": c.kind, "side_id": c.side_id, "level": c.level, "start_m": round(c.start_m, 4),
             "end_m": round(c.end_m, 4), "position": [round(v, 4) for v in c.position],
             "planned_product_id": c.planned, "found_product_id": c.found, "department_id": c.department_id}
            for c in checks if c.kind not in ("ok", "not_filmed")
        ],
        "warnings": list(warnings),
    }  # fmt: skip
