"""Detections the frames contradict: a gap is a facing that was stocked and is now bare.

The recognizer sometimes names a product over bare shelf: a lookalike of the neighbouring pack (same brand,
same family) read a little too wide, or spread into the empty stretch beside it. Such a **phantom** in either
run of a comparison breaks a gap rule that trusts detections:

- **in the run that confirmed the facing** (seed 49, unchanged store: the base run read Solqua Cherry over a
  0.22 m bare stretch beside the Solqua pack next to it; the latest run correctly saw nothing there and its
  frames showed the shelf back): the facing was never stocked, so its being bare now is no change. A
  confirmed candidate the latest run's frames show empty is therefore looked at again in the frames of the
  run that last saw it (:attr:`~retailmap.memory.confidence.Slot.last_seen_run`, the slot's interval in that
  run's own frame): where they show the shelf back too, it is not a gap but a :class:`PhantomBefore`, listed
  to check (reason ``bare_before``);
- **in the latest run** (seed 56: its recognizer read the emptied p0040 facing's own product over the bare
  shelf back, edge share 0 %): a facing the run "sees" is not a candidate on detections, so a real gap is
  missed. The phantom may name **another** product too (seed 69: the emptied p0025 facing read as p0029 at
  0.86, the emptied p0003 one as p0006 at 0.64, each over the bare back in 2 frames; the first was no move,
  the second a possible move that replaced p0003). Confirmed facings the latest run matched to any object
  are therefore looked at (:func:`detected_candidates`, basis ``detected``): one the latest run's frames
  show empty *and* the run that confirmed it shows stocked (printed packaging there) is a gap, and the
  object read there is no move (:func:`~retailmap.memory.moves.find_moves` skips gap slots). Overriding a
  detection needs that positive evidence of the change; any other verdict leaves the facing as detected,
  listed nowhere. A product really moved or exchanged into a facing puts its print there: ``stocked``, left
  alone.

A phantom in the latest run can also name a product **the store never held** (seed 59, unchanged store: the
run read p0028 at probability 1.0 in 2 frames over a 0.19 m bare stretch that the base run saw as bare, the
packs either side detected as well): reported as a new product, it is a change that never happened. A real
new product puts its print (or colour) on the shelf, so a new product's place is looked at in the frames too
(:func:`bare_objects`): the part of its interval no other object of its level covers (a phantom spreads over
its neighbours' edges: seed 59's object overlapped them by 4.6 and 8.5 cm, and its whole interval read
``stocked`` at 9 % edges from their print) where the frames show the plain shelf back (``empty``), it is not
reported. A new product whose own part the frames do not show empty (stocked, hidden, no frames, or mostly
covered by its neighbours' objects) is reported as before.

Notes
-----
Checks use the same bare-shelf test (:mod:`retailmap.memory.shelf_view`) on the same rectangle (the
facing's interval shortened by the latest run's gap tolerance, from its level's floor up to the product's
height): a facing is stocked where print puts more than ``max_edge_fraction`` of the rectangle's pixels on
edges, or where it is coloured (a plain pack: overriding detections first met seed 54's green pack seen in
part, 0.5-1.8 % edges but chroma 92-97; a shelf back is neutral). Looking at every detected facing costs
about 2.4 CPU s per run of the small store (3.9 against 1.5 s for ``history add``, seed 49). The earlier
run's verdicts are stored with that run (:mod:`retailmap.memory.facing_views`), so a later report opens its
video no more. When the earlier run's frames are gone, confirmed gaps stand as the latest
run's frames show them (with a note) and detected facings are not overridden.
"""

from __future__ import annotations

import logging
import math
import sqlite3
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..upload.records import PoseTrack, Upload
from .confidence import Slot, StoreState
from .diff import DepartmentChange
from .facing_views import FrameOpener, StoredViews, ViewSource
from .gaps import Gap, _in_changed, _in_spans
from .run_docs import ObjectRecord, SideRecord, SpanRecord
from .shelf_view import Facing, FacingView, ViewParams, open_run_views

