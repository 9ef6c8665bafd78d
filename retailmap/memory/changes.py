"""The rules of a change report: one run compared with a confirmed state.

:func:`compare` takes the confirmed state of the earlier runs and the latest run's spans and objects:

- **departments**: the confirmed stretches against the latest run's department spans, per side it segmented
  (:func:`retailmap.memory.diff.department_changes`: moved, grown, shrunk, added, removed);
- **products moved**: confirmed and possible moves (:mod:`retailmap.memory.moves`);
- **gaps** (out of stock): confirmed slots in the stretch of a side the latest run filmed where it sees
  nothing, outside changed department stretches, with a tolerance from the run's measured position noise
  (:mod:`retailmap.memory.gaps`), judged by the run's frames (:mod:`retailmap.memory.gap_evidence`);
- **new products**: objects of a product the store never held, where the earlier runs saw the shelf (within
  the stretch their confirmed slots cover on that side and level), or recognized too unsurely to name; with
  the run's frames, not where the object's own place shows the bare shelf back (a phantom:
  :mod:`retailmap.memory.phantoms`);
- **first seen** (:class:`FirstSeen`): what no earlier run confirmed is not a change (seed 000's Algorithm 2:
  not filmed, unchanged). Departments are compared only on the stretches both the confirmed state and the
  latest run hold; the latest run's department spans beyond the confirmed stretches (a stretch the base run
  never segmented: not filmed, or its view blocked by the box so nothing was recognized there) and its
  objects of products new to the store outside the stretch the confirmed slots cover on their side and level
  are listed as first seen, never as department changes or new products.

:func:`retailmap.memory.change_report.store_changes` reads a recorded store from the database, calls it and
adds what was not compared (stretches not filmed) to the :class:`~retailmap.memory.change_report.ChangeReport`.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

from ..config import check
from ..planogram import PlanogramRow
from .confidence import ConfidenceParams, Slot, StoreState
from .diff import DepartmentChange, department_changes, restrict, subtract
from .gap_evidence import NotSeen, planogram_candidates
from .gaps import Gap, GapParams, GapTolerance, UnseenRow, _in_changed, find_gaps
from .matching import match_objects, physical_objects, side_offsets
from .moves import ProductMove, find_moves
from .phantoms import bare_objects, detected_candidates
from .run_docs import ObjectRecord, SideRecord, SpanRecord
from .shelf_view import ViewParams


@dataclass(frozen=True, slots=True)
class ChangeParams:
    """What counts as a change (TOML table ``[changes]``).

    Attributes
    ----------
    min_department_change_m
        Department stretches gained or lost shorter than this are segmentation jitter, not change (half the
        0.9 m section by default: a change of one whole section is always reported).
    min_move_probability
        A product seen at another product's confirmed place is a possible move only when recognized with at
        least this probability and the replaced product is not among its likely labels; in an exchange (the
        replaced product seen where it was: a confirmed move) ``unsure_probability`` is enough.
    min_move_m
        Either needs its new place on another side or level than the confirmed place it left, or farther than
        this along the same side and level (metres).
    unsure_probability
        Objects recognized below this probability are reported as unknown products.
    min_exchange_margin
        An exchange (a confirmed move) needs one of its two reads to rate its product at least this much
        above the product it replaced (0.1: lookalike families tie within a few hundredths; true exchanges
        of seeds 21-46 had one read 0.13-0.93 ahead): :mod:`retailmap.memory.moves`.
    check_new_products
        With the run's frames, a new product (new to the store or unsure) is not reported where the part of
        its interval no other object covers shows the plain shelf back: a phantom read over bare shelf
        (seed 59; :func:`retailmap.memory.phantoms.bare_objects`). A real new product shows its print there.
    min_own_share
        That part must be at least this share of the object's width to be looked at (0.5: else the object
        lies mostly over its neighbours' and is reported as before).
    gaps
        When an unseen confirmed facing is a gap candidate (sub-table ``[changes.gaps]``):
        :class:`retailmap.memory.gaps.GapParams`.
    views
        How a candidate is looked at in the run's frames (sub-table ``[changes.views]``):
        :class:`retailmap.memory.shelf_view.ViewParams`.
    shelf_levels_m
        ``(z_min, z_max)`` of each shelf level; empty: the ones ``process`` places objects with
        (``[projection] shelf_levels_m``' default).
    """

    min_department_change_m: float = 0.45
    min_move_probability: float = 0.5
    min_move_m: float = 0.3
    unsure_probability: float = 0.2
    min_exchange_margin: float = 0.1
    check_new_products: bool = True
    min_own_share: float = 0.5
    gaps: GapParams = field(default_factory=GapParams)
    views: ViewParams = field(default_factory=ViewParams)
    shelf_levels_m: tuple[tuple[float, float], ...] = ()

    def __post_init__(self) -> None:
        check(self.min_department_change_m > 0, "min_department_change_m must be > 0")
        check(0 <= self.min_move_probability <= 1, "min_move_probability must be in [0, 1]")
        check(self.min_move_m >= 0, "min_move_m must be >= 0")
        check(0 <= self.unsure_probability <= 1, "unsure_probability must be in [0, 1]")
        check(0 <= self.min_exchange_margin <= 1, "min_exchange_margin must be in [0, 1]")
        check(0 < self.min_own_share <= 1, "min_own_share must be in (0, 1]")
        check(isinstance(self.gaps, GapParams), "gaps must be a GapParams ([changes.gaps] table)")
        check(isinstance(self.views, ViewParams), "views must be a ViewParams ([changes.views] table)")
        check(all(len(lv) == 2 and lv[0] < lv[1] for lv in self.shelf_levels_m), "shelf levels need z_min < z_max")
        object.__setattr__(self, "shelf_levels_m", tuple(tuple(map(float, lv)) for lv in self.shelf_levels_m))


log = logging.getLogger(__name__)

#: Judges gap candidates ``(slot, basis)`` given the run's shift per side and the gap tolerance.
Look = Callable[[list[tuple[Slot, str]], Mapping[int, float], float], tuple[list[Gap], list[NotSeen]]]


@dataclass(frozen=True, slots=True)
class FirstSeen:
    """A stretch no earlier run confirmed, seen by the latest run: not a change (module notes).

    ``kind`` is ``department`` (``label`` a department id; ``level`` None) or ``product`` (``label`` a
    product id new to the store, on ``level``).
    """

    kind: str
    side_id: int
    level: int | None
    start_m: float
    end_m: float
    label: str


def _clip(
    items: Sequence[tuple[str, float, float]], cover: Sequence[tuple[float, float]]
) -> list[tuple[str, float, float]]:
    """Labelled stretches ``(label, a, b)`` clipped to the union of ``cover``."""
    return [(d, x, y) for d, a, b in items for x, y in restrict(cover, (a, b))]


def comparable_spans(
    before: Mapping[int, Sequence[tuple[str, float, float]]],
    after: Mapping[int, Sequence[tuple[str, float, float]]],
    min_m: float,
) -> tuple[dict[int, list[tuple[str, float, float]]], dict[int, list[tuple[str, float, float]]], list[FirstSeen]]:
    """Both labellings restricted to the stretches both hold, and the latest run's stretches no run confirmed.

    A side segmented by only one of them is returned as it is (``department_changes`` compares only sides in
    both); first-seen pieces shorter than ``min_m`` are dropped (segmentation jitter at a span's end).
    """
    b_out = {k: list(v) for k, v in before.items()}
    a_out = {k: list(v) for k, v in after.items()}
    first: list[FirstSeen] = []
    for side in sorted(set(before) & set(after)):
        old = [(a, b) for _d, a, b in before[side]]
        new = [(a, b) for _d, a, b in after[side]]
        b_out[side] = _clip(before[side], new)
        a_out[side] = _clip(after[side], old)
        for d, a, b in after[side]:
            pieces = subtract([(a, b)], old)
            first += [FirstSeen("department", side, None, x, y, d) for x, y in pieces if y - x >= min_m]
    for side in sorted(set(after) - set(before)):
        first += [FirstSeen("department", side, None, a, b, d) for d, a, b in after[side] if b - a >= min_m]
        del a_out[side]
    return b_out, a_out, first


@dataclass(frozen=True, slots=True)
class NewProduct:
    """An object of a product new to the store (``reason`` ``new_to_store``) or too unsure (``unsure``)."""

    obj: ObjectRecord
    reason: str


def confirmed_spans(state: StoreState) -> dict[int, list[tuple[str, float, float]]]:
    """The confirmed stretches merged into department spans, per side."""
    out: dict[int, list[tuple[str, float, float]]] = {}
    for s in sorted(state.stretches.values(), key=lambda s: (s.side_id, s.cell)):
        spans = out.setdefault(s.side_id, [])
        if spans and spans[-1][0] == s.department_id and abs(spans[-1][2] - s.start_m) < 1e-6:
            spans[-1] = (s.department_id, spans[-1][1], s.end_m)
        else:
            spans.append((s.department_id, s.start_m, s.end_m))
    return out


def compare(
    prior: StoreState,
    sides: tuple[SideRecord, ...],
    spans: tuple[SpanRecord, ...],
    objects: tuple[ObjectRecord, ...],
    params: ChangeParams,
    confidence: ConfidenceParams,
    plan: Sequence[tuple[PlanogramRow, SideRecord, float, float]] = (),
    look: Look | None = None,
) -> tuple[
    list[DepartmentChange], list[ProductMove], list[Gap], list[NewProduct], GapTolerance, list[UnseenRow],
    list[NotSeen], list[FirstSeen],
]:  # fmt: skip
    """Compare one run with a confirmed state (the rules of the module notes).

    Parameters
    ----------
    plan
        The planogram's rows placed on the run's sides (row, side, start_m, end_m): planned facings no run
        confirmed are gap candidates too.
    look
        Judges the gap candidates by the run's frames (:func:`retailmap.memory.gap_evidence.judge_candidates`
        with its inputs bound): called with the candidates ``(slot, basis)``, the run's shift per side and
        the gap tolerance. None: every candidate is a gap (no frames looked at; for unit tests of the rules).

    Returns
    -------
    tuple
        Department changes, products moved, gaps, new products, the gap tolerance used, the rows of
        confirmed facings not seen (not judged), the candidates the frames did not show empty and what was
        first seen (no earlier run confirmed it).
    """
    objects = physical_objects(objects)
    before = confirmed_spans(prior)
    after: dict[int, list[tuple[str, float, float]]] = {}
    for sp in spans:
        after.setdefault(sp.side_id, []).append((sp.department_id, sp.start_m, sp.end_m))
    before, after, first = comparable_spans(before, after, params.min_department_change_m)
    depts = department_changes(before, after, params.min_department_change_m)
    matched = match_objects(prior.slots.values(), objects, confidence)
    shift = side_offsets(prior.slots.values(), objects)
    by_product: dict[str, list[Slot]] = {}
    for s in prior.slots.values():
        by_product.setdefault(s.product_id, []).append(s)
    gaps, tol, unseen, ends = find_gaps(prior, spans, objects, matched, shift, depts, params.gaps)
    cands = [(g.slot, "confirmed") for g in gaps]
    planned = planogram_candidates(plan, prior, spans, objects, shift, depts, tol.tolerance_m)
    cands += [(f, "planogram") for f in planned]
    not_seen: list[NotSeen] = []
    if look is None:
        gaps = [Gap(s, b) for s, b in cands]
    else:
        # with the frames to look at, a long row not seen is judged facing by facing (the box makes it hidden),
        # and so are facings at a row's end past the run's last detection
        cands += [(x, "confirmed") for u in unseen for x in u.slots]
        cands += [(x, "confirmed") for x in ends]
        if params.gaps.look_at_detected:  # a detection may be a phantom over bare shelf
            cands += [
                (x, "detected")
                for x in detected_candidates(prior, matched, shift, spans, depts, params.gaps.look_at_misread)
            ]
        unseen = []
        gaps, not_seen = look(cands, shift, tol.tolerance_m)
    empty = {g.slot.slot for g in gaps}
    moves = find_moves(
        prior,
        matched,
        shift,
        depts,
        empty,
        unsure_probability=params.unsure_probability,
        min_move_probability=params.min_move_probability,
        min_move_m=params.min_move_m,
        min_margin=params.min_exchange_margin,
    )
    used = {o.object_id for o in matched.values()}
    # per side and level, the stretch the confirmed slots cover (run frame)
    known: dict[tuple[int, int], tuple[float, float]] = {}
    for x in prior.slots.values():
        a, b = known.get((x.side_id, x.level), (math.inf, -math.inf))
        d = shift.get(x.side_id, 0.0)
        known[(x.side_id, x.level)] = (min(a, x.start_m + d), max(b, x.end_m + d))
    new: list[NewProduct] = []
    for o in objects:
        centre = (o.start_m + o.end_m) / 2
        lo, hi = known.get((o.side_id, o.level), (math.inf, -math.inf))
        if o.probability < params.unsure_probability:
            new.append(NewProduct(o, "unsure"))
        elif o.product_id not in by_product and o.object_id not in used and not _in_changed(o.side_id, centre, depts):
            if lo <= centre <= hi:
                new.append(NewProduct(o, "new_to_store"))
            else:
                first.append(FirstSeen("product", o.side_id, o.level, o.start_m, o.end_m, o.product_id))
    if look is not None and params.check_new_products and new:  # a new product must show on the shelf
        bare = bare_objects([n.obj for n in new], objects, look, tol.tolerance_m, params.min_own_share)
        new = [n for n in new if n.obj.object_id not in bare]
    return depts, moves, gaps, new, tol, unseen, not_seen, first
