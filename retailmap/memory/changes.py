"""What changed in a store: its latest run against the confirmed state of the runs before it.

:func:`store_changes` rebuilds the confirmed state from every run but the latest (the same fold as
``history add``), then compares:

- **departments**: the confirmed stretches against the latest run's department spans, per side it segmented
  (:func:`retailmap.memory.diff.department_changes`: moved, grown, shrunk, added, removed);
- **products moved**: a confirmed product slot where the latest run sees another product, which has left
  one of its own confirmed places (it came from there);
- **gaps** (out of stock): confirmed slots in the stretch of a side the latest run filmed where it sees
  nothing, outside changed department stretches;
- **new products**: objects of a product the store never held, or recognized too unsurely to name.

The report is a :class:`ChangeReport`; :mod:`retailmap.memory.change_files` writes it.
"""

from __future__ import annotations

import math
import sqlite3
from dataclasses import dataclass

from ..config import check
from ..errors import InputError
from .confidence import ConfidenceParams, Slot, StoreState, filmed_intervals, match_objects, physical_objects
from .diff import DepartmentChange, department_changes
from .history import store_id
from .run_docs import ObjectRecord, SideRecord, SpanRecord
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
        A product seen at another product's confirmed place counts as moved there only when recognized with
        at least this probability (and the replaced product is not among its likely labels).
    unsure_probability
        Objects recognized below this probability are reported as unknown products.
    edge_margin_m
        Confirmed slots within this distance of the ends of the stretch the run filmed are not reported as
        gaps (the film may have started or ended there).
    max_missing_facings
        More confirmed facings than this unseen in a row on one level are not gaps but a stretch the run did
        not really see (the movable box in front of it, a blurred stretch): a warning instead.
    neighbour_m
        A gap needs a product seen on its level within this distance of it: the spot was filmed.
    """

    min_department_change_m: float = 0.45
    min_move_probability: float = 0.5
    unsure_probability: float = 0.2
    edge_margin_m: float = 0.05
    max_missing_facings: int = 2
    neighbour_m: float = 0.3

    def __post_init__(self) -> None:
        check(self.min_department_change_m > 0, "min_department_change_m must be > 0")
        check(0 <= self.min_move_probability <= 1, "min_move_probability must be in [0, 1]")
        check(0 <= self.unsure_probability <= 1, "unsure_probability must be in [0, 1]")
        check(self.edge_margin_m >= 0, "edge_margin_m must be >= 0")
        check(self.max_missing_facings >= 1, "max_missing_facings must be >= 1")
        check(self.neighbour_m >= 0, "neighbour_m must be >= 0")


@dataclass(frozen=True, slots=True)
class ProductMove:
    """``product_id`` now at ``to`` (where the store had ``replaced_id``); ``origin`` its nearest old slot."""

    product_id: str
    to: ObjectRecord
    replaced_id: str
    origin: Slot | None


@dataclass(frozen=True, slots=True)
class Gap:
    """An empty facing: the confirmed ``slot`` (its product expected there) not seen by the latest run."""

    slot: Slot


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
    moves: tuple[ProductMove, ...]
    gaps: tuple[Gap, ...]
    new_products: tuple[NewProduct, ...]
    unfilmed_sides: tuple[int, ...]
    warnings: tuple[str, ...]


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


def _in_changed(side: int, centre: float, changes: list[DepartmentChange]) -> bool:
    return any(c.side_id == side and c.start_m - 0.05 <= centre <= c.end_m + 0.05 for c in changes)


def _nearest(slots: list[Slot], o: ObjectRecord) -> Slot | None:
    def dist(s: Slot) -> float:
        return math.hypot(s.position[0] - o.position[0], s.position[1] - o.position[1])

    return min(slots, key=dist) if slots else None


def _gaps(
    prior: StoreState,
    objects: tuple[ObjectRecord, ...],
    matched: dict[int, ObjectRecord],
    depts: list[DepartmentChange],
    params: ChangeParams,
) -> tuple[list[Gap], list[str]]:
    """Confirmed slots the run filmed but did not see (see :class:`ChangeParams` for the two guards)."""
    filmed = filmed_intervals(objects)
    seen: dict[tuple[int, int], list[ObjectRecord]] = {}
    for o in objects:
        seen.setdefault((o.side_id, o.level), []).append(o)
    rows: dict[tuple[int, int], list[Slot]] = {}
    for s in prior.slots.values():
        rows.setdefault((s.side_id, s.level), []).append(s)
    gaps: list[Gap] = []
    warnings: list[str] = []
    for (side, level), slots in sorted(rows.items()):
        if side not in filmed:
            continue
        lo, hi = filmed[side]
        slots.sort(key=lambda s: s.start_m)
        runs: list[list[Slot]] = [[]]
        for s in slots:
            centre = (s.start_m + s.end_m) / 2
            inside = lo + params.edge_margin_m <= centre <= hi - params.edge_margin_m
            if s.slot in matched or not inside or _in_changed(side, centre, depts):
                runs.append([])
            else:
                runs[-1].append(s)
        near = seen.get((side, level), [])
        for run in runs:
            if not run:
                continue
            if len(run) > params.max_missing_facings:
                warnings.append(
                    f"side {side} level {level}: {len(run)} confirmed facings in a row not seen at "
                    f"{run[0].start_m:.2f}-{run[-1].end_m:.2f} m (occluded or not filmed?); not reported as gaps"
                )
                continue
            a, b = run[0].start_m, run[-1].end_m
            if any(a - params.neighbour_m <= o.end_m and o.start_m <= b + params.neighbour_m for o in near):
                gaps.extend(Gap(s) for s in run)
    return gaps, warnings


def compare(
    prior: StoreState,
    sides: tuple[SideRecord, ...],
    spans: tuple[SpanRecord, ...],
    objects: tuple[ObjectRecord, ...],
    params: ChangeParams,
    confidence: ConfidenceParams,
) -> tuple[list[DepartmentChange], list[ProductMove], list[Gap], list[NewProduct], list[str]]:
    """Compare one run with a confirmed state (the rules of the module notes)."""
    objects = physical_objects(objects)
    before = confirmed_spans(prior)
    after: dict[int, list[tuple[str, float, float]]] = {}
    for sp in spans:
        after.setdefault(sp.side_id, []).append((sp.department_id, sp.start_m, sp.end_m))
    depts = department_changes(before, after, params.min_department_change_m)
    matched = match_objects(prior.slots.values(), objects, confidence)
    by_product: dict[str, list[Slot]] = {}
    for s in prior.slots.values():
        by_product.setdefault(s.product_id, []).append(s)
    moves: list[ProductMove] = []

    def still_there(x: Slot) -> bool:
        seen = matched.get(x.slot)
        return seen is not None and seen.product_id == x.product_id

    for sid, o in sorted(matched.items()):
        s = prior.slots[sid]
        centre = (o.start_m + o.end_m) / 2
        if o.product_id == s.product_id or _in_changed(o.side_id, centre, depts):
            continue
        likely = {pid for pid, pr in o.probs if pr >= 0.1}
        if o.probability < params.min_move_probability or s.product_id in likely:
            continue
        # moved from where the store had it and no longer has it; a product still seen at all its places
        # has not moved (this object is a misrecognized neighbour)
        left = [x for x in by_product.get(o.product_id, []) if x.slot != sid and not still_there(x)]
        if left:
            moves.append(ProductMove(o.product_id, o, s.product_id, _nearest(left, o)))
    gaps, warnings = _gaps(prior, objects, matched, depts, params)
    used = {o.object_id for o in matched.values()}
    new: list[NewProduct] = []
    for o in objects:
        if o.probability < params.unsure_probability:
            new.append(NewProduct(o, "unsure"))
        elif (
            o.product_id not in by_product
            and o.object_id not in used
            and not _in_changed(o.side_id, (o.start_m + o.end_m) / 2, depts)
        ):
            new.append(NewProduct(o, "new_to_store"))
    return depts, moves, gaps, new, warnings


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
    depts, moves, gaps, new, gap_warnings = compare(prior, sides, spans, objects, p, cp)
    seqs = {int(r[0]): int(r[1]) for r in conn.execute("SELECT id, seq FROM runs WHERE store_id = ?", (sid,))}
    segmented = {s.side_id for s in spans}
    had = set(confirmed_spans(prior))
    unfilmed = tuple(sorted(had - segmented))
    warnings = list(gap_warnings)
    if unfilmed:
        warnings.append(
            f"{len(unfilmed)} side(s) with confirmed departments were not segmented in the latest run "
            f"(not compared): {', '.join(map(str, unfilmed))}"
        )
    return ChangeReport(store, runs[-1], seqs[runs[-1]], tuple(seqs[r] for r in runs[:-1]), sides, tuple(depts),
                        tuple(moves), tuple(gaps), tuple(new), unfilmed, tuple(warnings))  # fmt: skip
