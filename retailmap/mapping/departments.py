"""Department segmentation of a shelf side by dynamic programming (paper IV-D).

The soft objects of one side, ordered along it, form a string ``S_1 .. S_n``; the segmentation cuts it into at
most ``kmax`` runs, each labelled with one department, maximizing the total log-probability that each object
belongs to its run's department, minus a penalty per run.
"""

from __future__ import annotations

import itertools
import logging
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
import numpy.typing as npt

from ..catalog import Catalog
from ..config import check
from ..geometry import FloatArray
from ..shelves.records import ShelfSide
from .records import DepartmentSpan, SoftObject

log = logging.getLogger(__name__)


@dataclass(frozen=True, slots=True)
class SegmentationParams:
    """Parameters of the department segmentation.

    Attributes
    ----------
    max_departments_per_side
        ``kmax`` of the recurrence.
    segment_penalty
        Log-likelihood (nats) a run must gain to be worth a new department boundary. Without it the recurrence
        always prefers ``kmax`` runs, because cutting a run never lowers ``max_t score``.
    prob_floor
        Floor on the probability that an object belongs to a department, so one misrecognized object costs a
        bounded ``log(prob_floor)`` rather than vetoing its true department.
    posterior_power
        The object's product probabilities are raised to this power and renormalized before they are summed
        into department membership (1 is the paper's plain sum). NBNN spreads some of an object's probability
        over lookalike products (same brand, other packs), and where those belong to another department their
        runners-up add up, object after object, into a wrong boundary; the power sharpens each object towards
        its label while keeping its alternatives.
    section_width_m
        If set, department boundaries snap to the nearest multiple of this standard section width (measured from
        the side's start), as retail shelving is built from standard sections.
    extend_to_side_ends
        Let the first and last departments reach the ends of the side (shelving has no unlabelled ends).
    """

    max_departments_per_side: int = 12
    segment_penalty: float = 3.0
    prob_floor: float = 0.02
    posterior_power: float = 2.0
    section_width_m: float | None = None
    extend_to_side_ends: bool = True

    def __post_init__(self) -> None:
        check(self.max_departments_per_side >= 1, "max_departments_per_side must be >= 1")
        check(self.segment_penalty >= 0, "segment_penalty must be >= 0")
        check(0 < self.prob_floor < 1, "prob_floor must be in (0, 1)")
        check(1 <= self.posterior_power <= 10, "posterior_power must be in [1, 10]")
        check(self.section_width_m is None or self.section_width_m > 0, "section_width_m must be positive")


def allowed_matrix(catalog: Catalog) -> npt.NDArray[np.bool_]:
    """``(P, T)`` bool: product ``p`` (catalog order) may stand in department ``t`` (catalog order)."""
    index = {d.id: t for t, d in enumerate(catalog.departments)}
    out = np.zeros((len(catalog.products), len(catalog.departments)), dtype=bool)
    for p, prod in enumerate(catalog.products):
        for d in prod.departments:
            out[p, index[d]] = True
    return out


def membership_logp(probs: FloatArray, allowed: npt.NDArray[np.bool_], floor: float, power: float = 1.0) -> FloatArray:
    """``(n, T)`` log-probability that each object belongs to each department.

    Parameters
    ----------
    probs
        ``(n, P)`` product probabilities of the side's objects (rows sum to 1).
    allowed
        ``(P, T)`` which product may stand in which department (:func:`allowed_matrix`).
    floor
        Lower clip of the membership probability.
    power
        Sharpening exponent ``gamma`` (1: none).

    Notes
    -----
    ``Q(p) = P(p)^gamma / sum_q P(q)^gamma`` and ``P(object in t) = sum_{p allowed in t} Q(p)``: a product
    shared by several departments supports all of them. Clipped below at ``floor``.
    """
    q = np.asarray(probs, dtype=np.float64)
    if power != 1.0:
        q = q**power
        q = q / np.maximum(q.sum(axis=1, keepdims=True), np.finfo(np.float64).tiny)
    member = q @ allowed.astype(np.float64)
    return np.asarray(np.log(np.clip(member, floor, 1.0)), dtype=np.float64)


def segment_string(logp: FloatArray, kmax: int, penalty: float) -> list[tuple[int, int, int]]:
    r"""Optimal segmentation of a string of objects into labelled runs.

    Parameters
    ----------
    logp
        ``(n, T)`` log-probability of object ``i`` belonging to department ``t``.
    kmax
        Most runs allowed.
    penalty
        Subtracted once per run.

    Returns
    -------
    list of (start, stop, t)
        Runs ``start .. stop - 1`` (object indices) in order with their department index.

    Notes
    -----
    With prefix sums ``L_t(j) = sum_{i < j} logp[i, t]``, ``score(i+1 .. j, t) = L_t(j) - L_t(i)`` and

    .. math:: opt(j, 0) = 0 \\text{ if } j = 0 \\text{ else } -\\infty, \\quad
              opt(j, k) = \\max_{0 \\le i < j} [opt(i, k-1) + \\max_t score(i+1 .. j, t) - \\lambda],

    answer ``max_{k <= kmax} opt(n, k)``, recovered by traceback: ``O(kmax n^2 T)``.
    """
    n, _ = logp.shape
    if n == 0:
        return []
    kmax = min(kmax, n)
    prefix = np.vstack([np.zeros((1, logp.shape[1])), np.cumsum(logp, axis=0)])
    # best[i, j] = max_t score of objects i .. j-1, arg[i, j] its department
    diff = prefix[None, :, :] - prefix[:, None, :]
    best = diff.max(axis=2) - penalty
    arg = diff.argmax(axis=2)
    opt = np.full((kmax + 1, n + 1), -np.inf)
    back = np.zeros((kmax + 1, n + 1), dtype=np.int64)
    opt[0, 0] = 0.0
    upper = np.triu(np.ones((n + 1, n + 1), dtype=bool), k=1)
    for k in range(1, kmax + 1):
        cand = np.where(upper, opt[k - 1][:, None] + best, -np.inf)  # cand[i, j]
        back[k] = np.argmax(cand, axis=0)
        opt[k] = cand[back[k], np.arange(n + 1)]
    k = int(np.argmax(opt[:, n]))
    runs = []
    j = n
    while k > 0:
        i = int(back[k, j])
        runs.append((i, j, int(arg[i, j])))
        j, k = i, k - 1
    return runs[::-1]


