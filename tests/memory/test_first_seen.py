"""Never confirmed is not changed, and facings at a row's end are judged by the frames (small worlds)."""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path
from typing import Any

from retailmap.cli import main
from retailmap.documents.truth import dumps_truth
from retailmap.memory.changes import ChangeParams, compare
from retailmap.memory.confidence import ConfidenceParams, Slot, StoreState, fold_run
from retailmap.memory.gap_evidence import NotSeen
from retailmap.memory.gaps import Gap
from retailmap.memory.run_docs import ObjectRecord, SideRecord, SpanRecord
from retailmap.sim.revisit import revisit_store
from retailmap.sim.truth import truth_document

from .synth import detections_only, write_synthetic_run

SIDE = SideRecord(0, 0, (0.0, 0.0), (2.7, 0.0), 2.7)
SIDES = (SIDE,)


def _row(level: int, a: float, b: float, pid: str, first_id: int, width: float = 0.1) -> list[ObjectRecord]:
    """Facings of ``pid`` of ``width`` from ``a`` to ``b`` on ``level`` of the side, numbered from ``first_id``."""
    n = round((b - a) / width)
    return [
        ObjectRecord(first_id + k, 0, level, a + k * width, a + (k + 1) * width,
                     SIDE.point(a + (k + 0.5) * width), pid, 0.9, 3)
        for k in range(n)
    ]  # fmt: skip


def _prior(spans: tuple[SpanRecord, ...], objects: list[ObjectRecord]) -> StoreState:
    state, _ = fold_run(StoreState(), 1, SIDES, spans, tuple(objects))
    return state


def test_department_beyond_the_confirmed_stretch_is_first_seen_not_grown() -> None:
    """The base run segmented only the first section of the side (the box blocked the rest): the latest run's
    departments past it are first seen, while a real change on the confirmed section is still reported."""
    base = _row(0, 0.0, 0.9, "a1", 0)
    prior = _prior((SpanRecord(0, 0.0, 0.9, "A"),), base)
    same = (SpanRecord(0, 0.0, 0.9, "A"), SpanRecord(0, 0.9, 2.7, "B"))
    objects = tuple(_row(0, 0.0, 0.9, "a1", 0) + _row(0, 0.9, 2.7, "b1", 100))
    depts, _m, _g, new, _t, _u, _n, first = compare(prior, SIDES, same, objects, ChangeParams(), ConfidenceParams())
    assert depts == [] and new == []
    assert [(f.kind, f.label, round(f.start_m, 2), round(f.end_m, 2)) for f in first if f.kind == "department"] == [
        ("department", "B", 0.9, 2.7)
    ]
    # products of "B" are new to the store but lie where no run confirmed a slot: first seen too
    assert {f.label for f in first if f.kind == "product"} == {"b1"}
    swapped = (SpanRecord(0, 0.0, 0.9, "C"), SpanRecord(0, 0.9, 2.7, "B"))
    depts, *_rest = compare(prior, SIDES, swapped, objects, ChangeParams(), ConfidenceParams())
    assert {(c.department_id, c.kind) for c in depts} == {("A", "removed"), ("C", "added")}
    assert all(c.end_m <= 0.9 + 1e-9 for c in depts)


def test_side_never_segmented_is_first_seen_and_confirmed_stretch_not_filmed_is_not_shrunk() -> None:
    """A side the base run segmented nothing on gives no change at all; a confirmed stretch the latest run did
    not segment is not filmed (unchanged), not a department that shrank."""
    depts, *_r, first = compare(
        StoreState(), SIDES, (SpanRecord(0, 0.0, 2.7, "A"),), (), ChangeParams(), ConfidenceParams()
    )
    assert depts == [] and [(f.label, f.start_m, f.end_m) for f in first] == [("A", 0.0, 2.7)]
    prior = _prior((SpanRecord(0, 0.0, 2.7, "A"),), _row(0, 0.0, 2.7, "a1", 0))
    part = (SpanRecord(0, 0.0, 0.9, "A"),)
    depts, *_r, first = compare(prior, SIDES, part, tuple(_row(0, 0.0, 0.9, "a1", 0)), ChangeParams(),
                                ConfidenceParams())  # fmt: skip
    assert depts == [] and first == []


def _look_all(verdict: str) -> object:
    """A judge that finds every candidate ``verdict`` (``empty`` or ``stocked``), recording what it was asked;
    facings the run detected (basis ``detected``) it finds stocked, as the frames of a real pack are."""
    asked: list[tuple[Slot, str]] = []

    def look(
        cands: list[tuple[Slot, str]], _shift: Mapping[int, float], _tol: float
    ) -> tuple[list[Gap], list[NotSeen]]:
        asked.extend(cands)
        cands = [(s, b) for s, b in cands if b != "detected"]  # seen and stocked: neither gap nor listed
        if verdict == "empty":
            return [Gap(s, b) for s, b in cands], []
        return [], [NotSeen(s, b, "stocked", None) for s, b in cands]

    look.asked = asked  # type: ignore[attr-defined]
    return look


