"""Gaps need evidence: the latest run's frames must show the shelf back where a facing should be.

:func:`~retailmap.memory.gaps.find_gaps` names the **candidates**: confirmed facings the latest run filmed
and did not recognize. Facings the planogram lists but no earlier run confirmed (a facing at a side's end the
base run missed) are candidates too (:func:`planogram_candidates`), judged against the plan: the store is
meant to hold them, so an empty one is out of stock. Every candidate is then looked at in the run's own frames
(:mod:`retailmap.memory.shelf_view`):

- ``empty`` (seen clear in enough frames, the plain shelf back showing): a **gap**;
- ``stocked`` (seen clear, printed packaging there that the run did not recognize) or ``not_seen`` (hidden
  behind something at laser height, or never whole in a frame): for a confirmed facing a :class:`NotSeen`
  item, listed to check and never a gap; a planned facing no run confirmed is then not listed at all
  (nothing is known to have changed there). Without the run's upload nothing can be verified: every
  confirmed candidate is ``not_seen`` (reason ``no_frames``) and the report warns.

Confirmed facings in rows too long to judge on detections alone
(:class:`~retailmap.memory.gaps.UnseenRow`: the box in front of a level) are candidates too, each looked at,
and so are confirmed facings the run matched to their own product (basis ``detected``: a detection may be a
phantom over bare shelf). A gap must have been stocked: each is checked against the frames of the run that
confirmed its facing, and one bare there too is listed (``bare_before``), not a gap
(:mod:`retailmap.memory.phantoms`).

The facing looked at is the candidate's interval shortened by the run's gap tolerance at both ends, from the
level's floor up to the product's height (catalog; packs stand on the shelf), so the rectangle holds only the
product's own place.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..catalog import load_catalog
from ..compliance import place_row
from ..errors import RetailmapError
from ..inputs import load_json
from ..planogram import PlanogramRow, read_planogram
from ..upload.records import PoseTrack, Upload
from .confidence import Slot, StoreState
from .diff import DepartmentChange
from .facing_views import FreshViews, StoredViews, ViewSource
from .gaps import Gap, _covered, _in_changed, _in_spans
from .phantoms import EarlierRuns, check_before, facing_for
from .run_docs import ObjectRecord, SideRecord, SpanRecord
from .shelf_view import Facing, FacingView, ViewParams, open_run_views

log = logging.getLogger(__name__)

#: Why a candidate is not a gap (:class:`NotSeen`; ``bare_before``: :mod:`retailmap.memory.phantoms`).
NOT_SEEN_REASONS = ("stocked", "hidden", "no_frames", "bare_before")


@dataclass(frozen=True, slots=True)
class NotSeen:
    """A candidate gap the run's frames do not show empty: ``reason`` in :data:`NOT_SEEN_REASONS`.

    ``slot`` is the facing (a confirmed slot, or for ``basis`` ``planogram`` a slot made from the plan's row,
    number -1); ``view`` what the frames showed (None without frames).
    """

    slot: Slot
    basis: str
    reason: str
    view: FacingView | None


def plan_slot(row: PlanogramRow, k: int, side: SideRecord, start_m: float, end_m: float) -> Slot:
    """Facing ``k`` of a planogram row placed on ``side`` at ``[start_m, end_m]`` (its row's interval) as a slot."""
    w = (end_m - start_m) / row.facings
    a, b = start_m + k * w, start_m + (k + 1) * w
    return Slot(-1, side.side_id, row.level, a, b, side.point((a + b) / 2), row.product_id, 0, 0.0, -1)


def _span_department(side: int, centre: float, spans: Sequence[SpanRecord]) -> str:
    """The department of the run's span holding ``centre`` on ``side`` ("" if none)."""
    return next((s.department_id for s in spans if s.side_id == side and s.start_m <= centre <= s.end_m), "")


def planogram_candidates(
    plan: Sequence[tuple[PlanogramRow, SideRecord, float, float]],
    prior: StoreState,
    spans: Sequence[SpanRecord],
    objects: Sequence[ObjectRecord],
    shift: Mapping[int, float],
    depts: Sequence[DepartmentChange],
    tol_m: float,
) -> list[Slot]:
    """Planned facings no earlier run confirmed where the latest run sees nothing (module notes).

    ``plan`` holds each planogram row with the run side it lies on and its interval there. A planned facing
    is a candidate when its centre lies in a department span the run segmented, of the row's department (when
    the planogram names one: where the run sees another department, say on a stretch no earlier run confirmed
    so a swap there could not be noticed, the plan no longer holds), outside changed department
    stretches, no confirmed slot on its level overlaps half of it, no object of its product is within half its
    width plus ``tol_m`` of its centre, and objects leave at least ``width - 2 tol_m`` (and half) of it free.
    """
    near: dict[tuple[int, int], list[ObjectRecord]] = {}
    for o in objects:
        near.setdefault((o.side_id, o.level), []).append(o)
    confirmed: dict[tuple[int, int], list[tuple[float, float]]] = {}
    for s in prior.slots.values():
        d = shift.get(s.side_id, 0.0)
        confirmed.setdefault((s.side_id, s.level), []).append((s.start_m + d, s.end_m + d))
    out = []
    for row, side, start, end in plan:
        for k in range(row.facings):
            f = plan_slot(row, k, side, start, end)
            a, b, key = f.start_m, f.end_m, (f.side_id, f.level)
            width, centre = b - a, (a + b) / 2
            if not _in_spans(f.side_id, centre, spans) or _in_changed(f.side_id, centre, depts):
                continue
            if row.department_id and _span_department(f.side_id, centre, spans) not in ("", row.department_id):
                continue  # the run sees another department there: the plan no longer holds, not out of stock
            if any(min(b, y) - max(a, x) > width / 2 for x, y in confirmed.get(key, [])):
                continue  # a confirmed slot holds it: judged as one
            objs = near.get(key, [])
            if any(o.product_id == f.product_id and abs((o.start_m + o.end_m) / 2 - centre) <= width / 2 + tol_m
                   for o in objs):  # fmt: skip
                continue
            if width - _covered(a, b, objs) >= max(width - 2 * tol_m, width / 2):
                out.append(f)
    return out


def judge_candidates(
    candidates: Sequence[tuple[Slot, str]],
    sides: Sequence[SideRecord],
    shift: Mapping[int, float],
    tol_m: float,
    levels: Sequence[tuple[float, float]],
    heights: Mapping[str, float],
    frames: tuple[Upload, PoseTrack] | None,
    params: ViewParams,
    stored: StoredViews | None = None,
) -> tuple[list[Gap], list[NotSeen]]:
    """Split candidate facings (slot, basis) into gaps and :class:`NotSeen` items by the run's frames.

    Parameters
    ----------
    candidates
        ``(slot, basis)``: a confirmed slot (``confirmed``: its interval in the confirmed frame, ``shift``
        applies) or a planned facing (``planogram``: already in the run's frame).
    levels
        ``(z_min, z_max)`` per shelf level (metres above the floor).
    heights
        Product heights (metres); a product not listed fills its level.
    frames
        ``(upload, poses)`` from :func:`retailmap.memory.shelf_view.open_run_views`, or None (no frames).
    stored
        The run's stored views (:class:`retailmap.memory.facing_views.StoredViews`): facings found there are
        not looked at again, the others are looked at in ``frames`` and stored.
    """
    return judge_facings(
        candidates, sides, shift, tol_m, levels, heights, lambda: frames, params, stored or FreshViews(params)
    )


def judge_facings(
    candidates: Sequence[tuple[Slot, str]],
    sides: Sequence[SideRecord],
    shift: Mapping[int, float],
    tol_m: float,
    levels: Sequence[tuple[float, float]],
    heights: Mapping[str, float],
    frames: Callable[[], tuple[Upload, PoseTrack] | None],
    params: ViewParams,
    stored: ViewSource,
    earlier: EarlierRuns | None = None,
    notes: list[str] | None = None,
) -> tuple[list[Gap], list[NotSeen]]:
    """:func:`judge_candidates` with the frames opened by ``frames()`` only when a facing is not in ``stored``.

    Basis ``detected`` (a confirmed slot the run matched to an object: :mod:`retailmap.memory.phantoms`)
    is a gap only where the frames show it empty, and never listed otherwise; so is basis ``new`` (a new
    product's own place, in the run's frame: :func:`retailmap.memory.phantoms.bare_objects`), whose "gap"
    means the object is a phantom. With ``earlier`` (the frames of
    the store's earlier runs by run id), the gaps are checked against the run that confirmed each facing
    (:func:`retailmap.memory.phantoms.check_before`; lines for ``notes``).
    """
    by_id = {s.side_id: s for s in sides}
    facings: list[Facing] = []
    for i, (s, basis) in enumerate(candidates):
        d = shift.get(s.side_id, 0.0) if basis not in ("planogram", "new") else 0.0
        f = facing_for(i, s, by_id.get(s.side_id), d, tol_m, levels, heights)
        if f is not None:
            facings.append(f)
    views, complete = stored.views(facings, frames)
    gaps: list[Gap] = []
    unseen: list[NotSeen] = []
    for i, (s, basis) in enumerate(candidates):
        v = views.get(i)
        if v is not None and v.verdict == "empty":
            gaps.append(Gap(s, basis, v))
        elif basis in ("planogram", "detected", "new"):
            continue  # not shown empty: nothing is known to have changed there (or the run saw it)
        elif v is None:
            unseen.append(NotSeen(s, basis, "hidden" if complete else "no_frames", None))
        else:
            unseen.append(NotSeen(s, basis, "stocked" if v.verdict == "stocked" else "hidden", v))
    if earlier is not None:
        gaps, phantoms = check_before(gaps, sides, tol_m, levels, heights, earlier, [] if notes is None else notes)
        unseen += [NotSeen(ph.gap.slot, ph.gap.basis, "bare_before", ph.gap.view) for ph in phantoms]
    return gaps, unseen


def run_inputs(run_dir: Path) -> dict[str, Path]:
    """The upload and catalog a run was processed from (``report.json`` ``inputs``), where they still are."""
    report = run_dir / "report.json"
    doc: Any = load_json(report) if report.exists() else {}
    out = {}
    for key in ("upload", "catalog"):
        value = (doc.get("inputs") or {}).get(key) if isinstance(doc, dict) else None
        if value:
            cands = [Path(value), run_dir / value, run_dir.parent / value]
            out[key] = next((c for c in cands if c.exists()), Path(value))
    return out


def plan_and_heights(
    catalog: Path | None, sides: Sequence[SideRecord]
) -> tuple[list[tuple[PlanogramRow, SideRecord, float, float]], dict[str, float], list[str]]:
    """The planogram beside the run's catalog (``planogram.csv``) placed on the sides, product heights, notes."""
    if catalog is None or not catalog.exists():
        return [], {}, [f"catalog {catalog} not found: no planogram, facings looked at up to their level's top"]
    notes: list[str] = []
    try:
        heights = {q.id: q.height_m for q in load_catalog(catalog, verify_images=False).products}
    except RetailmapError as exc:
        heights = {}
        notes.append(f"catalog not readable ({exc}): facings looked at up to their level's top")
    plan_file = catalog / "planogram.csv"
    if not plan_file.exists():
        return [], heights, notes
    try:
        rows = read_planogram(plan_file)
    except RetailmapError as exc:
        return [], heights, [*notes, f"planogram not used ({exc})"]
    plan = []
    for row in rows:
        got = place_row(row, sides)
        if got is not None:
            plan.append((row, *got))
    log.info("planogram %s: %d of %d rows placed on the store's sides", plan_file, len(plan), len(rows))
    return plan, heights, notes


def run_evidence(
    run_dir: Path,
    sides: Sequence[SideRecord],
    levels: Sequence[tuple[float, float]],
    views: ViewParams,
    stored: StoredViews | None = None,
    earlier: EarlierRuns | None = None,
) -> tuple[
    list[tuple[PlanogramRow, SideRecord, float, float]],
    Callable[[list[tuple[Slot, str]], Mapping[int, float], float], tuple[list[Gap], list[NotSeen]]] | None,
    list[str],
]:  # fmt: skip
    """What a recorded run offers to judge gap candidates: the placed planogram, the judge, notes for the report.

    The judge is None with ``views.verify`` false (gaps on detections alone). It takes the facings' views from
    ``stored`` where it has them and opens the run's upload only for the others (then stored); without the
    upload those are listed as ``no_frames`` and a note (appended to the returned list when the judge runs)
    says so. With ``earlier`` the gaps are checked against the runs that confirmed their facings
    (:mod:`retailmap.memory.phantoms`).
    """
    inputs = run_inputs(run_dir)
    plan, heights, notes = plan_and_heights(inputs.get("catalog"), sides)
    if not views.verify:
        notes.append("gaps not verified in the run's frames ([changes.views] verify = false): detections only")
        return plan, None, notes
    opened: list[tuple[Upload, PoseTrack] | None] = []

    def frames() -> tuple[Upload, PoseTrack] | None:
        if not opened:
            got = open_run_views(run_dir, inputs.get("upload"))
            if isinstance(got, str):
                notes.append(f"gaps not verified in the run's frames ({got}): every candidate is listed as not seen")
            opened.append(None if isinstance(got, str) else got)
        return opened[0]

    def look(
        cands: list[tuple[Slot, str]], shift: Mapping[int, float], tol_m: float
    ) -> tuple[list[Gap], list[NotSeen]]:
        return judge_facings(cands, sides, shift, tol_m, levels, heights, frames, views, stored or FreshViews(views),
                             earlier, notes)  # fmt: skip

    return plan, look, notes
