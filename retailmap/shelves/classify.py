"""Classify shelf-sized blobs as ``shelf``, ``wall_shelf`` or ``fixture`` by shape and size, with a reason.

The rules, in order (thresholds in :class:`~retailmap.shelves.params.ShelfParams`):

1. a rack of joined dashes is a shelf (a warehouse rack seen by its legs) whatever its depth;
2. a blob at most ``rail_max_depth_m`` deep is a fixture: a rail, a barrier;
3. a blob filling less than ``fixture_min_fill`` of its rectangle is a fixture: a counter, a curved deli
   counter, a desk with a return (joined gondolas were cut into rectangles before) -- unless it is a SLAM
   outline and ``small_outlines_are_shelves`` (see 5: a rack seen in part is ragged too);
4. checkout counters: ``checkout_min_count`` or more parallel units, each at most ``checkout_max_length_m``
   long, side by side with gaps of at most ``checkout_max_gap_m`` (the lanes);
5. a unit shorter than ``shelf_min_length_m`` or stubbier than ``shelf_min_aspect`` is a fixture (a desk, a
   bin, a pallet, a display table, a column) unless it stands in a run of units end to end that is long and
   slender enough (short bookshelves in a row), or it is a SLAM outline (a blob the laser saw only from
   outside, its inside unknown) and ``small_outlines_are_shelves`` (the bookstore's 1 m bookshelves; a pallet
   or a table seen by a laser looks the same, so a SLAM map keeps them as shelves unless told otherwise);
6. everything else is shelving: ``wall_shelf`` when cut from the outer wall, else ``shelf``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..geometry import FloatArray
from .params import ShelfParams


@dataclass(frozen=True, slots=True)
class Candidate:
    """A blob's fitted shape, as classification sees it.

    Attributes
    ----------
    centre
        ``(2,)`` centre of its minimum-area rectangle, map metres.
    axis
        ``(2,)`` unit vector along its longer side.
    length_m, depth_m, fill
        Rectangle sides and how much of the rectangle the blob fills.
    from_wall, dashed, outlined
        Cut from the outer wall; made of joined dashes; a SLAM outline around unknown cells.
    """

    centre: FloatArray
    axis: FloatArray
    length_m: float
    depth_m: float
    fill: float
    from_wall: bool
    dashed: bool
    outlined: bool = False


def _parallel(a: Candidate, b: Candidate, tol_deg: float = 10.0) -> bool:
    return abs(float(a.axis @ b.axis)) >= math.cos(math.radians(tol_deg))


def _extent(c: Candidate, u: FloatArray) -> tuple[float, float]:
    """Half extents of ``c``'s rectangle along unit ``u`` and across it (``u`` parallel to one of its axes)."""
    along = abs(float(c.axis @ u))
    if along >= math.cos(math.radians(10.0)):
        return c.length_m / 2, c.depth_m / 2
    return c.depth_m / 2, c.length_m / 2


def _in_line(a: Candidate, b: Candidate, p: ShelfParams) -> bool:
    """Whether ``a`` and ``b`` stand end to end along an axis of ``a`` (either axis of a squarish unit)."""
    if not _parallel(a, b):
        c = abs(float(a.axis @ b.axis))
        if c > math.sin(math.radians(10.0)):  # neither parallel nor perpendicular
            return False
    d = b.centre - a.centre
    perp = np.array([-a.axis[1], a.axis[0]])
    u = a.axis if abs(float(d @ a.axis)) >= abs(float(d @ perp)) else perp
    ha, wa = _extent(a, u)
    hb, wb = _extent(b, u)
    lateral = abs(float(d[0] * u[1] - d[1] * u[0]))
    gap = abs(float(d @ u)) - ha - hb
    return -0.1 <= gap <= p.run_gap_m and lateral <= p.run_lateral_tol_m and abs(wa - wb) * 2 <= p.run_depth_tol_m


def _groups(n: int, pairs: list[tuple[int, int]]) -> list[int]:
    """Union-find: a group id per item."""
    parent = list(range(n))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i, j in pairs:
        parent[find(i)] = find(j)
    return [find(i) for i in range(n)]


