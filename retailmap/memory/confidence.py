"""Labels kept across runs with evidence counters (seed 000, Algorithm 2; docs/design.md section 7, "Across runs").

The confirmed state of a store is a set of **stretches** (every shelf side cut into cells of
``stretch_m``, each holding a department) and of product **slots** (a product at an interval of one side and
level). Each carries a label and a confidence counter. Folding one run into the state (:func:`fold_run`):

========================  =====================================================================
the run ...               the counter
========================  =====================================================================
sees the same label       confirmed: ``min(max_confidence, c + 1)``
sees another label        lowered: ``c - 1``; at 0 the new label takes over with confidence 1
films it, sees nothing    lowered: ``c - 1``; at 0 a product slot is retired (a stretch keeps its label)
did not film it           unchanged
sees a new place          labelled at once with ``max_confidence`` (Algorithm 2's unlabelled voxel)
========================  =====================================================================

So one bad run never rewrites the store, and a real change is confirmed after ``max_confidence`` runs that
agree on it (two with the default). Every label change is returned as a :class:`StateEvent` (the database's
``history``).

Notes
-----
Which of a run's objects is which slot is :mod:`retailmap.memory.matching` (duplicate detections dropped, the
run's shift along each side taken out, each level aligned in order).
A side is **filmed** over ``[min start_m, max end_m]`` of the run's objects on it (widened by
``filmed_margin_m``); a stretch is filmed when its centre lies there and the run segmented that side.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, replace

from ..config import check
from .matching import match_objects, physical_objects
from .run_docs import ObjectRecord, SideRecord, SpanRecord


@dataclass(frozen=True, slots=True)
class ConfidenceParams:
    """Counters across runs (TOML table ``[confidence]``).

    Attributes
    ----------
    max_confidence
        Counter ceiling (seed 000: 2); a change needs this many disagreeing runs to be confirmed.
    stretch_m
        Length of the cells a side is cut into for department labels (metres; a tenth of the 0.9 m section
        by default, so a one-section change is nine cells).
    match_centre_frac
        Two product intervals are the same slot when their centres are closer than this fraction of the
        narrower one's width...
    match_min_m
        ... or than this distance, whichever is larger (localization jitter on narrow products).
    filmed_margin_m
        The filmed stretch of a side is widened by this much at both ends.
    """

    max_confidence: int = 2
    stretch_m: float = 0.09
    match_centre_frac: float = 0.6
    match_min_m: float = 0.04
    filmed_margin_m: float = 0.0

    def __post_init__(self) -> None:
        check(self.max_confidence >= 1, "max_confidence must be >= 1")
        check(0 < self.stretch_m <= 1.0, "stretch_m must be in (0, 1] metres")
        check(0 < self.match_centre_frac <= 1, "match_centre_frac must be in (0, 1]")
        check(self.match_min_m >= 0, "match_min_m must be >= 0")
        check(self.filmed_margin_m >= 0, "filmed_margin_m must be >= 0")


@dataclass(frozen=True, slots=True)
class Stretch:
    """Cell ``cell`` of a side, ``[start_m, end_m]``, held by ``department_id`` with ``confidence``."""

    side_id: int
    cell: int
    start_m: float
    end_m: float
    department_id: str
    confidence: int
    last_run: int


@dataclass(frozen=True, slots=True)
class Slot:
    """A confirmed product position: ``product_id`` on ``[start_m, end_m]`` of side ``side_id``, ``level``."""

    slot: int
    side_id: int
    level: int
    start_m: float
    end_m: float
    position: tuple[float, float]
    product_id: str
    confidence: int
    probability: float
    last_seen_run: int


@dataclass(frozen=True, slots=True)
class StateEvent:
    """A change of the confirmed state, with the old and new label.

    ``kind`` is ``new``, ``relabelled`` or ``retired`` for product slots, ``department`` for a stretch.
    """

    kind: str
    side_id: int
    level: int | None
    start_m: float
    end_m: float
    old: str | None
    new: str | None
    confidence: int


@dataclass(frozen=True, slots=True)
class StoreState:
    """The confirmed state: stretches by ``(side_id, cell)``, slots by number."""

    stretches: dict[tuple[int, int], Stretch] = field(default_factory=dict)
    slots: dict[int, Slot] = field(default_factory=dict)


def filmed_intervals(objects: Iterable[ObjectRecord], margin_m: float = 0.0) -> dict[int, tuple[float, float]]:
    """Per side, the interval the run filmed: from its first to its last object, widened by ``margin_m``."""
    out: dict[int, tuple[float, float]] = {}
    for o in objects:
        a, b = out.get(o.side_id, (math.inf, -math.inf))
        out[o.side_id] = (min(a, o.start_m), max(b, o.end_m))
    return {k: (a - margin_m, b + margin_m) for k, (a, b) in out.items()}


def stretch_labels(
    sides: Sequence[SideRecord], spans: Iterable[SpanRecord], stretch_m: float
) -> dict[tuple[int, int], tuple[float, float, str]]:
    """The department at the centre of every cell of every side a run segmented: ``(side, cell) -> (a, b, id)``."""
    by_side: dict[int, list[SpanRecord]] = {}
    for s in spans:
        by_side.setdefault(s.side_id, []).append(s)
    out: dict[tuple[int, int], tuple[float, float, str]] = {}
    for side in sides:
        mine = by_side.get(side.side_id)
        if not mine:
            continue
        n = max(1, round(side.length_m / stretch_m))
        step = side.length_m / n
        for k in range(n):
            a, b = k * step, (k + 1) * step
            c = (a + b) / 2
            for s in mine:
                if s.start_m <= c < s.end_m:
                    out[(side.side_id, k)] = (a, b, s.department_id)
                    break
    return out


def _fold_stretches(
    state: StoreState,
    labels: dict[tuple[int, int], tuple[float, float, str]],
    run: int,
    p: ConfidenceParams,
    events: list[StateEvent],
) -> dict[tuple[int, int], Stretch]:
    out = dict(state.stretches)
    for key, (a, b, dept) in labels.items():
        old = out.get(key)
        if old is None:
            out[key] = Stretch(key[0], key[1], a, b, dept, p.max_confidence, run)
            events.append(StateEvent("department", key[0], None, a, b, None, dept, p.max_confidence))
        elif old.department_id == dept:
            out[key] = replace(old, confidence=min(p.max_confidence, old.confidence + 1), last_run=run)
        elif old.confidence - 1 <= 0:
            out[key] = replace(old, department_id=dept, confidence=1, last_run=run)
            events.append(StateEvent("department", key[0], None, a, b, old.department_id, dept, 1))
        else:
            out[key] = replace(old, confidence=old.confidence - 1, last_run=run)
    return out


def _seen(s: Slot, o: ObjectRecord, run: int, confidence: int) -> Slot:
    return replace(
        s,
        confidence=confidence,
        start_m=o.start_m,
        end_m=o.end_m,
        position=o.position,
        probability=o.probability,
        last_seen_run=run,
    )


def fold_run(
    state: StoreState,
    run: int,
    sides: Sequence[SideRecord],
    spans: Sequence[SpanRecord],
    objects: Sequence[ObjectRecord],
    params: ConfidenceParams | None = None,
) -> tuple[StoreState, list[StateEvent]]:
    """Fold run number ``run`` into the confirmed state (rules in the module notes).

    Returns
    -------
    StoreState, list of StateEvent
        The new state (``state`` is not modified) and the label changes it made.
    """
    p = params or ConfidenceParams()
    objects = physical_objects(objects)
    events: list[StateEvent] = []
    stretches = _fold_stretches(state, stretch_labels(sides, spans, p.stretch_m), run, p, events)
    filmed = filmed_intervals(objects, p.filmed_margin_m)
    matched = match_objects(state.slots.values(), objects, p)
    used = {o.object_id for o in matched.values()}
    slots: dict[int, Slot] = {}
    for sid, s in state.slots.items():
        o = matched.get(sid)
        if o is not None and o.product_id == s.product_id:
            slots[sid] = _seen(s, o, run, min(p.max_confidence, s.confidence + 1))
        elif o is not None:
            if s.confidence - 1 <= 0:
                slots[sid] = replace(_seen(s, o, run, 1), product_id=o.product_id)
                events.append(
                    StateEvent("relabelled", s.side_id, s.level, o.start_m, o.end_m, s.product_id, o.product_id, 1)
                )
            else:
                slots[sid] = replace(s, confidence=s.confidence - 1)
        else:
            lo, hi = filmed.get(s.side_id, (math.inf, -math.inf))
            centre = (s.start_m + s.end_m) / 2
            if not lo <= centre <= hi:
                slots[sid] = s  # not filmed: unchanged
            elif s.confidence - 1 <= 0:
                events.append(StateEvent("retired", s.side_id, s.level, s.start_m, s.end_m, s.product_id, None, 0))
            else:
                slots[sid] = replace(s, confidence=s.confidence - 1)
    next_id = max(state.slots, default=-1) + 1
    for o in objects:
        if o.object_id in used:
            continue
        slots[next_id] = Slot(
            next_id,
            o.side_id,
            o.level,
            o.start_m,
            o.end_m,
            o.position,
            o.product_id,
            p.max_confidence,
            o.probability,
            run,
        )
        events.append(StateEvent("new", o.side_id, o.level, o.start_m, o.end_m, None, o.product_id, p.max_confidence))
        next_id += 1
    return StoreState(stretches, slots), events
