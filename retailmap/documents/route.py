"""The route document ``route.json`` written by ``retailmap plan`` and the simulator's run, version 1.

Schema (map metres, yaw in radians; every float rounded to 0.1 mm, lengths and costs to 1 mm)::

    {
      "version": 1,
      "map": "model_store",             the map's name
      "solver": "exact",                the solver that produced the tour (exact, lkh, greedy)
      "cost_m", "greedy_cost_m",        closed-route driving length the solver optimized; the greedy baseline
      "lower_bound_m": float or null,   proven lower bound on cost_m (null when the solver gives none)
      "optimal": bool,                  cost_m proven optimal
      "improvement_over_greedy_pct",
      "start": [x, y, yaw], "start_source": "given" or how the start was chosen,
      "segments": [{"side_id", "shelf_id", "start": [x, y], "end": [x, y], "length_m"}],   in route order
      "waypoints": [[x, y, yaw], ...],  spaced for a waypoint follower
      "path": [[x, y], ...],            the whole drivable polyline, start back to start
      "path_length_m",
      "dropped_sides": [{"shelf_id", "edge", "side_id", "reason"}],   edges not filmed, and why
      "warnings": [str],                what degraded the plan (absent in older files)
      "seconds"                         planning time
    }

Files written before the document was versioned carry no ``version`` key; :func:`read_route` reads them as
version 1 (the keys are the same). The waypoint YAML beside it is written by
:func:`retailmap.routing.route.write_route`.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, NotRequired, TypedDict, cast

from ..errors import InputError
from ..inputs import load_json
from .schema import ROUTE as ROUTE_SHAPE
from .schema import check_doc

if TYPE_CHECKING:  # the planner's record; importing it at run time would load the solvers
    from ..routing.route import Route

VERSION = 1


class RouteSegmentDoc(TypedDict):
    """One shelf side in route order: drive ``start -> end`` filming shelf ``shelf_id``."""

    side_id: int
    shelf_id: int
    start: list[float]
    end: list[float]
    length_m: float


class DroppedSideDoc(TypedDict):
    """A shelf edge the route does not film (``side_id`` -1 when no side was made for it)."""

    shelf_id: int
    edge: int
    side_id: int
    reason: str


class RouteDocument(TypedDict):
    """A ``route.json`` (keys in the module docstring)."""

    version: int
    map: str
    solver: str
    cost_m: float
    lower_bound_m: float | None
    optimal: bool
    greedy_cost_m: float
    improvement_over_greedy_pct: float
    start: list[float]
    start_source: str
    segments: list[RouteSegmentDoc]
    waypoints: list[list[float]]
    path: list[list[float]]
    path_length_m: float
    dropped_sides: list[DroppedSideDoc]
    warnings: NotRequired[list[str]]
    seconds: float


def _r(x: float, nd: int = 4) -> float:
    return round(float(x), nd)


def route_document(route: Route) -> RouteDocument:
    """The document of a planned route (floats rounded as the module docstring says)."""
    return {
        "version": VERSION,
        "map": route.map_name,
        "solver": route.solver,
        "cost_m": _r(route.cost_m, 3),
        "lower_bound_m": None if route.lower_bound_m is None else _r(route.lower_bound_m, 3),
        "optimal": bool(route.optimal),
        "greedy_cost_m": _r(route.greedy_cost_m, 3),
        "improvement_over_greedy_pct": _r(route.improvement_over_greedy_pct, 2),
        "start": [_r(v) for v in route.start],
        "start_source": route.start_source,
        "segments": [
            {
                "side_id": int(s.side_id),
                "shelf_id": int(s.shelf_id),
                "start": [_r(v) for v in s.start],
                "end": [_r(v) for v in s.end],
                "length_m": _r(s.length, 3),
            }
            for s in route.segments
        ],
        "waypoints": [[_r(v) for v in w] for w in route.waypoints],
        "path": [[_r(v) for v in p] for p in route.path],
        "path_length_m": _r(route.path_length_m, 3),
        "dropped_sides": [
            {"shelf_id": int(d.shelf_id), "edge": int(d.edge), "side_id": int(d.side_id), "reason": d.reason}
            for d in route.dropped_sides
        ],
        "warnings": list(route.warnings),
        "seconds": _r(route.seconds, 3),
    }


def write_route_document(doc: RouteDocument, path: str | Path) -> Path:
    """Write ``doc`` as indented JSON, atomically (a reader never sees half a file); return the path."""
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".tmp")
    tmp.write_text(json.dumps(doc, indent=1, allow_nan=False) + "\n", encoding="utf-8")
    tmp.replace(out)
    return out


def read_route(path: str | Path) -> RouteDocument:
    """Read and check a ``route.json`` (version 1, or an unversioned file of the same keys).

    Raises
    ------
    InputError
        If the file is missing, not JSON, of another version or a key is missing or of the wrong type
        (``route.json: segments[3].start must be a point [x, y], got 'a'``).
    """
    src = Path(path)
    if not src.is_file():
        raise InputError(f"{src}: route file not found")
    doc = load_json(src)
    if not isinstance(doc, dict):
        raise InputError(f"{src}: expected a JSON object")
    version = doc.setdefault("version", VERSION)
    if version != VERSION:
        raise InputError(f"{src}: route version {version!r} not understood (expected {VERSION})")
    check_doc(doc, ROUTE_SHAPE, src)
    return cast(RouteDocument, doc)
