"""Classify shelf-sized blobs as ``shelf``, ``wall_shelf`` or ``fixture`` by shape and size, with a reason.

The rules, in order (thresholds in :class:`~retailmap.shelves.params.ShelfParams`):

1. a rack of joined dashes is a shelf (a warehouse rack seen by its legs) whatever its depth;
2. a blob at most ``rail_max_depth_m`` deep is a fixture: a rail, a barrier;
3. a round blob is a fixture (a round table, a round column, a curved information desk): it fills less than
   ``round_max_fill`` of its rectangle (a disc fills pi / 4) yet at least ``round_min_solidity`` of its convex
   hull (it is convex, not ragged), and is at most ``round_max_aspect`` long for its width;
4. a blob filling less than ``fixture_min_fill`` of its rectangle is a fixture: a counter, a curved deli
   counter, a desk with a return (joined gondolas were cut into rectangles before) -- unless it is a SLAM
   outline and ``small_outlines_are_shelves`` (the old rule for SLAM maps, see 6);
5. checkout counters: ``checkout_min_count`` or more parallel units, each at most ``checkout_max_length_m``
   long, side by side with gaps of at most ``checkout_max_gap_m`` (the lanes);
6. a unit shorter than ``shelf_min_length_m`` or stubbier than ``shelf_min_aspect`` is shelving if it stands
   in a run of units end to end that is long and slender enough (short bookshelves in a row). Otherwise:

   - in a drawn plan it is a fixture (a desk, a bin, a pallet, a display table, a column);
   - a SLAM outline (a blob the laser saw only from outside, its inside unknown) cut from the outer wall is
     wall shelving seen in part; a free-standing one is judged by the physical cues a laser does see
     (``small_outlines_are_shelves`` keeps every one a shelf instead): a one-sided shelving unit -- a
     bookcase -- is at most ``unit_max_depth_m`` deep and at least ``unit_min_aspect`` long for its depth
     (a table, a desk, a pallet is deeper; a column is square); a deeper or squarish outline is shelving only
     when it stands in a row with a shelving unit of its own size (at most ``row_max_ratio`` times longer,
     axes parallel, centres within ``run_lateral_tol_m`` of one line, at most ``row_gap_m`` apart): a square
     bookcase beside a narrow one; a pallet, a table or a column standing alone or beside a long gondola is
     a fixture;
7. everything else is shelving: ``wall_shelf`` when cut from the outer wall, else ``shelf``.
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
    solidity
        Blob area / area of its convex hull (1 for a rectangle or a disc, less for a ragged or curved blob).
    """

    centre: FloatArray
    axis: FloatArray
    length_m: float
    depth_m: float
    fill: float
    from_wall: bool
    dashed: bool
    outlined: bool = False
    solidity: float = 1.0


def _parallel(a: Candidate, b: Candidate, tol_deg: float = 10.0) -> bool:
    return abs(float(a.axis @ b.axis)) >= math.cos(math.radians(tol_deg))


def _extent(c: Candidate, u: FloatArray) -> tuple[float, float]:
    """Half extents of ``c``'s rectangle along unit ``u`` and across it (``u`` parallel to one of its axes)."""
    along = abs(float(c.axis @ u))
    if along >= math.cos(math.radians(10.0)):
        return c.length_m / 2, c.depth_m / 2
    return c.depth_m / 2, c.length_m / 2


