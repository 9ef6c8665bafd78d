"""Phantoms that name another product (small worlds, real camera model and frames): seed 69's emptied facings
read as a neighbour's lookalike, and seed 59's product the store never held read over bare shelf. Two drives
past one shelf face: the earlier one with packs at STOCKED and EMPTY, the latest with the pack at STOCKED only
(EMPTY then shows the shelf back)."""

from __future__ import annotations

from collections.abc import Mapping

import pytest

from retailmap.memory.changes import ChangeParams, compare
from retailmap.memory.confidence import ConfidenceParams, Slot, StoreState, fold_run
from retailmap.memory.facing_views import FreshViews
from retailmap.memory.gap_evidence import NotSeen, judge_facings
from retailmap.memory.gaps import Gap
from retailmap.memory.moves import find_moves
from retailmap.memory.phantoms import detected_candidates, own_part
from retailmap.memory.run_docs import ObjectRecord, SpanRecord
from retailmap.memory.shelf_view import ViewParams
from retailmap.upload.records import Upload

from .test_shelf_view import EMPTY, SIDE, STOCKED, Z, _upload

LEVELS = [Z, (0.48, 0.73)]
SPANS = (SpanRecord(0, 0.0, 2.7, "A"),)
FAR = (2.4, 2.6)  # a third facing, bare in both drives


@pytest.fixture(scope="module")
def latest() -> Upload:
    return _upload()


@pytest.fixture(scope="module")
def before() -> Upload:
    return _upload(packs=(STOCKED, EMPTY))


def _obj(k: int, where: tuple[float, float], pid: str, p: float = 0.9, level: int = 0) -> ObjectRecord:
    a, b = where
    return ObjectRecord(k, 0, level, a, b, SIDE.point((a + b) / 2), pid, p, 2, ((pid, p),))


def _look(now: Upload, earlier: Upload) -> object:
    """The judge ``compare`` gets: the latest run's frames, checked against the earlier run's (run 1)."""
    p = ViewParams()

    def look(cands: list[tuple[Slot, str]], shift: Mapping[int, float], tol: float) -> tuple[list[Gap], list[NotSeen]]:
        return judge_facings(cands, [SIDE], shift, tol, LEVELS, {}, lambda: (now, now.poses), p, FreshViews(p),
                             lambda _run: (FreshViews(p), lambda: (earlier, earlier.poses)), [])  # fmt: skip

    return look


def _prior(*objects: ObjectRecord) -> StoreState:
    state, _ = fold_run(StoreState(), 1, (SIDE,), SPANS, tuple(objects))
    return state


def test_an_emptied_facing_read_as_another_product_is_a_gap(latest: Upload, before: Upload) -> None:
    """Seed 69: the emptied p1 facing is read as p9 over the bare back. On detections it is no gap (the place is
    taken); the frames show the back now and the pack before: a gap, and the p9 read there is no move."""
    prior = _prior(_obj(0, STOCKED, "p0"), _obj(1, EMPTY, "p1"), _obj(2, FAR, "p9", level=1))
    run = (_obj(10, STOCKED, "p0"), _obj(11, EMPTY, "p9"))
    params, cp = ChangeParams(), ConfidenceParams()
    _d, moves, gaps, *_r = compare(prior, (SIDE,), SPANS, run, params, cp)
    assert gaps == [] and [(m.product_id, m.replaced_id) for m in moves] == [("p9", "p1")]
    _d, moves, gaps, *_r = compare(prior, (SIDE,), SPANS, run, params, cp, look=_look(latest, before))  # type: ignore[arg-type]
    assert [(g.slot.product_id, g.basis) for g in gaps] == [("p1", "detected")] and moves == []
    # the same read where the frames show a pack (a product really put there) is left alone: a possible move
    _d, moves, gaps, *_r = compare(prior, (SIDE,), SPANS, run, params, cp, look=_look(before, before))  # type: ignore[arg-type]
    assert gaps == [] and [(m.product_id, m.replaced_id) for m in moves] == [("p9", "p1")]
    # with look_at_misread off, only own-product reads are looked at (the w7 rule): the gap is missed
    off = ChangeParams(gaps=type(params.gaps)(look_at_misread=False))
    _d, _m, gaps, *_r = compare(prior, (SIDE,), SPANS, run, off, cp, look=_look(latest, before))  # type: ignore[arg-type]
    assert gaps == []