log = logging.getLogger(__name__)


#: The frames of an earlier run by its id (``runs.id``): its view source and frame opener, None if unknown.
EarlierRuns = Callable[[int], tuple[ViewSource, FrameOpener] | None]


@dataclass(frozen=True, slots=True)
class PhantomBefore:
    """A confirmed candidate the latest run's frames show empty, shown empty by the confirming run too."""

    gap: Gap
    before: FacingView


def facing_for(
    key: int,
    slot: Slot,
    side: SideRecord | None,
    shift_m: float,
    tol_m: float,
    levels: Sequence[tuple[float, float]],
    heights: Mapping[str, float],
) -> Facing | None:
    """The rectangle looked at for ``slot`` (None: side or level unknown).

    Its interval (+ ``shift_m``) shortened by ``tol_m`` at both ends, from its level's floor up to its
    product's height.
    """
    if side is None or not 0 <= slot.level < len(levels):
        return None
    z0, z1 = levels[slot.level]
    top = min(z1, z0 + heights.get(slot.product_id, math.inf))
    return Facing(key, side, slot.start_m + shift_m + tol_m, slot.end_m + shift_m - tol_m, z0, top)


def detected_candidates(
    prior: StoreState,
    matched: Mapping[int, ObjectRecord],
    shift: Mapping[int, float],
    spans: Sequence[SpanRecord],
    depts: Sequence[DepartmentChange],
    any_product: bool = True,
) -> list[Slot]:
    """Confirmed slots the latest run matched to an object: looked at in case it is a phantom.

    With ``any_product`` false, only slots matched to their own product (the object there may also name
    another product: a misread phantom, module notes). Only slots in a span the run segmented and outside
    changed department stretches (module notes).
    """
    out = []
    for sid, o in matched.items():
        s = prior.slots[sid]
        centre = (s.start_m + s.end_m) / 2 + shift.get(s.side_id, 0.0)
        placed = _in_spans(s.side_id, centre, spans) and not _in_changed(s.side_id, centre, depts)
        if (any_product or o.product_id == s.product_id) and placed:
            out.append(s)
    return sorted(out, key=lambda s: s.slot)


def check_before(
    gaps: Sequence[Gap],
    sides: Sequence[SideRecord],
    tol_m: float,
    levels: Sequence[tuple[float, float]],
    heights: Mapping[str, float],
    earlier: EarlierRuns,
    notes: list[str],
) -> tuple[list[Gap], list[PhantomBefore]]:
    """Keep the gaps whose facing the run that confirmed it did not show empty (module notes).

    ``gaps`` are the candidates the latest run's frames showed empty, basis ``confirmed`` or ``detected``
    (others are kept as they are). Returns the gaps kept and the confirmed ones shown empty before;
    ``detected`` ones are kept only where the earlier run's frames showed the facing stocked. A run whose
    frames cannot be opened adds a line to ``notes``.
    """
    by_id = {s.side_id: s for s in sides}
    by_run: dict[int, list[int]] = {}
    for i, g in enumerate(gaps):
        if g.basis in ("confirmed", "detected"):
            by_run.setdefault(g.slot.last_seen_run, []).append(i)
    before: dict[int, FacingView] = {}
    for run, idx in sorted(by_run.items()):
        got = earlier(run)
        facings = [f for i in idx if (f := facing_for(i, gaps[i].slot, by_id.get(gaps[i].slot.side_id), 0.0, tol_m,
                                                      levels, heights)) is not None]  # fmt: skip
        views, complete = got[0].views(facings, got[1]) if got is not None else ({}, False)
        if not complete or got is None:
            notes.append(f"gaps not checked against the frames of the run that confirmed them (run {run}): "
                         "its upload is not available")  # fmt: skip
        before.update(views)
    kept: list[Gap] = []
    phantoms: list[PhantomBefore] = []
    for i, g in enumerate(gaps):
        v = before.get(i)
        if g.basis == "detected":
            if v is not None and v.verdict == "stocked":
                kept.append(g)
        elif g.basis == "confirmed" and v is not None and v.verdict == "empty":
            phantoms.append(PhantomBefore(g, v))
        else:
            kept.append(g)
    if phantoms:
        log.info("%d gap candidate(s) were bare in the run that confirmed them too: not gaps", len(phantoms))
    return kept, phantoms