def _in_line(a: Candidate, b: Candidate, gap_max_m: float, lateral_m: float, depth_tol_m: float | None) -> bool:
    """Whether ``b`` stands in line with ``a`` along an axis of ``a`` (either axis of a squarish unit).

    In line: axes parallel or perpendicular (10 degrees), the centres at most ``lateral_m`` off the line, the
    facing ends at most ``gap_max_m`` apart and, unless ``depth_tol_m`` is ``None``, their extents across the
    line differing by at most ``depth_tol_m``.
    """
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
    depth_ok = depth_tol_m is None or abs(wa - wb) * 2 <= depth_tol_m
    return -0.1 <= gap <= gap_max_m and lateral <= lateral_m and depth_ok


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
    """Group units standing end to end (not racks, rails or round blobs); per group its length and mean depth."""
    unit = [not c.dashed and c.depth_m > p.rail_max_depth_m and not _round(c, p) for c in cands]
    pairs = [
        (i, j)
        for i in range(len(cands))
        for j in range(i + 1, len(cands))
        if unit[i] and unit[j] and _in_line(cands[i], cands[j], p.run_gap_m, p.run_lateral_tol_m, p.run_depth_tol_m)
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


def _round(c: Candidate, p: ShelfParams) -> bool:
    """Convex, filling clearly less than its rectangle, about as wide as long: a disc, an oval, a D."""
    aspect = c.length_m / max(c.depth_m, 1e-9)
    return c.fill < p.round_max_fill and c.solidity >= p.round_min_solidity and aspect <= p.round_max_aspect


def _bookcase(c: Candidate, p: ShelfParams) -> bool:
    """Shallow and elongated: a one-sided shelving unit (a bookcase), whatever its length."""
    return c.depth_m <= p.unit_max_depth_m and c.length_m >= p.unit_min_aspect * c.depth_m


def _row_mate(i: int, cands: Sequence[Candidate], own: Sequence[bool], p: ShelfParams) -> int | None:
    """A unit that is shelving by its own shape, of ``cands[i]``'s size, standing in a row with it."""
    c = cands[i]
    for j, b in enumerate(cands):
        if j == i or not own[j] or max(b.length_m, c.length_m) > p.row_max_ratio * min(b.length_m, c.length_m):
            continue
        if _in_line(b, c, p.row_gap_m, p.run_lateral_tol_m, None):
            return j
    return None


def classify(cands: Sequence[Candidate], p: ShelfParams) -> list[tuple[str, str]]:
    """Kind and reason of each candidate (see the module docstring for the rules).

    Returns
    -------
    list
        ``(kind, reason)`` per candidate, ``kind`` one of ``"shelf"``, ``"wall_shelf"``, ``"fixture"``.
    """
    checkout = _checkouts(cands, p)
    group, run = _runs(cands, p)
    first = [_by_shape(i, c, checkout, group, run, p) for i, c in enumerate(cands)]
    own = [k is not None and k[0] != "fixture" for k in first]
    out: list[tuple[str, str]] = []
    for i, c in enumerate(cands):
        kind = first[i]
        if kind is None:  # a short free-standing SLAM outline, not a bookcase: shelving only in a row
            size = f"{c.length_m:.2f} x {c.depth_m:.2f} m"
            j = _row_mate(i, cands, own, p)
            if j is not None:
                b = cands[j]
                kind = (
                    "shelf",
                    f"{size} SLAM outline in a row with a {b.length_m:.2f} x {b.depth_m:.2f} m shelving unit "
                    f"(<= row_gap_m {p.row_gap_m} m apart, lengths within row_max_ratio {p.row_max_ratio})",
                )
            elif c.depth_m > p.unit_max_depth_m:
                kind = (
                    "fixture",
                    f"deep: {size} SLAM outline, deeper than unit_max_depth_m {p.unit_max_depth_m} m and not in "
                    "a row of shelving (table, desk, pallet)",
                )
            else:
                kind = (
                    "fixture",
                    f"squarish: {size} SLAM outline, shorter than unit_min_aspect {p.unit_min_aspect} x its "
                    "depth and not in a row of shelving (column, bin)",
                )
        out.append(kind)
    return out


def _by_shape(
    i: int,
    c: Candidate,
    checkout: dict[int, str],
    group: list[int],
    run: dict[int, tuple[float, float]],
    p: ShelfParams,
) -> tuple[str, str] | None:
    """Rules 1-7 without the row context; ``None`` for a short free-standing SLAM outline left to it."""
    size = f"{c.length_m:.2f} x {c.depth_m:.2f} m"
    shelving = "wall_shelf" if c.from_wall else "shelf"
    if c.dashed:
        return shelving, f"rack of joined dashes, {size}"
    if c.depth_m <= p.rail_max_depth_m:
        return "fixture", f"thin: {size}, depth <= rail_max_depth_m {p.rail_max_depth_m} m (rail, barrier)"
    if _round(c, p):
        return (
            "fixture",
            f"round: {size}, fills {c.fill:.0%} of its rectangle < round_max_fill, {c.solidity:.0%} of its convex "
            "hull (round table, column, curved desk)",
        )
    if c.fill < p.fixture_min_fill and not (c.outlined and p.small_outlines_are_shelves):
        return "fixture", f"irregular: fills {c.fill:.0%} of its {size} rectangle < fixture_min_fill (counter)"
    if i in checkout:
        return "fixture", checkout[i]
    if c.length_m >= p.shelf_min_length_m and c.length_m >= p.shelf_min_aspect * c.depth_m:
        return shelving, f"{'wall shelving' if c.from_wall else 'gondola'} {size}"
    total, depth = run.get(group[i], (0.0, 1.0))
    if total >= p.shelf_min_length_m and total >= p.shelf_min_aspect * depth:
        return shelving, f"{size} unit in a run of units end to end {total:.2f} m long"
    if c.outlined and p.small_outlines_are_shelves:
        return shelving, f"{size} SLAM outline (small_outlines_are_shelves)"
    if c.outlined and c.from_wall:
        return shelving, f"{size} SLAM outline cut from the outer wall (wall shelving seen in part)"
    if c.outlined and _bookcase(c, p):
        return (
            shelving,
            f"{size} SLAM outline <= unit_max_depth_m {p.unit_max_depth_m} m deep, elongated (one-sided unit)",
        )
    if c.outlined:
        return None
    if c.length_m < p.shelf_min_length_m:
        return "fixture", f"short: {size}, < shelf_min_length_m {p.shelf_min_length_m} m (desk, bin)"
    return "fixture", f"squarish: {size}, aspect < shelf_min_aspect {p.shelf_min_aspect} (table, pallet)"