def _boundaries(
    objects: Sequence[SoftObject], runs: list[tuple[int, int, int]], side_length: float, params: SegmentationParams
) -> list[float]:
    """Stretch ends ``[b_0, ..., b_k]`` from the objects' extents, optionally snapped to section multiples."""
    first = objects[runs[0][0]].start_m
    last = objects[runs[-1][1] - 1].end_m
    cuts = [first if not params.extend_to_side_ends else 0.0]
    for (_, stop, _), (start, _, _) in itertools.pairwise(runs):
        b = 0.5 * (objects[stop - 1].end_m + objects[start].start_m)
        w = params.section_width_m
        if w is not None:
            snapped = round(b / w) * w
            # never let snapping swallow a run: keep the boundary between the two runs' objects
            if objects[stop - 1].along_m < snapped < objects[start].along_m:
                b = snapped
        cuts.append(b)
    cuts.append(side_length if params.extend_to_side_ends else last)
    cuts = [float(np.clip(c, 0.0, side_length)) if params.extend_to_side_ends else float(c) for c in cuts]
    return cuts


def segment_side(
    side_id: int,
    shelf_id: int,
    side_length: float,
    objects: Sequence[SoftObject],
    catalog: Catalog,
    params: SegmentationParams | None = None,
) -> tuple[list[DepartmentSpan], list[SoftObject]]:
    """Segment one shelf side into departments and relabel objects to products their department allows.

    Parameters
    ----------
    side_id, shelf_id
        The side and its shelf (copied into the spans).
    side_length
        Length of the side's face in metres.
    objects
        The side's soft objects, any order.
    catalog
        Defines products, departments and which products each department may hold.
    params
        Segmentation parameters.

    Returns
    -------
    spans, objects
        The department stretches in order along the side, and the objects (sorted along the side) with
        probabilities restricted to their department's products where their most likely product cannot stand
        there (the paper's relabelling step).
    """
    params = params or SegmentationParams()
    objs = sorted(objects, key=lambda o: o.along_m)
    if not objs:
        return [], []
    allowed = allowed_matrix(catalog)
    probs = np.stack([o.probs for o in objs])
    runs = segment_string(
        membership_logp(probs, allowed, params.prob_floor, params.posterior_power),
        params.max_departments_per_side,
        params.segment_penalty,
    )
    cuts = _boundaries(objs, runs, side_length, params)
    spans = []
    relabelled: list[SoftObject] = []
    for (start, stop, t), a, b in zip(runs, cuts[:-1], cuts[1:], strict=True):
        spans.append(DepartmentSpan(side_id, shelf_id, catalog.departments[t].id, a, b))
        for o in objs[start:stop]:
            if not allowed[o.label, t]:
                masked = np.where(allowed[:, t], o.probs, 0.0)
                if masked.sum() > 0:
                    o = replace(o, probs=masked / masked.sum())
            relabelled.append(o)
    log.debug("side %d: %d objects -> %d departments", side_id, len(objs), len(spans))
    return spans, relabelled


def segment_sides(
    objects: Sequence[SoftObject],
    sides: Sequence[ShelfSide],
    catalog: Catalog,
    params: SegmentationParams | None = None,
) -> tuple[list[DepartmentSpan], list[SoftObject]]:
    """Segment every side that holds objects (:func:`segment_side` per side, sides in id order).

    Returns
    -------
    spans, objects
        All department stretches, and all objects after relabelling (side by side, along each side).
    """
    side_by_id = {s.id: s for s in sides}
    spans: list[DepartmentSpan] = []
    final: list[SoftObject] = []
    for side_id in sorted({o.side_id for o in objects}):
        side = side_by_id[side_id]
        sp, objs = segment_side(
            side.id, side.shelf_id, side.face_length, [o for o in objects if o.side_id == side_id], catalog, params
        )
        spans.extend(sp)
        final.extend(objs)
    return spans, final


def department_totals(spans: Sequence[DepartmentSpan]) -> dict[str, float]:
    """Total shelf length in metres per department id (the linear space the business asks for)."""
    out: dict[str, float] = {}
    for s in spans:
        out[s.department_id] = out.get(s.department_id, 0.0) + s.length_m
    return out
