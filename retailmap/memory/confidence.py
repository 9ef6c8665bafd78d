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
A run's objects that overlap on one level by half a facing (or 10 % for a weaker twin of the same product)
are one facing seen twice; only the most observed is kept (:func:`physical_objects`). A product slot and a run's object
**match** when they share side and level and their centres lie within ``max(match_centre_frac x the narrower
width, match_min_m)`` once the run's shift along the side is taken out (:func:`side_offsets`); slots and
objects of one level are aligned in order along it (:func:`match_objects`).
A side is **filmed** over ``[min start_m, max end_m]`` of the run's objects on it (widened by
``filmed_margin_m``); a stretch is filmed when its centre lies there and the run segmented that side.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from ..config import check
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


def _closeness(a0: float, a1: float, b0: float, b1: float, frac: float, floor_m: float) -> float:
    """Centre distance of two intervals over the match tolerance ``max(frac x narrower width, floor_m)``."""
    tol = max(frac * min(a1 - a0, b1 - b0), floor_m, 1e-9)
    return abs((a0 + a1) / 2 - (b0 + b1) / 2) / tol


def _centre(a: float, b: float) -> float:
    return (a + b) / 2


def side_offsets(
    slots: Iterable[Slot], objects: Sequence[ObjectRecord], max_shift_m: float = 0.25, tol_m: float = 0.03
) -> dict[int, float]:
    """Per side, the run's systematic shift along it (object minus slot position, metres).

    Localization drifts slowly, so a whole side's objects are shifted alike, sometimes by a whole facing.
    The shift chosen is the one (on a 5 mm grid within ``max_shift_m``) that puts the most objects within
    ``tol_m`` of a slot of the same product on the same level; labels break the aliasing of equal neighbouring
    facings, and ties go to the smallest shift. It is then refined to the median difference of those objects
    to their nearest such slot (the grid's winner alone lies up to ``tol_m`` short of the true shift).
    """
    by_side: dict[int, list[Slot]] = {}
    for s in slots:
        by_side.setdefault(s.side_id, []).append(s)
    objs: dict[int, list[ObjectRecord]] = {}
    for o in objects:
        objs.setdefault(o.side_id, []).append(o)
    grid = np.round(np.arange(-max_shift_m, max_shift_m + 1e-9, 0.005), 4)
    grid = grid[np.argsort(np.abs(grid), kind="stable")]
    out: dict[int, float] = {}
    for side, mine in by_side.items():
        theirs = objs.get(side)
        if not theirs:
            continue
        oc = np.array([_centre(o.start_m, o.end_m) for o in theirs])
        sc = np.array([_centre(x.start_m, x.end_m) for x in mine])
        same = np.array([[o.product_id == x.product_id and o.level == x.level for x in mine] for o in theirs])
        diff = np.where(same, oc[:, None] - sc[None, :], np.inf)
        counts = [int(np.any(np.abs(diff - g) <= tol_m, axis=1).sum()) for g in grid]
        g = float(grid[int(np.argmax(counts))])
        # every shift within tol_m of the true one counts the same objects, and the tie goes to the smallest:
        # up to tol_m short. Refine to the median of each object's difference nearest the chosen shift.
        near = diff[np.arange(len(theirs)), np.argmin(np.abs(diff - g), axis=1)]
        near = near[np.abs(near - g) <= tol_m]
        out[side] = round(float(np.median(near)), 4) if near.size else g
    return out


def physical_objects(
    objects: Sequence[ObjectRecord], same_overlap: float = 0.1, other_overlap: float = 0.5
) -> tuple[ObjectRecord, ...]:
    """Drop duplicate objects: two facings cannot overlap on one shelf level.

    Objects are taken most-observed first; one overlapping an object already kept on its side and level by
    more than ``other_overlap`` of the narrower width, or by more than ``same_overlap`` when it is the same
    product seen in at most half as many frames, is a second detection of that facing: dropped.
    """
    kept: dict[tuple[int, int], list[ObjectRecord]] = {}
    for o in sorted(objects, key=lambda o: (-o.observations, -o.probability, o.object_id)):
        row = kept.setdefault((o.side_id, o.level), [])
        ok = True
        for k in row:
            overlap = min(o.end_m, k.end_m) - max(o.start_m, k.start_m)
            # a second detection of one facing is seen in fewer frames: a weak twin of a kept object of the
            # same product goes at a small overlap, anything else only at a large one
            weak_twin = k.product_id == o.product_id and 2 * o.observations <= k.observations
            limit = same_overlap if weak_twin else other_overlap
            if overlap > limit * min(o.end_m - o.start_m, k.end_m - k.start_m):
                ok = False
                break
        if ok:
            row.append(o)
    ids = {o.object_id for row in kept.values() for o in row}
    return tuple(o for o in objects if o.object_id in ids)


def _align(
    row_s: list[Slot], row_o: list[ObjectRecord], shift: float, p: ConfidenceParams
) -> list[tuple[Slot, ObjectRecord]]:
    """Order-preserving matching of one shelf level's slots and objects (most pairs, then least distance)."""
    n, m = len(row_s), len(row_o)
    score = np.zeros((n + 1, m + 1))
    for i in range(1, n + 1):
        s = row_s[i - 1]
        for j in range(1, m + 1):
            o = row_o[j - 1]
            best = max(score[i - 1, j], score[i, j - 1])
            f = _closeness(s.start_m + shift, s.end_m + shift, o.start_m, o.end_m, p.match_centre_frac, p.match_min_m)
            if f <= 1.0:
                best = max(best, score[i - 1, j - 1] + 1.0 - 0.01 * f)
            score[i, j] = best
    pairs = []
    i, j = n, m
    while i > 0 and j > 0:
        if score[i, j] == score[i - 1, j]:
            i -= 1
        elif score[i, j] == score[i, j - 1]:
            j -= 1
        else:
            pairs.append((row_s[i - 1], row_o[j - 1]))
            i, j = i - 1, j - 1
    return pairs


def match_objects(
    slots: Iterable[Slot], objects: Sequence[ObjectRecord], params: ConfidenceParams
) -> dict[int, ObjectRecord]:
    """Pair slots with the run's objects: same side and level, in order along it, centres within tolerance.

    The run's shift along each side (:func:`side_offsets`) is taken out first; then each level's slots and
    objects, both sorted along the side, are aligned by dynamic programming (most pairs, nearest on ties), so
    jitter as large as a narrow product's width cannot swap neighbours.
    """
    slot_list = list(slots)
    shift = side_offsets(slot_list, objects)
    rows_s: dict[tuple[int, int], list[Slot]] = {}
    rows_o: dict[tuple[int, int], list[ObjectRecord]] = {}
    for s in slot_list:
        rows_s.setdefault((s.side_id, s.level), []).append(s)
    for o in objects:
        rows_o.setdefault((o.side_id, o.level), []).append(o)
    out: dict[int, ObjectRecord] = {}
    for key, row_s in rows_s.items():
        row_o = rows_o.get(key)
        if not row_o:
            continue
        row_s.sort(key=lambda s: s.start_m + s.end_m)
        row_o.sort(key=lambda o: o.start_m + o.end_m)
        for s, o in _align(row_s, row_o, shift.get(key[0], 0.0), params):
            out[s.slot] = o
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
