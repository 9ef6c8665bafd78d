"""Product moves: an exchange confirms a move, one unsure read does not, a neighbour still in place is no move."""

from __future__ import annotations

from retailmap.memory.confidence import Slot, StoreState
from retailmap.memory.diff import DepartmentChange
from retailmap.memory.moves import find_moves
from retailmap.memory.run_docs import ObjectRecord

KW = {"unsure_probability": 0.2, "min_move_probability": 0.5, "min_move_m": 0.3}


def _slot(n: int, side: int, a: float, product: str) -> Slot:
    return Slot(n, side, 0, a, a + 0.2, (a + 0.1, float(side)), product, 3, 0.9, 1)


def _obj(n: int, side: int, a: float, product: str, p: float = 0.9) -> ObjectRecord:
    return ObjectRecord(n, side, 0, a, a + 0.2, (a + 0.1, float(side)), product, p, 4, ((product, p),))


def _state() -> StoreState:
    # side 0 holds A then B; side 1 holds C
    slots = [_slot(0, 0, 0.0, "A"), _slot(1, 0, 1.0, "B"), _slot(2, 1, 0.0, "C")]
    return StoreState(slots={s.slot: s for s in slots})


def test_exchange_is_confirmed_both_ways() -> None:
    """A and C swapped places: each read is corroborated where the product left, so both moves are confirmed."""
    matched = {0: _obj(10, 0, 0.0, "C", 0.3), 1: _obj(11, 0, 1.0, "B"), 2: _obj(12, 1, 0.0, "A", 0.3)}
    moves = find_moves(_state(), matched, {}, [], set(), **KW)
    assert {(m.product_id, m.replaced_id, m.evidence) for m in moves} == {
        ("C", "A", "exchange"),
        ("A", "C", "exchange"),
    }
    assert all(m.confirmed for m in moves)
    assert {m.origin.slot for m in moves if m.origin is not None} == {0, 2}


def test_one_unsure_read_is_no_move_and_a_sure_one_is_only_possible() -> None:
    """C read at A's place while C is not seen at home: below min_move_probability nothing, above it possible."""
    unsure = {0: _obj(10, 0, 0.0, "C", 0.4), 1: _obj(11, 0, 1.0, "B")}
    assert find_moves(_state(), unsure, {}, [], set(), **KW) == []
    sure = {0: _obj(10, 0, 0.0, "C", 0.8), 1: _obj(11, 0, 1.0, "B")}
    (move,) = find_moves(_state(), sure, {}, [], set(), **KW)
    assert (move.evidence, move.confirmed) == ("none", False)
    emptied = find_moves(_state(), sure, {}, [], {2}, **KW)
    assert [m.evidence for m in emptied] == ["emptied"]


def test_product_still_at_home_and_changed_stretch_are_not_moves() -> None:
    """B read at A's place while B is still seen at its own slot is a misread neighbour; a changed stretch is
    the department report's, not a move; a read within min_move_m of the slot it left is no move either."""
    neighbour = {0: _obj(10, 0, 0.0, "B"), 1: _obj(11, 0, 1.0, "B")}
    assert find_moves(_state(), neighbour, {}, [], set(), **KW) == []
    swap = {0: _obj(10, 0, 0.0, "C", 0.3), 2: _obj(12, 1, 0.0, "A", 0.3)}
    changed = [DepartmentChange("moved", 1, "x", 0.0, 0.5, 0.5, 0.5)]
    assert [m.product_id for m in find_moves(_state(), swap, {}, changed, set(), **KW)] == ["C"]
    near = StoreState(slots={0: _slot(0, 0, 0.0, "A"), 1: _slot(1, 0, 0.25, "B")})
    close = {1: _obj(11, 0, 0.25, "A"), 0: _obj(10, 0, 0.0, "B", 0.3)}
    assert find_moves(near, close, {}, [], set(), **{**KW, "min_move_m": 0.3}) == []


def _tied(n: int, side: int, a: float, product: str, other: str, p: float, q: float) -> ObjectRecord:
    return ObjectRecord(n, side, 0, a, a + 0.2, (a + 0.1, float(side)), product, p, 4, ((product, p), (other, q)))


def test_exchange_of_two_tied_reads_is_no_move() -> None:
    """Seed 46's unchanged store: each place read as the other lookalike at 0.35 / 0.33 and 0.333 / 0.332 (both
    margins under 0.1): nothing is reported. One read clearly ahead (seed 31: 0.41 vs 0.20) confirms both."""
    tied = {0: _tied(10, 0, 0.0, "C", "A", 0.347, 0.334), 2: _tied(12, 1, 0.0, "A", "C", 0.333, 0.332)}
    assert find_moves(_state(), tied, {}, [], set(), **KW) == []
    one_sure = {0: _tied(10, 0, 0.0, "C", "A", 0.268, 0.256), 2: _tied(12, 1, 0.0, "A", "C", 0.408, 0.204)}
    moves = find_moves(_state(), one_sure, {}, [], set(), **KW)
    assert {(m.product_id, m.evidence) for m in moves} == {("C", "exchange"), ("A", "exchange")}
    # the margin is a parameter: with none required the tied reads are an exchange again
    assert len(find_moves(_state(), tied, {}, [], set(), **KW, min_margin=0.0)) == 2
