"""Score a change report against the simulator's truth of a revisit (``truth.json`` ``changes``).

Sides of the run and of the truth are matched by geometry, as :mod:`retailmap.evaluate` does: a run side lies
on the truth face whose line it runs along (same direction, within ``side_match_m``); positions along it are
re-measured from the truth face's start.

- A reported **department change** is right when a true change of the same department on the same face
  overlaps it; precision = right reports / reports, recall = true changes overlapped by a right report / true
  changes. A true change at least half of whose stretch lies on stretches the report lists as first seen (no
  earlier run confirmed a department there) cannot be noticed: ``department_changes_true_never_seen`` counts
  them; ``department_change_recall_pct`` still counts them as missed, ``department_change_recall_seen_pct`` is
  the recall over the others.
- A reported **gap** is right when a facing emptied in truth lies on the same level within half its width plus
  ``gap_match_m`` of it (likewise for **products moved**, matched on product and place: ``product_move_*`` the
  confirmed moves, ``any_move_*`` confirmed and possible ones together).

Percentages are ``null`` when their denominator is zero (nothing reported / nothing to find).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..documents.truth import TruthDocument, TruthSide
from ..errors import TruthError
from .change_files import ChangesDocument
from .run_docs import SideRecord

SIDE_MATCH_M = 0.35
GAP_MATCH_M = 0.10


def _truth_face(side: SideRecord, faces: Sequence[TruthSide]) -> tuple[TruthSide, float, float] | None:
    """The truth face a run side lies on, and the along-face positions of the run side's two ends."""
    a, b = np.array(side.start), np.array(side.end)
    u = (b - a) / max(float(np.hypot(*(b - a))), 1e-12)
    mid = (a + b) / 2
    best, best_d = None, math.inf
    for f in faces:
        fa, fb = np.array(f["face_start"], float), np.array(f["face_end"], float)
        length = float(np.hypot(*(fb - fa)))
        fu = (fb - fa) / max(length, 1e-12)
        if float(u @ fu) < math.cos(math.radians(20)):
            continue
        along = float((mid - fa) @ fu)
        off = abs(float((mid - fa)[0] * fu[1] - (mid - fa)[1] * fu[0]))
        if -SIDE_MATCH_M <= along <= length + SIDE_MATCH_M and off < SIDE_MATCH_M and off < best_d:
            best, best_d = (f, float((a - fa) @ fu), float((b - fa) @ fu)), off
    return best


def _pct(num: int, den: int) -> float | None:
    return None if den == 0 else round(100.0 * num / den, 2)


def _overlap(a0: float, a1: float, b0: float, b1: float) -> float:
    return min(a1, b1) - max(a0, b0)


def _close(p: Sequence[float], q: dict[str, Any], level: int) -> bool:
    if int(q["level"]) != level:
        return False
    half = (float(q["end_m"]) - float(q["start_m"])) / 2
    return math.hypot(p[0] - q["position"][0], p[1] - q["position"][1]) <= half + GAP_MATCH_M