def earlier_runs(conn: sqlite3.Connection, params: ViewParams) -> EarlierRuns:
    """The frames of a store's earlier runs by run id, from the database (their verdicts stored with them)."""
    from .gap_evidence import run_inputs  # gap_evidence judges with this module

    cache: dict[int, tuple[ViewSource, FrameOpener] | None] = {}

    def get(run_id: int) -> tuple[ViewSource, FrameOpener] | None:
        if run_id not in cache:
            row = conn.execute("SELECT run_dir FROM runs WHERE id = ?", (run_id,)).fetchone()
            cache[run_id] = None if row is None else (StoredViews(conn, run_id, params), _opener(Path(row[0])))
        return cache[run_id]

    def _opener(run_dir: Path) -> FrameOpener:
        opened: list[tuple[Upload, PoseTrack] | None] = []

        def frames() -> tuple[Upload, PoseTrack] | None:
            if not opened:
                got = open_run_views(run_dir, run_inputs(run_dir).get("upload"))
                opened.append(None if isinstance(got, str) else got)
            return opened[0]

        return frames

    return get


def own_part(obj: ObjectRecord, objects: Sequence[ObjectRecord], min_share: float) -> tuple[float, float] | None:
    """The longest part of ``obj``'s interval no other object of its side and level covers.

    None when that part is shorter than ``min_share`` of the object's width (the object lies mostly over
    others: its own place cannot be looked at alone).
    """
    parts = [(obj.start_m, obj.end_m)]
    for o in objects:
        if o.object_id == obj.object_id or o.side_id != obj.side_id or o.level != obj.level:
            continue
        parts = [q for x, y in parts for q in ((x, min(y, o.start_m)), (max(x, o.end_m), y)) if q[1] - q[0] > 1e-9]
    best = max(parts, key=lambda q: q[1] - q[0], default=None)
    if best is None or best[1] - best[0] < min_share * (obj.end_m - obj.start_m):
        return None
    return best


def bare_objects(
    cands: Sequence[ObjectRecord],
    objects: Sequence[ObjectRecord],
    look: Callable[[list[tuple[Slot, str]], Mapping[int, float], float], tuple[list[Gap], list[Any]]],
    tol_m: float,
    min_share: float,
) -> set[int]:
    """The ids of the objects of ``cands`` whose own place the run's frames show bare (module notes).

    ``look`` judges facings (:func:`retailmap.memory.gap_evidence.judge_facings` bound to the run); the
    objects are looked at with basis ``new`` (the run's own frame: no shift, no earlier run) and the parts
    :func:`own_part` gives.
    """
    facings: list[tuple[Slot, str]] = []
    ids: dict[tuple[int, int, float, float], int] = {}
    for o in cands:
        part = own_part(o, objects, min_share)
        if part is None:
            continue
        a, b = part
        slot = Slot(-1, o.side_id, o.level, a, b, o.position, o.product_id, 0, 0.0, -1)
        facings.append((slot, "new"))
        ids[(o.side_id, o.level, a, b)] = o.object_id
    if not facings:
        return set()
    gaps, _ = look(facings, {}, tol_m)
    out = {ids[k] for g in gaps if g.basis == "new" and (k := (g.slot.side_id, g.slot.level, g.slot.start_m,
                                                                g.slot.end_m)) in ids}  # fmt: skip
    if out:
        log.info("%d new product(s) read over bare shelf (phantoms): not reported", len(out))
    return out
