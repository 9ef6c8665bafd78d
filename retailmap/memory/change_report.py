"""The change report of a recorded store: its latest run against the confirmed state of the runs before it.

:func:`store_changes` reads the store's runs from the database, rebuilds the confirmed state from every run but
the latest (the same fold as ``history add``), judges gap candidates by the latest run's frames
(:func:`retailmap.memory.gap_evidence.run_evidence`), applies the rules of :func:`retailmap.memory.changes.compare`
and gathers the :class:`ChangeReport` with its warnings:

- facings not recognized and not shown empty by the frames (listed to check, never gaps);
- sides with confirmed departments the latest run did not segment, and stretches of them it did not film
  (:func:`not_filmed_stretches`): nothing there is compared;
- sides no earlier run segmented although its coverage says it filmed them (:func:`blind_sides`: the box in
  front, nothing recognized): the store holds nothing confirmed there, so what the latest run sees there is
  first seen, not a change, and a change there cannot be noticed.

The gap verdicts are kept in the database with the run (:mod:`retailmap.memory.facing_views`):
:func:`judge_new_run`, called by ``history add``, makes the new run's report once so its candidates are looked
at in its frames then; a later report reads the verdicts and decodes no video (unless other parameters or
another prior state ask about other facings, which are looked at and stored in turn).

:mod:`retailmap.memory.change_files` writes the report.
"""

from __future__ import annotations

import json
import logging
import sqlite3
from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError
from ..mapping.projection import ProjectionParams
from .changes import ChangeParams, FirstSeen, NewProduct, compare, confirmed_spans
from .confidence import ConfidenceParams
from .diff import DepartmentChange, subtract
from .facing_views import StoredViews
from .gap_evidence import NOT_SEEN_REASONS, NotSeen, run_evidence
from .gaps import Gap, GapTolerance, UnseenRow
from .history import store_id
from .moves import ProductMove
from .phantoms import earlier_runs
from .run_docs import ObjectRecord, SideRecord, SpanRecord
from .state import replay_state, run_ids, run_records, store_sides

log = logging.getLogger(__name__)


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
    facings_looked_at: int = 0  # gap candidates looked at in the frames (the others' verdicts were stored)
    first_seen: tuple[FirstSeen, ...] = ()


def _filmed_fractions(run_dir: Path) -> dict[int, float]:
    """Per side, the fraction ``process`` measured as filmed (``report.json`` ``coverage``); {} if unknown."""
    try:
        doc = json.loads((run_dir / "report.json").read_text(encoding="utf-8"))
        per_side = doc["coverage"]["per_side"]
        return {int(c["side_id"]): float(c["filmed_fraction"]) for c in per_side}
    except (OSError, ValueError, KeyError, TypeError):
        return {}


def blind_sides(conn: sqlite3.Connection, runs: list[int], sides: tuple[SideRecord, ...]) -> list[str]:
    """Warnings for sides the runs ``runs`` filmed (by coverage) but none of them segmented.

    "Filmed" is the camera's footprint; it does not say the shelf was seen: the movable box in front of a short
    side leaves it filmed 100 % with nothing recognized, so no department is confirmed there.
    """
    segmented = {
        int(r[0])
        for rid in runs
        for r in conn.execute("SELECT DISTINCT side_id FROM run_departments WHERE run_id = ?", (rid,))
    }
    filmed: dict[int, float] = {}
    for rid in runs:
        row = conn.execute("SELECT run_dir FROM runs WHERE id = ?", (rid,)).fetchone()
        for side, f in _filmed_fractions(Path(row[0])).items():
            filmed[side] = max(filmed.get(side, 0.0), f)
    return [
        f"side {s.side_id}: filmed {100 * filmed[s.side_id]:.0f} % by the earlier runs but nothing segmented "
        "there (view blocked?): nothing confirmed, a change there cannot be seen (first seen)"
        for s in sides
        if s.side_id not in segmented and filmed.get(s.side_id, 0.0) > 0
    ]  # fmt: skip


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
    stored = StoredViews(conn, runs[-1], p.views) if p.views.verify else None
    earlier = earlier_runs(conn, p.views) if p.views.verify and p.gaps.check_before else None
    plan, look, notes = run_evidence(run_dir, sides, levels, p.views, stored, earlier)
    depts, moves, gaps, new, tol, unseen, not_seen, first = compare(prior, sides, spans, objects, p, cp, plan, look)
    seqs = {int(r[0]): int(r[1]) for r in conn.execute("SELECT id, seq FROM runs WHERE store_id = ?", (sid,))}
    segmented = {s.side_id for s in spans}
    had = confirmed_spans(prior)
    unfilmed = tuple(sorted(set(had) - segmented))
    warnings = [*notes, *(u.warning() for u in unseen), *blind_sides(conn, runs[:-1], sides)]
    if not_seen:
        why = {r: sum(1 for n in not_seen if n.reason == r) for r in NOT_SEEN_REASONS}
        warnings.append(
            f"{len(not_seen)} facing(s) not recognized and not shown emptied by the frames, not reported as gaps "
            f"(check them): {why['stocked']} with packaging seen there, {why['hidden']} hidden or not seen whole"
            + (f", {why['no_frames']} not verifiable" if why["no_frames"] else "")
            + (f", {why['bare_before']} bare in the run that confirmed them too" if why["bare_before"] else "")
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
                        tol, tuple(unseen), tuple(not_seen),
                        0 if stored is None else stored.looked_at, tuple(first))  # fmt: skip


def judge_new_run(
    conn: sqlite3.Connection,
    store: str,
    params: ChangeParams | None = None,
    confidence: ConfidenceParams | None = None,
) -> ChangeReport | None:
    """Make the change report of a store's latest run once, so its gap verdicts are stored (``history add``).

    The report looks at its gap candidates in the run's frames and keeps what it saw
    (:mod:`retailmap.memory.facing_views`); ``changes`` then reads the verdicts instead of decoding the video.
    Returns the report, or None when the store has fewer than two runs (nothing to compare yet).
    """
    sid = store_id(conn, store)
    if sid is None or len(run_ids(conn, sid)) < 2:
        return None
    report = store_changes(conn, store, params, confidence)
    log.info("store %s: run %d's change report made, %d facing(s) looked at in its frames", store, report.run_seq,
             report.facings_looked_at)  # fmt: skip
    return report