def change_metrics(doc: ChangesDocument, sides: Sequence[SideRecord], truth: TruthDocument) -> dict[str, Any]:
    """Precision and recall of department changes, gaps and moved products against ``truth["changes"]``.

    Raises
    ------
    TruthError
        If the truth has no ``changes`` section (it is not a revisit's truth).
    """
    ch = truth.get("changes")
    if not isinstance(ch, dict):
        raise TruthError("truth has no 'changes' section (write it with `retailmap simulate --revisit`)")
    by_id = {s.side_id: s for s in sides}
    placed = {}
    for sid, s in by_id.items():
        m = _truth_face(s, truth["sides"])
        if m is not None:
            placed[sid] = m
    true_deps = ch["departments"]
    hit_true: set[int] = set()
    right = 0
    for d in doc["departments"]:
        m = placed.get(d["side_id"])
        if m is None:
            continue
        face, s0, s1 = m
        scale = (s1 - s0) / max(by_id[d["side_id"]].length_m, 1e-12)
        a, b = sorted((s0 + scale * d["start_m"], s0 + scale * d["end_m"]))
        hits = [
            i for i, t in enumerate(true_deps)
            if t["side_id"] == face["id"] and t["department_id"] == d["department_id"]
            and _overlap(a, b, t["start_m"], t["end_m"]) > 0.1
        ]  # fmt: skip
        if hits:
            right += 1
            hit_true.update(hits)
    first: dict[int, list[tuple[float, float]]] = {}  # truth face id -> first-seen stretches on it
    for f in doc.get("first_seen", []):
        m = placed.get(f["side_id"])
        if f["kind"] != "department" or m is None:
            continue
        face, s0, s1 = m
        scale = (s1 - s0) / max(by_id[f["side_id"]].length_m, 1e-12)
        a, b = sorted((s0 + scale * f["start_m"], s0 + scale * f["end_m"]))
        first.setdefault(face["id"], []).append((a, b))
    never = {
        i for i, t in enumerate(true_deps)
        if sum(max(0.0, _overlap(a, b, t["start_m"], t["end_m"])) for a, b in first.get(t["side_id"], []))
        >= 0.5 * (t["end_m"] - t["start_m"])
    }  # fmt: skip
    gaps_true = ch["emptied"]
    g_right = sum(any(_close(g["position"], t, g["level"]) for t in gaps_true) for g in doc["gaps"])
    g_found = sum(any(_close(g["position"], t, g["level"]) for g in doc["gaps"]) for t in gaps_true)
    facings = [u for u in doc["not_seen"] if "reason" in u]
    missed = [t for t in gaps_true if not any(_close(g["position"], t, g["level"]) for g in doc["gaps"])]
    # true gaps the report missed but listed to check, by why the frames did not show them empty
    listed = {r: sum(any(u["reason"] == r and _close(u["position"], t, u["level"]) for u in facings) for t in missed)
              for r in ("stocked", "hidden", "no_frames")}  # fmt: skip
    mv_true = ch["products_moved"]

    def mv_match(m: dict[str, Any], t: dict[str, Any]) -> bool:
        return bool(m["product_id"] == t["product_id"] and _close(m["position"], t, m["level"]))

    def n_right(reported: list[dict[str, Any]]) -> int:
        return sum(any(mv_match(m, t) for t in mv_true) for m in reported)

    def n_found(reported: list[dict[str, Any]]) -> int:
        return sum(any(mv_match(m, t) for m in reported) for t in mv_true)

    confirmed, possible = doc["products_moved"], doc.get("possible_moves", [])
    return {
        "department_changes_reported": len(doc["departments"]),
        "department_changes_true": len(true_deps),
        "department_change_precision_pct": _pct(right, len(doc["departments"])),
        "department_change_recall_pct": _pct(len(hit_true), len(true_deps)),
        "department_changes_true_never_seen": len(never),
        "department_change_recall_seen_pct": _pct(len(hit_true - never), len(true_deps) - len(never)),
        "gaps_reported": len(doc["gaps"]),
        "gaps_true": len(gaps_true),
        "gap_precision_pct": _pct(g_right, len(doc["gaps"])),
        "gap_recall_pct": _pct(g_found, len(gaps_true)),
        "not_seen_facings_reported": len(facings),
        "true_gaps_listed_hidden": listed["hidden"] + listed["no_frames"],
        "true_gaps_listed_stocked": listed["stocked"],
        "products_moved_reported": len(doc["products_moved"]),
        "products_moved_true": len(mv_true),
        "products_moved_right": n_right(confirmed),
        "product_move_precision_pct": _pct(n_right(confirmed), len(confirmed)),
        "product_move_recall_pct": _pct(n_found(confirmed), len(mv_true)),
        "possible_moves_reported": len(possible),
        "possible_moves_right": n_right(possible),
        "any_move_precision_pct": _pct(n_right(confirmed + possible), len(confirmed + possible)),
        "any_move_recall_pct": _pct(n_found(confirmed + possible), len(mv_true)),
        "sides_matched_to_truth": len(placed),
    }
