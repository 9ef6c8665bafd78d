"""Seeded store plans with known answers: drawn planimetries with wall shelving, and open plans with fixtures.

Two families of drawn store plans (filled polygons rasterized at ``resolution``), each with the truth of every
object on it:

- ``walled``: a store inside walls ~0.35 m thick with a door; shelving along the walls drawn as a ~1 m
  thickening of the wall over most of its length (one run ends at a corner, where two runs meet in an L);
  free-standing gondolas; a long gondola whose end joins the wall structure; joined gondolas (T, L, comb) and
  twin gondolas back to back of different lengths. Outside the walls is free or unknown, by seed.
- ``open``: no walls; blocks of gondolas in narrow aisles, and fixtures that are not shelving: checkout
  counters with their lanes, an entrance rail, a desk, bins and pallets, display tables (square and round), a
  curved deli counter with rails round it, columns.

Truth units are ``shelf`` (free-standing gondola, each joined arm its own unit), ``wall_shelf`` (the shelving
in front of a wall, without the wall) and ``fixture``. Either family can be turned, or painted as a SLAM map
shows it (``outline``); the records and the painting are in :mod:`retailmap.sim.plan_drawing`.
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely.affinity import rotate
from shapely.geometry import Point, Polygon, box

from ..maps import FREE, UNKNOWN
from .plan_drawing import PlanObject, StorePlan, rasterize_plan, turn_plan, uniform_round

__all__ = ["FAMILIES", "PlanObject", "StorePlan", "open_plan", "store_plan", "walled_plan"]

FAMILIES = ("walled", "open")


def walled_plan(seed: int, resolution: float = 0.05, rotation_deg: float = 0.0, outline: bool = False) -> StorePlan:
    """A store inside walls with wall shelving, free-standing and joined gondolas (see the module docstring).

    Parameters
    ----------
    seed
        Every dimension is drawn from ``numpy.random.default_rng(seed)``.
    resolution
        Cell size in metres.
    rotation_deg
        The whole plan turned by this much (counter-clockwise) before rasterizing.
    outline
        Draw it as a SLAM map shows it: of every solid only the cells facing free floor are occupied, the rest
        unknown (and unknown outside the walls).

    Returns
    -------
    StorePlan
        The grid and the truth.
    """
    rng = np.random.default_rng(seed)
    m = 1.0  # margin outside the walls
    t = uniform_round(rng, 0.3, 0.4)  # wall thickness
    width, height = uniform_round(rng, 36.0, 46.0, 0.5), uniform_round(rng, 24.0, 30.0, 0.5)
    x0, y0, x1, y1 = m, m, m + width, m + height  # outer faces of the walls
    ix0, iy0, ix1, iy1 = x0 + t, y0 + t, x1 - t, y1 - t  # inner faces
    door0 = uniform_round(rng, ix0 + 8.0, ix1 - 12.0, 0.5)
    door1 = door0 + uniform_round(rng, 2.5, 4.0, 0.5)
    walls = [
        box(x0, y0, door0, iy0),
        box(door1, y0, x1, iy0),
        box(x0, iy1, x1, y1),
        box(x0, y0, ix0, y1),
        box(ix1, y0, x1, y1),
    ]
    objects: list[PlanObject] = []
    depth = uniform_round(rng, 0.9, 1.1)
    # wall runs: the top run goes into the top-left corner, where it meets the left run (an L of wall shelving)
    top_end = ix1 - uniform_round(rng, 1.5, 4.0)
    objects.append(PlanObject("wall run top", "wall_shelf", box(ix0, iy1 - depth, top_end, iy1)))
    left_start = iy0 + uniform_round(rng, 5.0, 7.0)
    objects.append(PlanObject("wall run left", "wall_shelf", box(ix0, left_start, ix0 + depth, iy1 - depth)))
    right_lo, right_hi = iy0 + uniform_round(rng, 1.5, 3.0), iy1 - uniform_round(rng, 4.0, 6.0)
    objects.append(PlanObject("wall run right", "wall_shelf", box(ix1 - depth, right_lo, ix1, right_hi)))
    aisle = uniform_round(rng, 2.2, 2.8)
    gd = uniform_round(rng, 1.1, 1.3)  # gondola depth
    # the long gondola whose left end joins the (bare) left wall below the left run
    long_y = iy0 + uniform_round(rng, 2.8, 3.5)
    long_len = min(26.0, door0 - ix0 + uniform_round(rng, 4.0, 8.0))
    objects.append(PlanObject("gondola joined to wall", "shelf", box(ix0, long_y, ix0 + long_len, long_y + gd)))
    # free-standing rows (the second is a twin: two single-sided units of different lengths back to back)
    gx0 = ix0 + depth + aisle + 0.5
    gx1 = gx0 + uniform_round(rng, 12.0, 15.0)
    y = long_y + gd + aisle
    row = 0
    while y + gd < iy1 - depth - aisle - 0.5:
        if row == 1:
            half = round(gd / 2 / 0.05) * 0.05
            short = gx1 - uniform_round(rng, 2.5, 5.0)
            objects.append(PlanObject(f"twin front {row}", "shelf", box(gx0, y, gx1, y + half)))
            objects.append(PlanObject(f"twin back {row}", "shelf", box(gx0, y + half, short, y + gd)))
        else:
            objects.append(PlanObject(f"gondola {row}", "shelf", box(gx0, y, gx1, y + gd)))
        y += gd + aisle
        row += 1
    # joined gondolas right of the rows: a comb (spine with teeth below), a T and an L
    cx0 = gx1 + aisle + 0.5
    cx1 = ix1 - depth - aisle - 0.5
    spine_y = iy1 - depth - aisle - gd
    objects.append(PlanObject("comb spine", "shelf", box(cx0, spine_y, cx1, spine_y + gd)))
    tooth_len = uniform_round(rng, 3.0, 5.0)
    n_teeth = max(2, int((cx1 - cx0) // (gd + aisle + 0.5)))
    pitch = (cx1 - cx0 - gd) / max(1, n_teeth - 1)
    for k in range(n_teeth):
        tx = cx0 + k * pitch
        objects.append(PlanObject(f"comb tooth {k}", "shelf", box(tx, spine_y - tooth_len, tx + gd, spine_y)))
    low = spine_y - tooth_len - aisle
    bar_y = low - gd
    bar_len = min(cx1 - cx0, uniform_round(rng, 8.0, 12.0))
    objects.append(PlanObject("T bar", "shelf", box(cx0, bar_y, cx0 + bar_len, bar_y + gd)))
    stem_x = cx0 + bar_len / 2 - gd / 2
    stem_len = max(2.5, min(uniform_round(rng, 3.0, 5.0), bar_y - long_y - gd - aisle))
    objects.append(PlanObject("T stem", "shelf", box(stem_x, bar_y - stem_len, stem_x + gd, bar_y)))
    lx = cx0 + bar_len + aisle
    if cx1 - lx > 5.0:
        arm = cx1 - lx
        objects.append(PlanObject("L long arm", "shelf", box(lx, bar_y, cx1, bar_y + gd)))
        up = min(uniform_round(rng, 3.0, 4.5), spine_y - tooth_len - aisle - bar_y - gd - 0.05)
        if up >= 2.0 and arm > 5.0:
            objects.append(PlanObject("L short arm", "shelf", box(cx1 - gd, bar_y + gd, cx1, bar_y + gd + up)))
    outside = FREE if seed % 2 == 0 and not outline else UNKNOWN
    size = (width + 2 * m, height + 2 * m)
    size, objects, rest = turn_plan(size, objects, [*walls, box(x0, y0, x1, y1)], rotation_deg)
    walls, inside = rest[:-1], rest[-1]
    name = f"walled_{seed}" + (f"_rot{rotation_deg:g}" if rotation_deg else "") + ("_slam" if outline else "")
    grid = rasterize_plan(size, [*walls, *(o.polygon for o in objects)], outside, inside, resolution, name, outline)
    return StorePlan(grid, tuple(objects), tuple(walls), "walled", seed)


def _rail(points: list[tuple[float, float]], width: float) -> Polygon:
    """A thin rail along a polyline, ``width`` wide, with square ends."""
    line = shapely.LineString(points)
    return Polygon(line.buffer(width / 2, cap_style="flat", join_style="mitre").exterior)


def open_plan(seed: int, resolution: float = 0.05, rotation_deg: float = 0.0, outline: bool = False) -> StorePlan:
    """A store plan without walls: gondola blocks in narrow aisles, and fixtures (see the module docstring).

    Parameters
    ----------
    seed
        Every dimension and placement is drawn from ``numpy.random.default_rng(seed)``.
    resolution
        Cell size in metres.
    rotation_deg
        The whole plan turned by this much (counter-clockwise) before rasterizing.
    outline
        Draw it as a SLAM map shows it: of every solid only the cells facing free floor are occupied, the rest
        unknown (and unknown outside the walls).

    Returns
    -------
    StorePlan
        The grid and the truth.
    """
    rng = np.random.default_rng(seed)
    width, height = uniform_round(rng, 40.0, 46.0, 0.5), uniform_round(rng, 30.0, 34.0, 0.5)
    objects: list[PlanObject] = []
    # gondola blocks in the upper part; aisles narrow (1.4-2.0 m)
    y_top = height - 1.5
    bx = 1.5
    for b in range(3):
        length = uniform_round(rng, 6.0, 11.0)
        depth = uniform_round(rng, 0.9, 1.3)
        aisle = uniform_round(rng, 1.4, 2.0)
        rows = int(rng.integers(5, 8))
        if bx + length > width - 4.0:
            break
        y = y_top
        for r in range(rows):
            objects.append(PlanObject(f"gondola {b}.{r}", "shelf", box(bx, y - depth, bx + length, y)))
            y -= depth + aisle
        bx += length + uniform_round(rng, 2.2, 3.0)
    # single-sided units along the top edge of the plan beyond the blocks, and along the right edge
    if width - 3.5 - bx > 3.0:
        objects.append(PlanObject("perimeter unit top", "shelf", box(bx, height - 1.1, width - 3.5, height - 0.5)))
    objects.append(PlanObject("perimeter unit right", "shelf", box(width - 1.1, 8.0, width - 0.5, height - 2.0)))
    taken = [o.polygon.buffer(1.3) for o in objects]

    def free(p: Polygon) -> bool:
        x0, y0, x1, y1 = p.bounds
        ok = min(x0, y0) >= 0.3 and x1 <= width - 0.3 and y1 <= height - 0.3
        return ok and not any(p.intersects(q) for q in taken)

    def place(name: str, poly: Polygon, gap: float = 1.3) -> bool:
        if not free(poly):
            return False
        objects.append(PlanObject(name, "fixture", poly))
        taken.append(poly.buffer(gap))
        return True

    # checkout counters with their lanes, near the bottom
    n_check = int(rng.integers(4, 7))
    c_len, c_dep, lane = uniform_round(rng, 2.2, 3.2), uniform_round(rng, 0.7, 0.9), uniform_round(rng, 0.9, 1.1)
    cx = uniform_round(rng, 6.0, 9.0)
    for k in range(n_check):
        x = cx + k * (c_dep + lane)
        place(f"checkout {k}", box(x, 2.0, x + c_dep, 2.0 + c_len), gap=0.05)
    taken.append(box(cx - 1.3, 0.7, cx + n_check * (c_dep + lane) + 1.3, 2.0 + c_len + 1.3))
    # the entrance rail: a thin L before the checkouts
    ex = 1.0
    place(
        "entrance rail",
        _rail([(ex, 5.5), (ex, 1.0), (ex + uniform_round(rng, 3.0, 4.0), 1.0)], uniform_round(rng, 0.05, 0.1)),
    )
    # a desk, bins and pallets, display tables, columns: placed where they fit
    tries = 0
    counts = {"desk": 1, "pallet": int(rng.integers(3, 6)), "table": 2, "round table": 1, "column": 3}
    made = dict.fromkeys(counts, 0)
    while any(made[k] < counts[k] for k in counts) and tries < 4000:
        tries += 1
        what = next(k for k in counts if made[k] < counts[k])
        x, y = float(rng.uniform(1.0, width - 2.0)), float(rng.uniform(1.0, height - 2.0))
        if what == "desk":
            poly = box(x, y, x + uniform_round(rng, 1.4, 1.8), y + uniform_round(rng, 0.7, 0.8))
        elif what == "pallet":
            poly = rotate(
                box(x, y, x + uniform_round(rng, 1.0, 1.2), y + uniform_round(rng, 0.8, 1.0)), float(rng.uniform(0, 90))
            )
        elif what == "table":
            s = uniform_round(rng, 1.2, 1.6)
            poly = box(x, y, x + s, y + s)
        elif what == "round table":
            poly = Point(x, y).buffer(uniform_round(rng, 0.5, 0.8), quad_segs=16)
        else:
            s = uniform_round(rng, 0.6, 0.7)
            poly = box(x, y, x + s, y + s)
        if place(f"{what} {made[what]}", poly, gap=1.0):
            made[what] += 1
    # the deli: a curved counter (a quarter ring) with rails round it
    for _ in range(400):
        cxd, cyd = float(rng.uniform(4.0, width - 4.0)), float(rng.uniform(4.0, height - 4.0))
        rad = uniform_round(rng, 2.5, 3.5)
        ring = Point(cxd, cyd).buffer(rad + 0.9, quad_segs=32).difference(Point(cxd, cyd).buffer(rad, quad_segs=32))
        counter = ring.intersection(box(cxd, cyd, cxd + rad + 2, cyd + rad + 2))
        arc = [
            (cxd + (rad + 2.0) * math.cos(a), cyd + (rad + 2.0) * math.sin(a)) for a in np.linspace(0, math.pi / 2, 24)
        ]
        rail = _rail([(cxd + rad + 2.0, cyd - 0.8), *arc, (cxd - 0.8, cyd + rad + 2.0)], 0.06)
        if free(counter.buffer(2.2)) and free(rail):
            place("deli counter", Polygon(counter.exterior), gap=0.5)
            place("deli rail", rail, gap=1.0)
            break
    size, objects, _ = turn_plan((width, height), objects, [], rotation_deg)
    name = f"open_{seed}" + (f"_rot{rotation_deg:g}" if rotation_deg else "") + ("_slam" if outline else "")
    grid = rasterize_plan(size, [o.polygon for o in objects], FREE, None, resolution, name, outline)
    return StorePlan(grid, tuple(objects), (), "open", seed)


def store_plan(
    family: str, seed: int, resolution: float = 0.05, rotation_deg: float = 0.0, outline: bool = False
) -> StorePlan:
    """The plan of ``family`` (``"walled"`` or ``"open"``) for ``seed`` (see :func:`walled_plan`)."""
    if family == "walled":
        return walled_plan(seed, resolution, rotation_deg, outline)
    if family == "open":
        return open_plan(seed, resolution, rotation_deg, outline)
    raise ValueError(f"unknown plan family {family!r} (known: {', '.join(FAMILIES)})")
