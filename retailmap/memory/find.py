"""Where is product X: fuzzy product search over the store's catalog and the drive to its confirmed places.

:func:`search_products` scores every product against the query (case-insensitive, typos, partial words; stdlib
:mod:`difflib`). :func:`find_product` answers with the confirmed places of the best matches (side, interval,
level, map position, last seen, how sure) and, for the surest place, the drive from the dock: the route
planner's free-space path (:class:`retailmap.routing.costs.FreeSpaceGraph` on the inflated map) to the driving
line in front of the product.

Notes
-----
Query and fields are cut into lower-case alphanumeric words. A query word scores 1 against a field word it
starts (at least 3 letters: "choc" finds "Chocolate"), else their :class:`difflib.SequenceMatcher` ratio
(a typo costs a little). A field's score is the mean over the query words of their best score in it; a
product's score is its best field (name, brand, id, brand + name). Matches below ``min_score`` are dropped.
"""

from __future__ import annotations

import re
import sqlite3
from dataclasses import dataclass
from difflib import SequenceMatcher

import numpy as np

from ..errors import InputError
from ..geometry import FloatArray
from ..maps import OccupancyGrid
from ..routing.costs import FreeSpaceGraph, polyline_length
from ..shelves import ShelfParams, extract_shelves, shelf_sides
from .history import store_id, store_map

_WORD = re.compile(r"[a-z0-9]+")


@dataclass(frozen=True, slots=True)
class ProductMatch:
    """A catalog product and how well it matches the query (0..1)."""

    product_id: str
    name: str
    brand: str
    score: float


@dataclass(frozen=True, slots=True)
class Place:
    """A confirmed place of a product, with when it was last seen and how sure the store is of it."""

    product_id: str
    side_id: int
    level: int
    start_m: float
    end_m: float
    position: tuple[float, float]
    confidence: int
    max_confidence: int
    probability: float
    last_seen_run: int
    last_seen_at: str


@dataclass(frozen=True, slots=True, eq=False)
class FindResult:
    """The matches, their places (surest first) and the drive from ``dock`` to the first place."""

    query: str
    matches: tuple[ProductMatch, ...]
    places: tuple[Place, ...]
    dock: tuple[float, float]
    drive: FloatArray | None
    drive_m: float | None
    grid: OccupancyGrid


def _words(text: str) -> list[str]:
    return _WORD.findall(text.lower())


def _word_score(q: str, f: str) -> float:
    if len(q) >= 3 and f.startswith(q):
        return 1.0
    return SequenceMatcher(None, q, f).ratio()


def match_score(query: str, field: str) -> float:
    """How well ``query`` matches one text field (module notes), 0..1."""
    qw, fw = _words(query), _words(field)
    if not qw or not fw:
        return 0.0
    whole = SequenceMatcher(None, "".join(qw), "".join(fw)).ratio()
    return max(whole, sum(max(_word_score(q, f) for f in fw) for q in qw) / len(qw))


def search_products(
    products: list[tuple[str, str, str]], query: str, *, min_score: float = 0.75, limit: int = 5
) -> list[ProductMatch]:
    """Products ``(id, name, brand)`` matching ``query``, best first (ties by id)."""
    out = []
    for pid, name, brand in products:
        s = max(match_score(query, f) for f in (name, brand, pid, f"{brand} {name}"))
        if s >= min_score:
            out.append(ProductMatch(pid, name, brand, round(s, 3)))
    out.sort(key=lambda m: (-m.score, m.product_id))
    return out[:limit]


def _drive(
    grid: OccupancyGrid, side_id: int, along_m: float, dock: tuple[float, float] | None
) -> tuple[tuple[float, float], FloatArray | None] | None:
    """The dock and the free-space path from it to the driving line in front of ``along_m`` on a side."""
    sp = ShelfParams()
    sides = shelf_sides(extract_shelves(grid, sp).shelves, grid, sp)
    graph = FreeSpaceGraph(sides.drivable, grid.frame)
    side = next((s for s in sides.sides if s.id == side_id), None)
    if side is None:
        return None
    length = float(np.hypot(*(side.face_end - side.face_start)))
    t = min(max(along_m / max(length, 1e-9), 0.0), 1.0)
    goal = side.start + t * (side.end - side.start)
    if dock is None:
        nodes = np.arange(graph.n_nodes)
        goal_node = graph.snap(goal.reshape(1, 2), 1.0)
        same = nodes[graph.component(nodes) == graph.component(goal_node)[0]]
        pos = graph.node_position(same)
        start = pos[int(np.argmin(np.hypot(pos[:, 0], pos[:, 1])))]
    else:
        start = np.array(dock, dtype=np.float64)
    a, b = graph.snap(np.vstack([start, goal]), 1.0)
    if a < 0 or b < 0:
        return (float(start[0]), float(start[1])), None
    pts = graph.string_pull(np.vstack([start, graph.path(int(a), int(b)), goal]))
    return (float(start[0]), float(start[1])), pts


def find_product(
    conn: sqlite3.Connection,
    store: str,
    query: str,
    *,
    dock: tuple[float, float] | None = None,
    min_score: float = 0.75,
    max_confidence: int = 2,
) -> FindResult:
    """Find ``query`` in ``store``'s confirmed state.

    Parameters
    ----------
    dock
        Where the drive starts (map metres); default the planner's default start, the drivable cell nearest
        the map origin.

    Raises
    ------
    InputError
        If the store is unknown.
    """
    sid = store_id(conn, store)
    if sid is None:
        raise InputError(f"store {store!r} is not in the database")
    products = [(r[0], r[1], r[2]) for r in conn.execute(
        "SELECT product_id, name, brand FROM products WHERE store_id = ? ORDER BY product_id", (sid,))]  # fmt: skip
    matches = search_products(products, query, min_score=min_score)
    places: list[Place] = []
    for m in matches:
        for r in conn.execute(
            "SELECT c.side_id, c.level, c.start_m, c.end_m, c.x, c.y, c.confidence, c.probability, r.seq, r.added_at "
            "FROM confirmed_products c JOIN runs r ON r.id = c.last_seen_run_id "
            "WHERE c.store_id = ? AND c.product_id = ?",
            (sid, m.product_id),
        ):
            places.append(Place(m.product_id, int(r[0]), int(r[1]), r[2], r[3], (r[4], r[5]), int(r[6]),
                                max_confidence, r[7], int(r[8]), r[9]))  # fmt: skip
    rank = {m.product_id: i for i, m in enumerate(matches)}
    places.sort(key=lambda p: (rank[p.product_id], -p.confidence, -p.last_seen_run, -p.probability, p.side_id))
    grid = store_map(conn, sid)
    drive, dock_xy, length = None, dock or (0.0, 0.0), None
    if places:
        got = _drive(grid, places[0].side_id, (places[0].start_m + places[0].end_m) / 2, dock)
        if got is not None:
            dock_xy, drive = got
            length = None if drive is None else round(polyline_length(drive), 2)
    return FindResult(query, tuple(matches), tuple(places), dock_xy, drive, length, grid)
