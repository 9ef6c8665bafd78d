"""What changed in a store: its latest run against the confirmed state of the runs before it.

:func:`store_changes` rebuilds the confirmed state from every run but the latest (the same fold as
``history add``), then compares:

- **departments**: the confirmed stretches against the latest run's department spans, per side it segmented
  (:func:`retailmap.memory.diff.department_changes`: moved, grown, shrunk, added, removed);
- **products moved**: confirmed and possible moves (:mod:`retailmap.memory.moves`);
- **gaps** (out of stock): confirmed slots in the stretch of a side the latest run filmed where it sees
  nothing, outside changed department stretches, with a tolerance from the run's measured position noise
  (:mod:`retailmap.memory.gaps`);
- **new products**: objects of a product the store never held, where the earlier runs saw the shelf (within
  the stretch their confirmed slots cover on that side: a place no run saw before is not compared, like a
  stretch not filmed), or recognized too unsurely to name;
- **not filmed**: stretches of confirmed departments the latest run did not segment (a side it did not film,
  or a stretch ``process`` cut out as unfilmed); nothing there is compared, and each is named in a warning.

The report is a :class:`ChangeReport`; :mod:`retailmap.memory.change_files` writes it.
"""

from __future__ import annotations

import logging
import math
import sqlite3
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from ..config import check
from ..errors import InputError
from ..mapping.projection import ProjectionParams
from ..planogram import PlanogramRow
from .confidence import ConfidenceParams, Slot, StoreState
from .diff import DepartmentChange, department_changes, subtract
from .gap_evidence import NotSeen, planogram_candidates, run_evidence
from .gaps import Gap, GapParams, GapTolerance, UnseenRow, _in_changed, find_gaps
from .history import store_id
from .matching import match_objects, physical_objects, side_offsets
from .moves import ProductMove, find_moves
from .run_docs import ObjectRecord, SideRecord, SpanRecord
from .shelf_view import ViewParams
from .state import replay_state, run_ids, run_records, store_sides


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
    gaps: GapParams = field(default_factory=GapParams)
    views: ViewParams = field(default_factory=ViewParams)
    shelf_levels_m: tuple[tuple[float, float], ...] = ()

    def __post_init__(self) -> None:
        check(self.min_department_change_m > 0, "min_department_change_m must be > 0")
        check(0 <= self.min_move_probability <= 1, "min_move_probability must be in [0, 1]")
        check(self.min_move_m >= 0, "min_move_m must be >= 0")
        check(0 <= self.unsure_probability <= 1, "unsure_probability must be in [0, 1]")
        check(isinstance(self.gaps, GapParams), "gaps must be a GapParams ([changes.gaps] table)")
        check(isinstance(self.views, ViewParams), "views must be a ViewParams ([changes.views] table)")
        check(all(len(lv) == 2 and lv[0] < lv[1] for lv in self.shelf_levels_m), "shelf levels need z_min < z_max")
        object.__setattr__(self, "shelf_levels_m", tuple(tuple(map(float, lv)) for lv in self.shelf_levels_m))


log = logging.getLogger(__name__)

#: Judges gap candidates ``(slot, basis)`` given the run's shift per side and the gap tolerance.
Look = Callable[[list[tuple[Slot, str]], Mapping[int, float], float], tuple[list[Gap], list[NotSeen]]]


@dataclass(frozen=True, slots=True)
class NewProduct:
    """An object of a product new to the store (``reason`` ``new_to_store``) or too unsure (``unsure``)."""

    obj: ObjectRecord
    reason: str


@dataclass(frozen=True, slots=True, eq=False)
class ChangeReport:
    """The changes of store ``store``'s latest run (``run_seq``) against runs ``base_seqs``."""

    store: str
    run_id: int
    run_seq: int
    base_seqs: tuple[int, ...]
    sides: tuple[SideRecord, ...]
    departments: tuple[DepartmentChange, ...]
    moves: tuple[ProductMove, ...]  # confirmed and possible (``ProductMove.confirmed``)
    gaps: tuple[Gap, ...]
    new_products: tuple[NewProduct, ...]
    unfilmed_sides: tuple[int, ...]
    warnings: tuple[str, ...]
    not_filmed: tuple[tuple[int, float, float], ...] = ()
    gap_tolerance: GapTolerance | None = None
    unseen: tuple[UnseenRow, ...] = ()
    not_seen: tuple[NotSeen, ...] = ()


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