def _checkouts(cands: Sequence[Candidate], p: ShelfParams) -> dict[int, str]:
    """Units that are checkout counters side by side, with the reason."""
    small = [i for i, c in enumerate(cands) if not c.dashed and c.length_m <= p.checkout_max_length_m]
    pairs = []
    for ii, i in enumerate(small):
        for j in small[ii + 1 :]:
            a, b = cands[i], cands[j]
            if not _parallel(a, b) or abs(a.length_m - b.length_m) > 0.25 * max(a.length_m, b.length_m):
                continue
            d = b.centre - a.centre
            along = abs(float(d @ a.axis))
            across = abs(float(d[0] * a.axis[1] - d[1] * a.axis[0]))
            gap = across - (a.depth_m + b.depth_m) / 2
            if along <= 0.5 and 0 < gap <= p.checkout_max_gap_m:
                pairs.append((i, j))
    group = _groups(len(cands), pairs)
    out = {}
    members: dict[int, list[int]] = {}
    for i in small:
        members.setdefault(group[i], []).append(i)
    for idx in members.values():
        if len(idx) >= p.checkout_min_count:
            lengths = [cands[i].length_m for i in idx]
            for i in idx:
                out[i] = (
                    f"checkout: {len(idx)} parallel units {min(lengths):.1f}-{max(lengths):.1f} m long side by side "
                    f"<= {p.checkout_max_gap_m} m apart (checkout_min_count {p.checkout_min_count})"
                )
    return out


def _runs(cands: Sequence[Candidate], p: ShelfParams) -> tuple[list[int], dict[int, tuple[float, float]]]:
    """Group units standing end to end; per group its total length and mean depth."""
    pairs = [
        (i, j)
        for i in range(len(cands))
        for j in range(i + 1, len(cands))
        if not cands[i].dashed and not cands[j].dashed and _in_line(cands[i], cands[j], p)
    ]
    group = _groups(len(cands), pairs)
    stats: dict[int, tuple[float, float]] = {}
    for g in set(group):
        idx = [i for i in range(len(cands)) if group[i] == g]
        if len(idx) < 2:
            continue
        pts = np.array([c.centre for c in (cands[i] for i in idx)])
        u = pts[-1] - pts[0]
        u = u / max(float(np.hypot(*u)), 1e-12)
        proj = [(float(cands[i].centre @ u), *_extent(cands[i], u)) for i in idx]
        total = max(c + h for c, h, _ in proj) - min(c - h for c, h, _ in proj)
        stats[g] = (total, float(np.mean([2 * w for _, _, w in proj])))
    return group, stats


def classify(cands: Sequence[Candidate], p: ShelfParams) -> list[tuple[str, str]]:
    """Kind and reason of each candidate (see the module docstring for the rules).

    Returns
    -------
    list
        ``(kind, reason)`` per candidate, ``kind`` one of ``"shelf"``, ``"wall_shelf"``, ``"fixture"``.
    """
    checkout = _checkouts(cands, p)
    group, run = _runs(cands, p)
    out: list[tuple[str, str]] = []
    for i, c in enumerate(cands):
        size = f"{c.length_m:.2f} x {c.depth_m:.2f} m"
        shelving = "wall_shelf" if c.from_wall else "shelf"
        if c.dashed:
            out.append((shelving, f"rack of joined dashes, {size}"))
        elif c.depth_m <= p.rail_max_depth_m:
            out.append(("fixture", f"thin: {size}, depth <= rail_max_depth_m {p.rail_max_depth_m} m (rail, barrier)"))
        elif c.fill < p.fixture_min_fill and not (c.outlined and p.small_outlines_are_shelves):
            out.append(
                ("fixture", f"irregular: fills {c.fill:.0%} of its {size} rectangle < fixture_min_fill (counter)")
            )
        elif i in checkout:
            out.append(("fixture", checkout[i]))
        elif c.length_m < p.shelf_min_length_m or c.length_m < p.shelf_min_aspect * c.depth_m:
            total, depth = run.get(group[i], (0.0, 1.0))
            if total >= p.shelf_min_length_m and total >= p.shelf_min_aspect * depth:
                out.append((shelving, f"{size} unit in a run of units end to end {total:.2f} m long"))
            elif c.outlined and p.small_outlines_are_shelves:
                out.append((shelving, f"{size} SLAM outline (small_outlines_are_shelves)"))
            elif c.length_m < p.shelf_min_length_m:
                out.append(("fixture", f"short: {size}, < shelf_min_length_m {p.shelf_min_length_m} m (desk, bin)"))
            else:
                out.append(
                    ("fixture", f"squarish: {size}, aspect < shelf_min_aspect {p.shelf_min_aspect} (table, pallet)")
                )
        else:
            out.append((shelving, f"{'wall shelving' if c.from_wall else 'gondola'} {size}"))
    return out
