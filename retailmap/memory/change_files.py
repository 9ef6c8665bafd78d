"""The change report's files: ``changes.json`` (typed, versioned), ``changes.csv`` and ``change_map.png``.

``changes.json``, version 1 (metres; ``side_id`` and ``*_m`` as in ``departments.json``; ``position`` map
metres)::

    {"version": 1, "store": NAME, "run": {"seq", "run_id"}, "compared_with_runs": [seq, ...],
     "summary": {"department_changes", "products_moved", "gaps", "new_products", "possible_moves",
                 "not_seen_facings", "first_seen"},
     "departments": [{"kind", "side_id", "department_id", "department_name", "start_m", "end_m", "gained_m",
                      "lost_m", "change_m", "start_position", "end_position"}],
     "products_moved": [{"product_id", "name", "side_id", "level", "start_m", "end_m", "position", "probability",
                         "replaced_product_id", "evidence": "exchange",
                         "from": {"side_id", "level", "start_m", "end_m", "position"} | null}],
     "possible_moves": [... the same, "evidence": "emptied" (the place it left is a gap) | "none"],
     "gaps": [{"side_id", "level", "start_m", "end_m", "position", "expected_product_id", "name", "facings",
               "basis": "confirmed" | "detected" | "planogram",
               "evidence": {"frames_in_view", "clear_views", "edge_fraction", "verdict"} | null}],
     "new_products": [{"product_id", "name", "reason", "probability", "side_id", "level", "start_m", "end_m",
                       "position"}],
     "not_filmed": [{"side_id", "start_m", "end_m", "start_position", "end_position"}],
     "first_seen": [{"kind": "department" | "product", "side_id", "level" | null, "start_m", "end_m", "id",
                     "name", "start_position", "end_position"}],
     "not_seen": [{"side_id", "level", "start_m", "end_m", "facings", "start_position", "end_position"}
                  + for a single facing {"position", "expected_product_id", "name", "basis", "reason",
                  "evidence"}],
     "gap_tolerance": {"position_noise_m": float | null, "matched_objects", "tolerance_m"},
     "warnings": [...]}

``products_moved`` are the moves the run corroborates where the product came from (the replaced product is
there now: an exchange); ``possible_moves`` are products seen at another product's place without that, which
are as often misread neighbours as real moves: a hint to check, not a change
(:mod:`retailmap.memory.changes`).

``not_filmed`` lists the stretches of confirmed departments the latest run did not film (whole sides
included): nothing there was compared. ``not_seen`` lists rows of confirmed facings on one level the latest
run filmed but saw none of (the movable box in front, a level filmed late): not judged as gaps; and single
candidate gaps the run's frames did not show empty (``reason`` ``stocked``: packaging seen there, ``hidden``:
no clear view, ``no_frames``: the upload is gone; :mod:`retailmap.memory.gap_evidence`) or showed bare but
bare in the run that confirmed the facing too (``bare_before``: never stocked, that run's detection a phantom;
:mod:`retailmap.memory.phantoms`): check them.
``first_seen`` lists what no earlier run confirmed and the latest run saw: department stretches beyond the
confirmed ones, products new to the store outside the stretch the confirmed slots cover on their level. They
are not changes (not filmed before: nothing to compare with) and are drawn quietly on the map.
``gaps`` are the facings the frames showed empty, ``basis`` ``confirmed`` (a slot earlier runs confirmed),
``detected`` (one the latest run recognized there although its frames show the shelf back and the confirming
run's the pack) or ``planogram`` (planned there, never confirmed).
``gap_tolerance`` is the latest run's measured position noise and the tolerance gaps were judged with
(:mod:`retailmap.memory.gaps`).

``change_map.png`` is drawn by :mod:`retailmap.memory.change_map`.

``changes.csv`` has one row per item: ``type, kind, side_id, level, start_m, end_m, x, y, id, detail``.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import Any, NotRequired, TypedDict

from .change_report import ChangeReport
from .confidence import Slot
from .shelf_view import FacingView

VERSION = 1
GAP_BGR = (0, 0, 230)
MOVE_BGR = (160, 0, 160)
NEW_BGR = (0, 140, 255)
SIDE_BGR = (170, 170, 170)
NOT_FILMED_BGR = (60, 60, 60)


class ChangesDocument(TypedDict):
    """The ``changes.json`` schema (module docstring)."""

    version: int
    store: str
    run: dict[str, int]
    compared_with_runs: list[int]
    summary: dict[str, int]
    departments: list[dict[str, Any]]
    products_moved: list[dict[str, Any]]
    possible_moves: list[dict[str, Any]]
    gaps: list[dict[str, Any]]
    new_products: list[dict[str, Any]]
    not_filmed: list[dict[str, Any]]
    first_seen: NotRequired[list[dict[str, Any]]]
    not_seen: list[dict[str, Any]]
    gap_tolerance: dict[str, Any]
    warnings: list[str]


def _r(v: float) -> float:
    return round(float(v), 4)


def _xy(p: tuple[float, float]) -> list[float]:
    return [_r(p[0]), _r(p[1])]


def _place(s: Slot) -> dict[str, Any]:
    return {"side_id": s.side_id, "level": s.level, "start_m": _r(s.start_m), "end_m": _r(s.end_m),
            "position": _xy(s.position)}  # fmt: skip


def _view(v: FacingView | None) -> dict[str, Any] | None:
    """What the run's frames showed of a facing (:class:`~retailmap.memory.shelf_view.FacingView`)."""
    if v is None:
        return None
    ef = None if v.edge_fraction is None else round(v.edge_fraction, 4)
    return {"frames_in_view": v.in_view, "clear_views": v.clear, "edge_fraction": ef, "verdict": v.verdict}