def not_filmed_stretches(
    confirmed: dict[int, list[tuple[str, float, float]]], spans: tuple[SpanRecord, ...], min_m: float
) -> list[tuple[int, float, float]]:
    """``(side, start_m, end_m)`` of confirmed departments the latest run's spans leave out (``>= min_m``)."""
    out = []
    for side, items in sorted(confirmed.items()):
        cover = [(sp.start_m, sp.end_m) for sp in spans if sp.side_id == side]
        for a, b in subtract([(a, b) for _d, a, b in items], cover):
            if b - a >= min_m:
                out.append((side, a, b))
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
    list[NotSeen],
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
        confirmed facings not seen (not judged) and the candidates the frames did not show empty.
    """
    objects = physical_objects(objects)
    before = confirmed_spans(prior)
    after: dict[int, list[tuple[str, float, float]]] = {}
    for sp in spans:
        after.setdefault(sp.side_id, []).append((sp.department_id, sp.start_m, sp.end_m))
    depts = department_changes(before, after, params.min_department_change_m)
    matched = match_objects(prior.slots.values(), objects, confidence)
    shift = side_offsets(prior.slots.values(), objects)
    by_product: dict[str, list[Slot]] = {}
    for s in prior.slots.values():
        by_product.setdefault(s.product_id, []).append(s)
    gaps, tol, unseen = find_gaps(prior, spans, objects, matched, shift, depts, params.gaps)
    cands = [(g.slot, "confirmed") for g in gaps]
    planned = planogram_candidates(plan, prior, spans, objects, shift, depts, tol.tolerance_m)
    cands += [(f, "planogram") for f in planned]
    not_seen: list[NotSeen] = []
    if look is None:
        gaps = [Gap(s, b) for s, b in cands]
    else:
        # with the frames to look at, a long row not seen is judged facing by facing (the box makes it hidden)
        cands += [(x, "confirmed") for u in unseen for x in u.slots]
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
    )
    used = {o.object_id for o in matched.values()}
    known: dict[int, tuple[float, float]] = {}  # per side, the stretch the confirmed slots cover (run frame)
    for x in prior.slots.values():
        a, b = known.get(x.side_id, (math.inf, -math.inf))
        d = shift.get(x.side_id, 0.0)
        known[x.side_id] = (min(a, x.start_m + d), max(b, x.end_m + d))
    new: list[NewProduct] = []
    for o in objects:
        centre = (o.start_m + o.end_m) / 2
        lo, hi = known.get(o.side_id, (math.inf, -math.inf))
        if o.probability < params.unsure_probability:
            new.append(NewProduct(o, "unsure"))
        elif (
            o.product_id not in by_product
            and o.object_id not in used
            and lo <= centre <= hi
            and not _in_changed(o.side_id, centre, depts)
        ):
            new.append(NewProduct(o, "new_to_store"))
    return depts, moves, gaps, new, tol, unseen, not_seen


def store_changes(
    conn: sqlite3.Connection,
    store: str,
    params: ChangeParams | None = None,
    confidence: ConfidenceParams | None = None,
) -> ChangeReport:
    """The changes of a store's latest run against the confirmed state of its earlier runs.

    Raises
    ------
    InputError
        If the store is unknown or has fewer than two runs.
    """
    p = params or ChangeParams()
    cp = confidence or ConfidenceParams()
    sid = store_id(conn, store)
    if sid is None:
        raise InputError(f"store {store!r} is not in the database")
    runs = run_ids(conn, sid)
    if len(runs) < 2:
        raise InputError(f"store {store!r} has {len(runs)} run(s); a change report needs at least two")
    prior = replay_state(conn, sid, runs[:-1], cp)
    spans, objects = run_records(conn, runs[-1])
    probs: dict[int, list[tuple[str, float]]] = {}
    for r in conn.execute(
        "SELECT object_id, product_id, probability FROM run_object_probs WHERE run_id = ?", (runs[-1],)
    ):
        probs.setdefault(int(r[0]), []).append((r[1], float(r[2])))
    objects = tuple(
        ObjectRecord(o.object_id, o.side_id, o.level, o.start_m, o.end_m, o.position, o.product_id, o.probability,
                     o.observations, tuple(probs.get(o.object_id, ())))
        for o in objects
    )  # fmt: skip
    sides = store_sides(conn, sid)
    run_dir = Path(conn.execute("SELECT run_dir FROM runs WHERE id = ?", (runs[-1],)).fetchone()[0])
    levels = p.shelf_levels_m or ProjectionParams().shelf_levels_m
    plan, look, notes = run_evidence(run_dir, sides, levels, p.views)
    depts, moves, gaps, new, tol, unseen, not_seen = compare(prior, sides, spans, objects, p, cp, plan, look)
    seqs = {int(r[0]): int(r[1]) for r in conn.execute("SELECT id, seq FROM runs WHERE store_id = ?", (sid,))}
    segmented = {s.side_id for s in spans}
    had = confirmed_spans(prior)
    unfilmed = tuple(sorted(set(had) - segmented))
    warnings = [*notes, *(u.warning() for u in unseen)]
    if not_seen:
        why = {r: sum(1 for n in not_seen if n.reason == r) for r in ("stocked", "hidden", "no_frames")}
        warnings.append(
            f"{len(not_seen)} facing(s) not recognized but not shown empty by the frames, not reported as gaps "
            f"(check them): {why['stocked']} with packaging seen there, {why['hidden']} hidden or not seen whole"
            + (f", {why['no_frames']} not verifiable" if why["no_frames"] else "")
        )
    if unfilmed:
        warnings.append(
            f"{len(unfilmed)} side(s) with confirmed departments were not segmented in the latest run "
            f"(not filmed, not compared): {', '.join(map(str, unfilmed))}"
        )
    holes = not_filmed_stretches(had, spans, p.min_department_change_m)
    for side, a, b in holes:
        if side not in unfilmed:
            warnings.append(f"side {side}: {a:.2f}-{b:.2f} m not filmed in the latest run (not compared)")
    return ChangeReport(store, runs[-1], seqs[runs[-1]], tuple(seqs[r] for r in runs[:-1]), sides, tuple(depts),
                        tuple(moves), tuple(gaps), tuple(new), unfilmed, tuple(warnings), tuple(holes),
                        tol, tuple(unseen), tuple(not_seen))  # fmt: skip
