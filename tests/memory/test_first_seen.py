"""Never confirmed is not changed, and facings at a row's end are judged by the frames (small worlds)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace

from retailmap.memory.changes import ChangeParams, compare
from retailmap.memory.confidence import ConfidenceParams, Slot, StoreState, fold_run
from retailmap.memory.gap_evidence import NotSeen
from retailmap.memory.gaps import Gap
from retailmap.memory.run_docs import ObjectRecord, SideRecord, SpanRecord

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
    """A judge that finds every candidate ``verdict`` (``empty`` or ``stocked``), recording what it was asked."""
    asked: list[Slot] = []

    def look(
        cands: list[tuple[Slot, str]], _shift: Mapping[int, float], _tol: float
    ) -> tuple[list[Gap], list[NotSeen]]:
        asked.extend(s for s, _b in cands)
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
    look = _look_all("stocked")
    _d, _m, gaps, _n, _t, _u, not_seen, _f = compare(prior, SIDES, spans, latest, params, cp, look=look)  # type: ignore[arg-type]
    assert gaps == [] and sorted(round(n.slot.start_m, 2) for n in not_seen if n.slot.level == 1) == [0.6, 0.7, 0.8]