def test_facings_at_a_rows_end_are_judged_by_the_frames() -> None:
    """Level 1's last three facings are not detected (two emptied, then the row's end), level 0 is seen to the
    side's end: on detections alone none is a gap (the edge margin and the neighbour rule drop them); with the
    frames every one is a candidate, a gap where the frames show the shelf back, listed to check otherwise."""
    spans = (SpanRecord(0, 0.0, 0.9, "A"),)
    level0 = _row(0, 0.0, 0.9, "a0", 0)
    level1 = _row(1, 0.0, 0.9, "a1", 50)
    prior = _prior(spans, level0 + level1)
    latest = tuple([*level0[:-1], replace(level0[-1], end_m=0.86), *level1[:6]])
    params, cp = ChangeParams(), ConfidenceParams()
    _d, _m, gaps, *_r = compare(prior, SIDES, spans, latest, params, cp)
    assert [g for g in gaps if g.slot.level == 1] == []
    look = _look_all("empty")
    _d, _m, gaps, _n, _t, unseen, not_seen, _f = compare(prior, SIDES, spans, latest, params, cp, look=look)  # type: ignore[arg-type]
    ends = sorted(round(g.slot.start_m, 2) for g in gaps if g.slot.level == 1)
    assert ends == [0.6, 0.7, 0.8] and not_seen == [] and unseen == []
    # every facing the run detected is looked at too (a detection may be a phantom over bare shelf)
    detected = sorted((s.level, round(s.start_m, 2)) for s, b in look.asked if b == "detected")  # type: ignore[attr-defined]
    assert detected == sorted((o.level, round(o.start_m, 2)) for o in latest)
    look = _look_all("stocked")
    _d, _m, gaps, _n, _t, _u, not_seen, _f = compare(prior, SIDES, spans, latest, params, cp, look=look)  # type: ignore[arg-type]
    assert gaps == [] and sorted(round(n.slot.start_m, 2) for n in not_seen if n.slot.level == 1) == [0.6, 0.7, 0.8]


def test_side_the_base_run_never_segmented_is_warned_and_scored_apart(store0: dict[str, Any], tmp_path: Path) -> None:
    """The base run films a side (coverage 100 %) but segments nothing there: the revisit's changes on it are
    first seen, not reported; the report warns, and the metrics count them as true changes never seen."""
    changed, changes = revisit_store(store0["store"], None, 3)
    truth2: dict[str, Any] = json.loads(dumps_truth(truth_document(changed)))
    truth2["changes"] = changes
    (tmp_path / "truth2.json").write_text(json.dumps(truth2))
    blind = changes["departments"][0]["side_id"]
    kw = {"map_path": store0["map"], "catalog_path": store0["catalog"]}
    r1 = write_synthetic_run(store0["truth"], tmp_path / "r1", seed=1, skip_sides=(blind,), **kw)
    report = json.loads((r1 / "report.json").read_text())
    report["coverage"] = {"per_side": [{"side_id": s["id"], "filmed_fraction": 1.0} for s in store0["truth"]["sides"]]}
    (r1 / "report.json").write_text(json.dumps(report))
    r2 = write_synthetic_run(truth2, tmp_path / "r2", seed=2, **kw)
    db, out = tmp_path / "s.db", tmp_path / "changes"
    for r in (r1, r2):
        assert main(["history", "add", str(r), "--db", str(db), "--store", "s"]) == 0
    assert main(["changes", "--db", str(db), "--store", "s", "--out", str(out), "--truth",
                 str(tmp_path / "truth2.json"), "--config", str(detections_only(tmp_path))]) == 0  # fmt: skip
    doc = json.loads((out / "changes.json").read_text())
    assert all(d["side_id"] != blind for d in doc["departments"])
    assert {f["side_id"] for f in doc["first_seen"] if f["kind"] == "department"} == {blind}
    assert any(w.startswith(f"side {blind}: filmed 100 %") for w in doc["warnings"])
    m = json.loads((out / "metrics.json").read_text())
    on_blind = sum(1 for d in changes["departments"] if d["side_id"] == blind)
    assert m["department_changes_true_never_seen"] == on_blind >= 1
    assert m["department_change_recall_seen_pct"] == 100.0 and m["department_change_precision_pct"] == 100.0
    assert m["department_change_recall_pct"] < 100.0
