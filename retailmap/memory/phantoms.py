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
  missed. Confirmed facings the latest run matched to their own product are looked at too
  (:func:`detected_candidates`, basis ``detected``): one the latest run's frames show empty *and* the run
  that confirmed it shows stocked (printed packaging there) is a gap. Overriding a detection needs that
  positive evidence of the change; any other verdict leaves the facing as detected, listed nowhere.

Notes
-----
Both checks use the same bare-shelf test (:mod:`retailmap.memory.shelf_view`) on the same rectangle (the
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
) -> list[Slot]:
    """Confirmed slots the latest run matched to their own product: looked at in case it is a phantom.

    Only slots in a span the run segmented and outside changed department stretches (module notes).
    """
    out = []
    for sid, o in matched.items():
        s = prior.slots[sid]
        centre = (s.start_m + s.end_m) / 2 + shift.get(s.side_id, 0.0)
        placed = _in_spans(s.side_id, centre, spans) and not _in_changed(s.side_id, centre, depts)
        if o.product_id == s.product_id and placed:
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
