"""Phantom detections: a gap needs its facing stocked in the run that confirmed it, and a detection over bare
shelf does not hide a gap. Two synthetic drives past one shelf face (real camera model, laser scans, a box):
the earlier one with packs at STOCKED and EMPTY, the latest with the pack at STOCKED only."""

from __future__ import annotations

from typing import Any

import pytest

from retailmap.memory.confidence import Slot, StoreState
from retailmap.memory.diff import DepartmentChange
from retailmap.memory.facing_views import FreshViews
from retailmap.memory.gap_evidence import judge_facings
from retailmap.memory.phantoms import detected_candidates
from retailmap.memory.run_docs import ObjectRecord, SpanRecord
from retailmap.memory.shelf_view import ViewParams
from retailmap.upload.records import Upload

from .test_shelf_view import EMPTY, SIDE, STOCKED, Z, _upload

LEVELS = [Z, (0.48, 0.73)]
BEFORE, LATEST = 1, 2  # run ids: the run that confirmed the facings, the run judged


@pytest.fixture(scope="module")
def latest() -> Upload:
    return _upload()  # the pack at STOCKED; EMPTY shows the shelf back


@pytest.fixture(scope="module")
def stocked_before() -> Upload:
    return _upload(packs=(STOCKED, EMPTY))  # both facings stocked


def _slot(k: int, where: tuple[float, float]) -> Slot:
    a, b = where
    return Slot(k, 0, 0, a, b, SIDE.point((a + b) / 2), f"p{k}", 2, 0.9, BEFORE)


def _judge(cands: list[tuple[Slot, str]], now: Upload, before: Upload | None) -> tuple[list[Any], list[Any], list[str]]:
    """Judge ``cands`` by ``now``'s frames, checked against ``before``'s (None: its upload is gone)."""
    p = ViewParams()
    opened: list[int] = []

    def earlier(run: int) -> Any:
        opened.append(run)
        return FreshViews(p), (lambda: None if before is None else (before, before.poses))

    notes: list[str] = []
    gaps, unseen = judge_facings(cands, [SIDE], {0: 0.0}, 0.01, LEVELS, {}, lambda: (now, now.poses), p,
                                 FreshViews(p), earlier, notes)  # fmt: skip
    assert set(opened) <= {BEFORE}
    return gaps, unseen, notes


def test_an_emptied_facing_is_a_gap(latest: Upload, stocked_before: Upload) -> None:
    """Stocked in the confirming run's frames, bare in the latest run's: a gap (the change happened)."""
    gaps, unseen, notes = _judge([(_slot(1, EMPTY), "confirmed")], latest, stocked_before)
    assert [(g.slot.product_id, g.basis) for g in gaps] == [("p1", "confirmed")] and unseen == [] and notes == []
    assert gaps[0].view is not None and gaps[0].view.verdict == "empty"


def test_a_facing_bare_in_both_runs_is_no_gap(latest: Upload) -> None:
    """Seed 49: the confirming run read a product over bare shelf; the latest run sees the same bare back. Not
    a gap (nothing changed): listed to check as ``bare_before``, with the latest run's empty view."""
    gaps, unseen, _ = _judge([(_slot(1, EMPTY), "confirmed")], latest, latest)
    assert gaps == []
    assert [(n.slot.product_id, n.reason) for n in unseen] == [("p1", "bare_before")]
    assert unseen[0].view is not None and unseen[0].view.verdict == "empty"


def test_a_detection_over_bare_shelf_does_not_hide_a_gap(latest: Upload, stocked_before: Upload) -> None:
    """Seed 56: the latest run "detected" the emptied facing's product over the bare back. Its frames show the
    back and the confirming run's frames show the pack: a gap (basis ``detected``). A detected facing its frames
    show stocked is left alone, listed nowhere."""
    cands = [(_slot(0, STOCKED), "detected"), (_slot(1, EMPTY), "detected")]
    gaps, unseen, _ = _judge(cands, latest, stocked_before)
    assert [(g.slot.product_id, g.basis) for g in gaps] == [("p1", "detected")] and unseen == []


def test_a_detection_needs_positive_evidence_to_be_overridden(latest: Upload) -> None:
    """A detected facing bare in both runs' frames, or whose confirming run's frames are gone, stays detected:
    no gap, nothing listed; a confirmed candidate without the earlier frames stays a gap, with a note."""
    gaps, unseen, _ = _judge([(_slot(1, EMPTY), "detected")], latest, latest)
    assert gaps == [] and unseen == []
    gaps, unseen, notes = _judge([(_slot(1, EMPTY), "detected"), (_slot(2, EMPTY), "confirmed")], latest, None)
    assert [(g.slot.product_id, g.basis) for g in gaps] == [("p2", "confirmed")] and unseen == []
    assert len(notes) == 1 and f"run {BEFORE}" in notes[0]


def test_detected_candidates_are_matches_in_segmented_unchanged_spans() -> None:
    """Slots matched to any object (own product only with ``any_product`` false), in a span the run segmented,
    outside changed stretches, with the run's shift along the side applied to the slot."""
    slots = {k: _slot(k, (0.2 * k, 0.2 * k + 0.15)) for k in range(5)}
    prior = StoreState({}, slots)

    def obj(k: int, product: str) -> ObjectRecord:
        return ObjectRecord(k, 0, 0, 0.2 * k + 0.1, 0.2 * k + 0.25, (0.0, 0.0), product, 0.9, 3)

    matched = {0: obj(0, "p0"), 1: obj(1, "other"), 2: obj(2, "p2"), 3: obj(3, "p3"), 4: obj(4, "p4")}
    spans = [SpanRecord(0, 0.0, 0.7, "a"), SpanRecord(0, 0.7, 0.95, "b")]  # slot 4 (centre 0.975) outside
    changed = [DepartmentChange("moved", 0, "b", 0.7, 0.75, 0.05, 0.0)]  # slot 3's centre (0.775) in it
    got = detected_candidates(prior, matched, {0: 0.1}, spans, changed)
    assert [s.slot for s in got] == [0, 1, 2]
    got = detected_candidates(prior, matched, {0: 0.1}, spans, changed, any_product=False)
    assert [s.slot for s in got] == [0, 2]
