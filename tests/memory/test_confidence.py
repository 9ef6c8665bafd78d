"""Algorithm 2 counters across runs: confirmed and raised to the max, lowered, unchanged when not filmed, and a
label changes only at 0."""

from __future__ import annotations

import pytest

from retailmap.config import params_from_table
from retailmap.errors import ConfigError
from retailmap.memory.confidence import ConfidenceParams, StoreState, fold_run
from retailmap.memory.run_docs import ObjectRecord, SideRecord, SpanRecord

SIDES = (SideRecord(0, 0, (0.0, 0.0), (1.8, 0.0), 1.8), SideRecord(1, 0, (0.0, 1.0), (1.8, 1.0), 1.8))


def _obj(i: int, side: int, a: float, pid: str) -> ObjectRecord:
    return ObjectRecord(i, side, 0, a, a + 0.2, (a + 0.1, float(side)), pid, 0.9, 3)


def _run(labels: dict[int, str], dept: dict[int, str]) -> tuple[tuple[SpanRecord, ...], tuple[ObjectRecord, ...]]:
    """Objects at 0.1, 0.5, 0.9 m of every side in ``labels`` (their product), one department per side."""
    objs = tuple(_obj(10 * s + k, s, 0.1 + 0.4 * k, labels[s]) for s in labels for k in range(3))
    spans = tuple(SpanRecord(s, 0.0, 1.8, d) for s, d in dept.items())
    return spans, objs


def _fold(state: StoreState, n: int, labels: dict[int, str], dept: dict[int, str]) -> StoreState:
    spans, objs = _run(labels, dept)
    return fold_run(state, n, SIDES, spans, objs)[0]


def _slot_labels(state: StoreState, side: int) -> list[tuple[str, int]]:
    return [(s.product_id, s.confidence) for s in sorted(state.slots.values(), key=lambda s: s.start_m)
            if s.side_id == side]  # fmt: skip


def test_counters_follow_algorithm_2() -> None:
    """New: max; same: stays at max; other label: 2 -> 1, then changes at 0 with confidence 1; back: raised."""
    st = _fold(StoreState(), 1, {0: "a", 1: "x"}, {0: "d1", 1: "d2"})
    assert _slot_labels(st, 0) == [("a", 2)] * 3
    st = _fold(st, 2, {0: "a", 1: "x"}, {0: "d1", 1: "d2"})
    assert _slot_labels(st, 0) == [("a", 2)] * 3  # confirmed, capped at max
    st = _fold(st, 3, {0: "b", 1: "x"}, {0: "d9", 1: "d2"})
    assert _slot_labels(st, 0) == [("a", 1)] * 3  # one disagreeing run only lowers
    assert {s.department_id for s in st.stretches.values() if s.side_id == 0} == {"d1"}
    st = _fold(st, 4, {0: "b", 1: "x"}, {0: "d9", 1: "d2"})
    assert _slot_labels(st, 0) == [("b", 1)] * 3  # the second one changes the label, confidence 1
    assert {s.department_id for s in st.stretches.values() if s.side_id == 0} == {"d9"}
    st = _fold(st, 5, {0: "b", 1: "x"}, {0: "d9", 1: "d2"})
    assert _slot_labels(st, 0) == [("b", 2)] * 3


def test_not_filmed_unchanged_and_unseen_retired() -> None:
    """A side the run did not film keeps its state; a slot filmed but empty twice is retired."""
    st = _fold(StoreState(), 1, {0: "a", 1: "x"}, {0: "d1", 1: "d2"})
    before = {k: v for k, v in st.stretches.items() if k[0] == 1}
    st2 = _fold(st, 2, {0: "a"}, {0: "d1"})
    assert _slot_labels(st2, 1) == [("x", 2)] * 3
    assert {k: v for k, v in st2.stretches.items() if k[0] == 1} == before
    # side 0 filmed with its middle object missing: lowered, then retired
    spans, objs = _run({0: "a"}, {0: "d1"})
    objs = tuple(o for o in objs if o.object_id != 1)
    st3, _ = fold_run(st2, 3, SIDES, spans, objs)
    assert _slot_labels(st3, 0) == [("a", 2), ("a", 1), ("a", 2)]
    st4, events = fold_run(st3, 4, SIDES, spans, objs)
    assert _slot_labels(st4, 0) == [("a", 2), ("a", 2)]
    assert [e.kind for e in events] == ["retired"]


def test_params_from_toml_table() -> None:
    """The [confidence] table sets fields; an unknown key or a bad value is refused."""
    assert params_from_table(ConfidenceParams, {"max_confidence": 3}).max_confidence == 3
    with pytest.raises(ConfigError, match="unknown key"):
        params_from_table(ConfidenceParams, {"max_confidense": 3})
    with pytest.raises(ConfigError, match="max_confidence"):
        ConfidenceParams(max_confidence=0)
    st = StoreState()
    for n in range(1, 4):
        spans, objs = _run({0: "a"}, {0: "d"})
        st = fold_run(st, n, SIDES, spans, objs, ConfidenceParams(max_confidence=3))[0]
    assert {s.confidence for s in st.slots.values()} == {3}
