"""Gap candidates (out of stock): confirmed facings that the latest run filmed and did not see.

A confirmed product slot is a **candidate gap** (a gap once the run's frames show it empty:
:mod:`retailmap.memory.gap_evidence`) when the latest run

1. filmed its place: the slot's centre lies in a department span the run segmented on that side (``process``
   cuts stretches it did not film out of the spans) and inside the stretch its objects on that side cover, at
   least ``edge_margin_m`` from either end; a stretch not filmed is never a gap;
2. sees no object of the slot's product there (none matched to it by
   :func:`~retailmap.memory.matching.match_objects`, and no unmatched one within half its width plus
   ``tol`` of its centre: the same facing seen farther off than the match allows), and its
   place is empty: objects of any product on that side and level leave at least ``width - 2 tol`` of the
   slot's interval free (shifted by the run's shift along the side; measured on the parts of it no other
   confirmed slot of the level overlaps: neighbouring slots' estimates overlap by centimetres, and a
   neighbour seen there is no evidence that the facing is stocked);
3. is outside a changed department stretch, and the slot is one of at most ``max_missing_facings`` empty
   confirmed facings in a row with, at each end, a product seen within ``neighbour_m`` on its level or the
   end of the level's confirmed row: unseen facings that run into unseen, unjudged ones (the movable box
   hides the lowest level near a side's end, the film of a level starts late) are not gaps on detections
   alone. Facings failing only the edge margin or this neighbour rule are **end-of-row** candidates, which
   the run's frames judge like any other (a gap where the shelf back shows, ``not_seen`` otherwise).

Notes
-----
The tolerance follows from the run's measured position noise, not from a tuned constant. For every object
matched to a confirmed slot of the same product, the residuals of its two ends against the slot's (after the
side's shift is taken out) are pooled; the noise is their robust standard deviation
``sigma = 1.4826 median |r - median r|`` and ``tol = max(noise_sigmas x sigma, min_tolerance_m)``. A
neighbour's detected edge reaches into an empty facing by at most ``tol`` at either end, so a facing that is
really empty leaves ``width - 2 tol`` free, while a facing that is there but seen a little off leaves almost
nothing free.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..config import check
from .confidence import Slot, StoreState, filmed_intervals
from .diff import DepartmentChange
from .run_docs import ObjectRecord, SpanRecord
from .shelf_view import FacingView


@dataclass(frozen=True, slots=True)
class GapParams:
    """When an unseen confirmed facing is a gap (TOML sub-table ``[changes.gaps]``: ``ChangeParams.gaps``).

    Attributes
    ----------
    noise_sigmas
        The tolerance is this many standard deviations of the measured edge residuals (3: a seen facing's
        edges lie within it 99.7 % of the time under Gaussian noise).
    min_tolerance_m
        Floor of the tolerance (the noise of a run with few matched objects is not trusted below it).
    min_noise_pairs
        Below this many matched objects the noise is not measured and ``min_tolerance_m`` is used.
    edge_margin_m
        Slots this close to (or past) the ends of the stretch the run's objects cover on a side are not gaps
        on detections alone; they are end-of-row candidates the run's frames judge.
    max_missing_facings
        More empty confirmed facings in a row than this are a stretch the run did not really see (the box in
        front of it): a warning instead of gaps.
    neighbour_m
        A gap on detections alone needs a product seen on its level within this distance of each end (or its
        row's end there); without one the facings are end-of-row candidates the run's frames judge.
    look_at_detected
        With frames, also look at the confirmed facings the run detected (:mod:`retailmap.memory.phantoms`).
    look_at_misread
        With ``look_at_detected``, also look at the confirmed facings the run matched to an object of another
        product (a phantom may name a neighbour's lookalike over the bare back: seed 69); false: only those
        matched to their own product.
    check_before
        With frames, a gap needs its facing not bare in the run that confirmed it (the same module).
    """

    noise_sigmas: float = 3.0
    min_tolerance_m: float = 0.01
    min_noise_pairs: int = 10
    edge_margin_m: float = 0.05
    max_missing_facings: int = 2
    neighbour_m: float = 0.3
    look_at_detected: bool = True
    look_at_misread: bool = True
    check_before: bool = True

    def __post_init__(self) -> None:
        check(self.noise_sigmas > 0, "noise_sigmas must be > 0")
        check(self.min_tolerance_m >= 0, "min_tolerance_m must be >= 0")
        check(self.min_noise_pairs >= 1, "min_noise_pairs must be >= 1")
        check(self.edge_margin_m >= 0, "edge_margin_m must be >= 0")
        check(self.max_missing_facings >= 1, "max_missing_facings must be >= 1")
        check(self.neighbour_m >= 0, "neighbour_m must be >= 0")


@dataclass(frozen=True, slots=True)
class Gap:
    """An empty facing: ``slot`` (its product expected there) not seen by the latest run.

    ``basis`` is ``confirmed`` (a slot of the confirmed state), ``detected`` (one the run detected, its
    frames showing the shelf back: :mod:`retailmap.memory.phantoms`) or ``planogram`` (a planned facing no
    run confirmed; its interval is in the latest run's frame); ``view`` what the run's frames showed there
    (:mod:`retailmap.memory.gap_evidence`; None for a candidate not looked at).
    """

    slot: Slot
    basis: str = "confirmed"
    view: FacingView | None = None


@dataclass(frozen=True, slots=True)
class UnseenRow:
    """More than ``max_missing_facings`` confirmed facings in a row the latest run did not see (``slots``).

    On detections alone they are not judged (a warning); when the run's frames are looked at, each of them is
    a candidate like any other (:mod:`retailmap.memory.gap_evidence`): the box in front makes them hidden.
    """

    side_id: int
    level: int
    start_m: float
    end_m: float
    facings: int
    slots: tuple[Slot, ...] = ()

    def warning(self) -> str:
        """The report's warning line for it."""
        return (
            f"side {self.side_id} level {self.level}: {self.facings} confirmed facings in a row not seen at "
            f"{self.start_m:.2f}-{self.end_m:.2f} m (occluded or not filmed?); not reported as gaps"
        )


@dataclass(frozen=True, slots=True)
class GapTolerance:
    """The measured position noise of a run against the confirmed state and the gap tolerance it gives."""

    noise_m: float | None
    pairs: int
    tolerance_m: float


def gap_tolerance(
    prior: StoreState,
    matched: Mapping[int, ObjectRecord],
    shift: Mapping[int, float],
    params: GapParams,
) -> GapTolerance:
    """Measure the edge noise of the matched objects and derive the tolerance (module notes)."""
    res: list[float] = []
    for sid, o in matched.items():
        s = prior.slots[sid]
        if o.product_id != s.product_id:
            continue
        d = shift.get(s.side_id, 0.0)
        res.extend((o.start_m - s.start_m - d, o.end_m - s.end_m - d))
    pairs = len(res) // 2
    if pairs < params.min_noise_pairs:
        return GapTolerance(None, pairs, params.min_tolerance_m)
    r = np.asarray(res)
    sigma = float(1.4826 * np.median(np.abs(r - np.median(r))))
    return GapTolerance(sigma, pairs, max(params.noise_sigmas * sigma, params.min_tolerance_m))


def _covered(a: float, b: float, objects: Iterable[ObjectRecord]) -> float:
    """Length of ``[a, b]`` covered by the union of the objects' intervals."""
    cuts = sorted((max(a, o.start_m), min(b, o.end_m)) for o in objects if o.end_m > a and o.start_m < b)
    total, reach = 0.0, a
    for lo, hi in cuts:
        lo = max(lo, reach)
        if hi > lo:
            total += hi - lo
            reach = hi
    return total


def own_parts(slot: Slot, row: Sequence[Slot], shift_m: float = 0.0) -> list[tuple[float, float]]:
    """The parts of ``slot``'s interval (run frame: ``shift_m`` added) no other confirmed slot of ``row`` overlaps.

    Confirmed slots are estimates: neighbours on a level overlap by a few centimetres (seeds 45, 46: 2.3 and
    2.9 cm, more than twice the gap tolerance). A neighbour seen where the slots overlap is evidence for the
    neighbour, not against the facing being empty, so the free-space test measures the facing's own parts.
    """
    a, b = slot.start_m + shift_m, slot.end_m + shift_m
    others = [
        (o.start_m + shift_m, o.end_m + shift_m) for o in row if o.slot != slot.slot and o.end_m + shift_m > a
        and o.start_m + shift_m < b
    ]  # fmt: skip
    parts = [(a, b)]
    for lo, hi in sorted(others):
        parts = [q for x, y in parts for q in ((x, min(y, lo)), (max(x, hi), y)) if q[1] - q[0] > 1e-9]
    return parts


def _free(a: float, b: float, parts: Sequence[tuple[float, float]], near: Sequence[ObjectRecord], tol: float) -> bool:
    """Whether the facing ``[a, b]`` is empty of objects (rule 2 of the module notes).

    Its own ``parts`` (:func:`own_parts`) must leave at least their length less ``2 tol`` free, and at least
    half the facing's width (a facing mostly overlapped by its neighbours' estimates is judged whole).
    """
    own = sum(y - x for x, y in parts)
    if own < (b - a) / 2:
        parts, own = [(a, b)], b - a
    free = own - sum(_covered(x, y, near) for x, y in parts)
    return free >= max(own - 2 * tol, (b - a) / 2)


def _in_spans(side: int, centre: float, spans: Sequence[SpanRecord]) -> bool:
    return any(s.side_id == side and s.start_m <= centre <= s.end_m for s in spans)


def _in_changed(side: int, centre: float, changes: Sequence[DepartmentChange]) -> bool:
    return any(c.side_id == side and c.start_m - 0.05 <= centre <= c.end_m + 0.05 for c in changes)


def find_gaps(
    prior: StoreState,
    spans: Sequence[SpanRecord],
    objects: Sequence[ObjectRecord],
    matched: Mapping[int, ObjectRecord],
    shift: Mapping[int, float],
    depts: Sequence[DepartmentChange],
    params: GapParams,
) -> tuple[list[Gap], GapTolerance, list[UnseenRow], list[Slot]]:
    """The gaps of the latest run (``objects``, ``spans``) against ``prior`` (rules in the module notes).

    Parameters
    ----------
    matched
        Slot number -> the run's object matched to it (any product).
    shift
        Per side, the run's shift along it (object minus slot position).

    Returns
    -------
    list of Gap, GapTolerance, list of UnseenRow, list of Slot
        The gaps, the tolerance used, the long unseen rows of facings (not judged) and the **end-of-row**
        candidates: unseen, free facings in a segmented span that lie within ``edge_margin_m`` of (or past)
        the ends of the stretch the run's objects cover on the side, or that have no product seen next to
        them on their level. On detections alone they are not gaps (the stretch the run's objects cover
        shrinks when a side's last facing is emptied, so detections cannot tell an emptied end facing from
        the end of the film); :func:`retailmap.memory.changes.compare` has the run's frames judge them like
        any other candidate (a gap only where the shelf back shows).
    """
    tol = gap_tolerance(prior, matched, shift, params)
    tol_m = tol.tolerance_m
    used = {o.object_id for o in matched.values()}
    extent = filmed_intervals(objects)
    seen: dict[tuple[int, int], list[ObjectRecord]] = {}
    for o in objects:
        seen.setdefault((o.side_id, o.level), []).append(o)
    rows: dict[tuple[int, int], list[Slot]] = {}
    for s in prior.slots.values():
        rows.setdefault((s.side_id, s.level), []).append(s)
    gaps: list[Gap] = []
    unseen: list[UnseenRow] = []
    ends: list[Slot] = []
    for (side, level), slots in sorted(rows.items()):
        if side not in extent:
            continue
        lo, hi = extent[side]
        d = shift.get(side, 0.0)
        near = seen.get((side, level), [])
        spare = [o for o in near if o.object_id not in used]
        slots.sort(key=lambda s: s.start_m)
        groups: list[list[Slot]] = [[]]
        first, last = slots[0].slot, slots[-1].slot
        for s in slots:
            a, b = s.start_m + d, s.end_m + d
            centre = (a + b) / 2
            placed = _in_spans(side, centre, spans) and not _in_changed(side, centre, depts)
            inside = lo + params.edge_margin_m <= centre <= hi - params.edge_margin_m
            seen_there = (s.slot in matched and matched[s.slot].product_id == s.product_id) or any(
                o.product_id == s.product_id and abs((o.start_m + o.end_m) / 2 - centre) <= (b - a) / 2 + tol_m
                for o in spare
            )
            empty_here = placed and not seen_there and _free(a, b, own_parts(s, slots, d), near, tol_m)
            if empty_here and inside:
                groups[-1].append(s)
            else:
                groups.append([])
                if empty_here:
                    ends.append(s)  # past the run's first or last detection on the side: the frames decide
        for group in groups:
            if not group:
                continue
            if len(group) > params.max_missing_facings:
                unseen.append(UnseenRow(side, level, group[0].start_m, group[-1].end_m, len(group), tuple(group)))
                continue
            a, b = group[0].start_m + d, group[-1].end_m + d
            # each end needs a product seen next to it, or the row of confirmed facings ends there
            left = group[0].slot == first or any(a - params.neighbour_m <= o.end_m and o.start_m < a for o in near)
            right = group[-1].slot == last or any(o.start_m <= b + params.neighbour_m and o.end_m > b for o in near)
            if left and right:
                gaps.extend(Gap(s) for s in group)
            else:
                ends.extend(group)  # nothing seen past it on its level: the frames decide
    return gaps, tol, unseen, ends
