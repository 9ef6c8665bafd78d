"""Gap candidates on small worlds: the facing's own parts, the start of a row like its end (symmetry)."""

from __future__ import annotations

import pytest

from retailmap.memory.confidence import Slot, StoreState
from retailmap.memory.gaps import GapParams, find_gaps, own_parts
from retailmap.memory.run_docs import ObjectRecord, SpanRecord

# seeds 45 and 46: confirmed neighbours overlapping by 2.3-2.9 cm, more than twice the 1.0-1.3 cm tolerance
WIDTH, OVERLAP = 0.295, 0.026


def _row(n: int) -> list[Slot]:
    """``n`` facings of one level, each overlapping the next by ``OVERLAP`` (estimates, as confirmed)."""
    out = []
    for i in range(n):
        a = 0.03 + i * (WIDTH - OVERLAP)
        out.append(Slot(i, 0, 0, a, a + WIDTH, (a, 0.0), f"p{i:04d}", 2, 0.5, 1))
    return out


def _seen(slots: list[Slot], skip: int) -> list[ObjectRecord]:
    """The run sees every facing but ``skip`` where it was confirmed, plus one object on another level
    so the filmed stretch of the side reaches its start."""
    objs = [
        ObjectRecord(100 + s.slot, 0, 0, s.start_m, s.end_m, s.position, s.product_id, 0.6, 3)
        for s in slots
        if s.slot != skip
    ]
    return [*objs, ObjectRecord(99, 0, 1, 0.0, 0.2, (0.1, 0.0), "q0000", 0.6, 3)]


def _gaps(slots: list[Slot], objects: list[ObjectRecord]) -> tuple[list[int], list[int]]:
    prior = StoreState(slots={s.slot: s for s in slots})
    spans = [SpanRecord(0, 0.0, 2.0, "cereal")]
    matched = {o.object_id - 100: o for o in objects if o.object_id >= 100}
    gaps, _tol, unseen, ends = find_gaps(prior, spans, objects, matched, {}, [], GapParams())
    assert not unseen
    return [g.slot.slot for g in gaps], [s.slot for s in ends]


@pytest.mark.parametrize("skip", [0, 2, 5])
def test_emptied_facing_between_overlapping_neighbours_is_a_candidate(skip: int) -> None:
    """The first facing of a row (seed 45 p0009), one inside it (seed 46 p0003) and the last one are judged
    alike: the neighbours' overlap with their estimates is no evidence that the facing is there."""
    slots = _row(6)
    gaps, ends = _gaps(slots, _seen(slots, skip))
    assert skip in gaps + ends
    assert set(gaps + ends) == {skip}


def test_facing_half_covered_by_an_unrecognized_object_is_not_a_candidate() -> None:
    """Measured on its own parts, a facing that an object of another product covers is still not free."""
    slots = _row(4)
    objs = _seen(slots, 1)
    s = slots[1]
    objs.append(ObjectRecord(50, 0, 0, s.start_m + 0.05, s.end_m - 0.05, s.position, "x9999", 0.6, 3))
    gaps, ends = _gaps(slots, objs)
    assert 1 not in gaps + ends


def test_own_parts_remove_the_neighbours_overlap() -> None:
    slots = _row(3)
    parts = own_parts(slots[1], slots)
    assert len(parts) == 1
    lo, hi = parts[0]
    assert lo == pytest.approx(slots[0].end_m) and hi == pytest.approx(slots[2].start_m)
    assert own_parts(slots[0], slots)[0][0] == pytest.approx(slots[0].start_m)
    # shifted with the run's shift along the side
    assert own_parts(slots[1], slots, 0.1)[0][0] == pytest.approx(slots[0].end_m + 0.1)