def test_detected_candidates_take_any_product_unless_told() -> None:
    prior = _prior(_obj(0, STOCKED, "p0"), _obj(1, EMPTY, "p1"))
    matched = {s.slot: _obj(20 + s.slot, (s.start_m, s.end_m), "p9" if s.product_id == "p1" else s.product_id)
               for s in prior.slots.values()}  # fmt: skip
    every = detected_candidates(prior, matched, {}, SPANS, [])
    own = detected_candidates(prior, matched, {}, SPANS, [], any_product=False)
    assert sorted(s.product_id for s in every) == ["p0", "p1"] and [s.product_id for s in own] == ["p0"]


def test_find_moves_skips_gap_slots() -> None:
    """An object matched to a slot reported as a gap is a phantom over the bare back, never a move."""
    prior = _prior(_obj(1, EMPTY, "p1"), _obj(2, FAR, "p9", level=1))
    s1 = next(s for s in prior.slots.values() if s.product_id == "p1")
    matched = {s1.slot: _obj(11, EMPTY, "p9")}
    kw = {"unsure_probability": 0.2, "min_move_probability": 0.5, "min_move_m": 0.3}
    assert [m.product_id for m in find_moves(prior, matched, {}, [], (), **kw)] == ["p9"]
    assert find_moves(prior, matched, {}, [], (s1.slot,), **kw) == []


def test_a_new_product_read_over_bare_shelf_is_not_reported(latest: Upload, before: Upload) -> None:
    """Seed 59: a product the store never held, read over the bare EMPTY stretch and spread onto the p0 pack's
    edge. Its own part (past p0's object) shows the shelf back: a phantom, not reported. The same read where a
    pack stands (the earlier drive's frames) is a new product, reported; so is it without frames."""
    prior = _prior(_obj(0, STOCKED, "p0"), _obj(2, FAR, "p2"))
    run = (_obj(10, STOCKED, "p0"), _obj(11, (1.05, EMPTY[1]), "pnew", 1.0), _obj(12, FAR, "p2"))
    params, cp = ChangeParams(), ConfidenceParams()
    assert own_part(run[1], run, 0.5) == (STOCKED[1], EMPTY[1])
    _d, _m, _g, new, *_r = compare(prior, (SIDE,), SPANS, run, params, cp)
    assert [(n.obj.product_id, n.reason) for n in new] == [("pnew", "new_to_store")]
    _d, _m, _g, new, *_r = compare(prior, (SIDE,), SPANS, run, params, cp, look=_look(latest, before))  # type: ignore[arg-type]
    assert new == []
    _d, _m, _g, new, *_r = compare(prior, (SIDE,), SPANS, run, params, cp, look=_look(before, before))  # type: ignore[arg-type]
    assert [(n.obj.product_id, n.reason) for n in new] == [("pnew", "new_to_store")]
    off = ChangeParams(check_new_products=False)
    _d, _m, _g, new, *_r = compare(prior, (SIDE,), SPANS, run, off, cp, look=_look(latest, before))  # type: ignore[arg-type]
    assert [n.obj.product_id for n in new] == ["pnew"]


def test_own_part_is_none_when_the_object_lies_mostly_over_others() -> None:
    run = (_obj(10, (0.9, 1.1), "p0"), _obj(11, (1.0, 1.25), "pnew"), _obj(12, (1.15, 1.4), "p2"))
    assert own_part(run[1], run, 0.5) is None
    assert own_part(run[1], run, 0.1) == pytest.approx((1.1, 1.15))