def changes_document(
    report: ChangeReport, department_names: dict[str, str], product_names: dict[str, str]
) -> ChangesDocument:
    """The ``changes.json`` document of a report."""
    sides = {s.side_id: s for s in report.sides}
    deps = []
    for c in report.departments:
        side = sides.get(c.side_id)
        deps.append(
            {"kind": c.kind, "side_id": c.side_id, "department_id": c.department_id,
             "department_name": department_names.get(c.department_id, c.department_id), "start_m": _r(c.start_m),
             "end_m": _r(c.end_m), "gained_m": _r(c.gained_m), "lost_m": _r(c.lost_m), "change_m": _r(c.change_m),
             "start_position": None if side is None else _xy(side.point(c.start_m)),
             "end_position": None if side is None else _xy(side.point(c.end_m))}
        )  # fmt: skip
    all_moves = [
        {"product_id": m.product_id, "name": product_names.get(m.product_id, m.product_id), "side_id": m.to.side_id,
         "level": m.to.level, "start_m": _r(m.to.start_m), "end_m": _r(m.to.end_m), "position": _xy(m.to.position),
         "probability": _r(m.to.probability), "replaced_product_id": m.replaced_id, "evidence": m.evidence,
         "from": None if m.origin is None else _place(m.origin)}
        for m in report.moves
    ]  # fmt: skip
    moves = [m for m in all_moves if m["evidence"] == "exchange"]
    possible = [m for m in all_moves if m["evidence"] != "exchange"]
    gaps = [
        {**_place(g.slot), "expected_product_id": g.slot.product_id,
         "name": product_names.get(g.slot.product_id, g.slot.product_id), "facings": 1, "basis": g.basis,
         "evidence": _view(g.view)}
        for g in report.gaps
    ]  # fmt: skip
    tol = report.gap_tolerance
    holes = [
        {"side_id": side, "start_m": _r(a), "end_m": _r(b),
         "start_position": None if side not in sides else _xy(sides[side].point(a)),
         "end_position": None if side not in sides else _xy(sides[side].point(b))}
        for side, a, b in report.not_filmed
    ]  # fmt: skip
    unseen: list[dict[str, Any]] = [
        {"side_id": u.side_id, "level": u.level, "start_m": _r(u.start_m), "end_m": _r(u.end_m), "facings": u.facings,
         "start_position": None if u.side_id not in sides else _xy(sides[u.side_id].point(u.start_m)),
         "end_position": None if u.side_id not in sides else _xy(sides[u.side_id].point(u.end_m))}
        for u in report.unseen
    ]  # fmt: skip
    for n in report.not_seen:
        side = sides.get(n.slot.side_id)
        unseen.append(
            {"side_id": n.slot.side_id, "level": n.slot.level, "start_m": _r(n.slot.start_m),
             "end_m": _r(n.slot.end_m), "facings": 1,
             "start_position": None if side is None else _xy(side.point(n.slot.start_m)),
             "end_position": None if side is None else _xy(side.point(n.slot.end_m)),
             "position": _xy(n.slot.position), "expected_product_id": n.slot.product_id,
             "name": product_names.get(n.slot.product_id, n.slot.product_id), "basis": n.basis,
             "reason": n.reason, "evidence": _view(n.view)}
        )  # fmt: skip
    new = [
        {"product_id": n.obj.product_id, "name": product_names.get(n.obj.product_id, n.obj.product_id),
         "reason": n.reason, "probability": _r(n.obj.probability), "side_id": n.obj.side_id, "level": n.obj.level,
         "start_m": _r(n.obj.start_m), "end_m": _r(n.obj.end_m), "position": _xy(n.obj.position)}
        for n in report.new_products
    ]  # fmt: skip
    first = [
        {"kind": f.kind, "side_id": f.side_id, "level": f.level, "start_m": _r(f.start_m), "end_m": _r(f.end_m),
         "id": f.label,
         "name": (department_names if f.kind == "department" else product_names).get(f.label, f.label),
         "start_position": None if f.side_id not in sides else _xy(sides[f.side_id].point(f.start_m)),
         "end_position": None if f.side_id not in sides else _xy(sides[f.side_id].point(f.end_m))}
        for f in report.first_seen
    ]  # fmt: skip
    return {
        "version": VERSION,
        "store": report.store,
        "run": {"seq": report.run_seq, "run_id": report.run_id},
        "compared_with_runs": list(report.base_seqs),
        "summary": {
            "department_changes": len(deps),
            "products_moved": len(moves),
            "gaps": len(gaps),
            "new_products": len(new),
            "possible_moves": len(possible),
            "not_seen_facings": len(report.not_seen),
            "first_seen": len(first),
        },
        "departments": deps,
        "products_moved": moves,
        "possible_moves": possible,
        "gaps": gaps,
        "new_products": new,
        "not_filmed": holes,
        "first_seen": first,
        "not_seen": unseen,
        "gap_tolerance": {
            "position_noise_m": None if tol is None or tol.noise_m is None else _r(tol.noise_m),
            "matched_objects": 0 if tol is None else tol.pairs,
            "tolerance_m": None if tol is None else _r(tol.tolerance_m),
        },
        "warnings": list(report.warnings),
    }


