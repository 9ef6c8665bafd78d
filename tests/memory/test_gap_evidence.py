"""Planned facings as gap candidates: only where no run confirmed a slot, the latest run filmed, sees nothing
and no department changed."""

from __future__ import annotations

import pytest

from retailmap.memory.confidence import Slot, StoreState
from retailmap.memory.diff import DepartmentChange
from retailmap.memory.gap_evidence import plan_slot, planogram_candidates
from retailmap.memory.run_docs import ObjectRecord, SideRecord, SpanRecord
from retailmap.planogram import PlanogramRow

SIDE = SideRecord(0, 0, (3.0, 1.0), (0.0, 1.0), 3.0)


def _obj(i: int, a: float, b: float, pid: str, level: int = 0) -> ObjectRecord:
    return ObjectRecord(i, 0, level, a, b, SIDE.point((a + b) / 2), pid, 0.9, 3)


def test_planned_facings_become_candidates_only_where_nothing_holds_them() -> None:
    """A row of three facings (0.0-0.3 m): the first is confirmed, the second covered by another product's
    object, the third bare: only the third is a candidate; a department change over it, or a stretch the run
    did not segment, removes it; an object of its own product a little off its place does too."""
    row = PlanogramRow(0, 0.0, 0.3, 0, "p1", 3)
    plan = [(row, SIDE, 0.0, 0.3)]
    prior = StoreState(slots={0: Slot(0, 0, 0, 0.0, 0.1, SIDE.point(0.05), "p1", 2, 0.9, 1)})
    spans = [SpanRecord(0, 0.0, 3.0, "d")]
    objects = [_obj(1, 0.1, 0.2, "p9"), _obj(2, 0.5, 0.6, "p2")]
    got = planogram_candidates(plan, prior, spans, objects, {0: 0.0}, [], 0.01)
    assert [(round(s.start_m, 9), round(s.end_m, 9), s.product_id, s.slot) for s in got] == [(0.2, 0.3, "p1", -1)]
    assert got[0].position == pytest.approx(SIDE.point(0.25))
    moved = [DepartmentChange("moved", 0, "d", 0.1, 0.4, 0.3, 0.3)]
    assert planogram_candidates(plan, prior, spans, objects, {0: 0.0}, moved, 0.01) == []
    assert planogram_candidates(plan, prior, [SpanRecord(0, 0.5, 3.0, "d")], objects, {0: 0.0}, [], 0.01) == []
    near = [*objects, _obj(3, 0.215, 0.31, "p1")]
    assert planogram_candidates(plan, prior, spans, near, {0: 0.0}, [], 0.01) == []
    # the same facing on level 1 is not held by the level-0 objects
    up = [(PlanogramRow(0, 0.0, 0.3, 1, "p1", 3), SIDE, 0.0, 0.3)]
    assert len(planogram_candidates(up, prior, spans, objects, {0: 0.0}, [], 0.01)) == 3


def test_plan_slot_splits_a_row_into_its_facings() -> None:
    row = PlanogramRow(0, 1.0, 1.6, 1, "p3", 3)
    got = [plan_slot(row, k, SIDE, 1.0, 1.6) for k in range(3)]
    want = [(1.0, 1.2, 1), (1.2, 1.4, 1), (1.4, 1.6, 1)]
    assert [(round(s.start_m, 6), round(s.end_m, 6), s.level) for s in got] == want


def test_planned_facing_where_the_run_sees_another_department_is_not_a_candidate() -> None:
    """A planned facing of department ``d`` is a candidate where the run segmented ``d``, not where it sees ``e``
    (a swap on a stretch no earlier run confirmed: the plan no longer holds there, nothing is out of stock)."""
    row = PlanogramRow(0, 0.0, 0.3, 0, "p1", 3, "d")
    plan = [(row, SIDE, 0.0, 0.3)]
    ours = planogram_candidates(plan, StoreState(), [SpanRecord(0, 0.0, 3.0, "d")], [], {0: 0.0}, [], 0.01)
    assert len(ours) == 3
    assert planogram_candidates(plan, StoreState(), [SpanRecord(0, 0.0, 3.0, "e")], [], {0: 0.0}, [], 0.01) == []
