"""Which of a run's objects is which confirmed product slot.

Notes
-----
A run's objects that overlap on one level by half a facing (or 10 % for a weaker twin of the same product)
are one facing seen twice; only the most observed is kept (:func:`physical_objects`). A product slot and a
run's object **match** when they share side and level and their centres lie within ``max(match_centre_frac x
the narrower width, match_min_m)`` (:class:`~retailmap.memory.confidence.ConfidenceParams`) once the run's
shift along the side is taken out (:func:`side_offsets`); slots and objects of one level are aligned in order
along it by dynamic programming (:func:`match_objects`), so jitter as large as a narrow product's width cannot
swap neighbours.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING

import numpy as np

from .run_docs import ObjectRecord

if TYPE_CHECKING:  # the records live with the counters that fold them (confidence imports this module)
    from .confidence import ConfidenceParams, Slot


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