def write_changes_csv(doc: ChangesDocument, path: Path) -> Path:
    """One row per change: ``type, kind, side_id, level, start_m, end_m, x, y, id, detail``."""
    with path.open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(["type", "kind", "side_id", "level", "start_m", "end_m", "x", "y", "id", "detail"])
        for d in doc["departments"]:
            x, y = d["start_position"] or ("", "")
            w.writerow(["department", d["kind"], d["side_id"], "", d["start_m"], d["end_m"], x, y, d["department_id"],
                        f"{d['change_m']:+.2f} m (gained {d['gained_m']:.2f}, lost {d['lost_m']:.2f})"])  # fmt: skip
        for kind, items in (("moved", doc["products_moved"]), ("possibly_moved", doc["possible_moves"])):
            for m in items:
                src = m["from"]
                detail = f"replaced {m['replaced_product_id']}" + (
                    "" if src is None
                    else f"; was on side {src['side_id']} level {src['level']} at {src['start_m']:.2f} m"
                ) + f"; evidence {m['evidence']}; p = {m['probability']:.2f}"  # fmt: skip
                w.writerow(["product", kind, m["side_id"], m["level"], m["start_m"], m["end_m"], *m["position"],
                            m["product_id"], detail])  # fmt: skip
        for g in doc["gaps"]:
            w.writerow(["gap", "out_of_stock", g["side_id"], g["level"], g["start_m"], g["end_m"], *g["position"],
                        g["expected_product_id"], f"{g['facings']} facing(s) empty"])  # fmt: skip
        for u in doc["not_seen"]:
            if "reason" in u:  # a facing (rows of facings not seen are warnings)
                ev = u["evidence"] or {}
                w.writerow(["not_seen", u["reason"], u["side_id"], u["level"], u["start_m"], u["end_m"],
                            *u["position"], u["expected_product_id"],
                            f"{u['basis']}; clear views {ev.get('clear_views', 0)}, edge share "
                            f"{ev.get('edge_fraction')}: check it"])  # fmt: skip
        for n in doc["new_products"]:
            w.writerow(["product", n["reason"], n["side_id"], n["level"], n["start_m"], n["end_m"], *n["position"],
                        n["product_id"], f"p = {n['probability']:.2f}"])  # fmt: skip
        for f in doc.get("first_seen", []):
            x, y = f["start_position"] or ("", "")
            w.writerow(["first_seen", f["kind"], f["side_id"], "" if f["level"] is None else f["level"], f["start_m"],
                        f["end_m"], x, y, f["id"], "no earlier run confirmed it: not a change"])  # fmt: skip
    return path


def write_changes_json(doc: ChangesDocument, path: Path) -> Path:
    """Write ``changes.json``."""
    path.write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
    return path
