"""The ground-truth document ``truth.json`` of a store (and, once the robot has run, of the run).

The simulator writes it (:func:`retailmap.sim.truth.truth_document`); a surveyed store uses the same format.
Processing and evaluation read it through :func:`read_truth` without importing the simulator.

Schema, version 1 (metres in the map frame, heights ``z`` above the floor; every float rounded to 0.1 mm,
keys sorted, so the same seed gives a byte-identical file)::

    {
      "version": 1,
      "preset": "model",              the StoreParams preset name
      "seed": 0,                      integer seed, or null
      "map": "map.yaml",              the map_server YAML, relative to truth.json
      "catalog": "planogram_db",      the catalog folder, relative to truth.json
      "section_width_m": 0.9,         departments are whole sections of this width
      "shelf_levels": [[z0, z1], ...] clear space of each shelf level, lowest first (level index = position)
      "shelf_edge_m": 0.03,           shelf board / price strip height just below each level's z0
      "shelves": [{"id", "polygon": [[x, y], ...] (counter-clockwise), "against_wall", "wall_edge"}],
      "sides": [{"id", "shelf_id", "edge", "face_start": [x, y], "face_end": [x, y], "length_m",
                 "departments": [{"department_id", "start_m", "end_m"}]}],
      "products": [{"product_id", "side_id", "start_m", "end_m", "level", "z_min_m", "z_max_m",
                    "position": [x, y]}],
      "gaps": [{"side_id", "level", "start_m", "end_m"}],
      "glass": [{"side_id", "start_m", "end_m", "z_min_m", "z_max_m"}],
      "obstacle": {"center": [x, y], "size_m", "height_m", "yaw"} or null,
      "run": null                     filled in by the run writer (:func:`retailmap.sim.run.simulate_run`)
    }

The run section::

    {"route", "bundle", "bag", "fps", "frames", "duration_s",
     "completed": bool,               the end was reached with no stop point given up
     "stop_reason": str or null,      one line: what went wrong first, where, heading where
     "events": [{"t", "x", "y", "kind": "stuck" | "time_limit", "target": [x, y]}],
     "waypoints_passed": 0.99,        share of the static plan's waypoints passed within 0.35 m
     "pose_noise": "typical",         the localisation setting of the recorded poses ("harsh", ...)
     "coverage": {"sides_total", "sides_filmed", "filmed_threshold": 0.9,
                  "per_side": [{"side_id", "filmed_fraction", "seen": [[start_m, end_m], ...]}]},
                                      per side with products, what the camera saw from the true poses
     "trajectory": {"stamps": [...], "poses": [[x, y, yaw], ...]}}

A side is a face of a shelf in driving order: a robot with a right-facing camera drives ``face_start ->
face_end`` with the shelf on its right (each shelf circled clockwise). ``edge`` is the index ``i`` of the shelf
polygon edge ``polygon[i] -> polygon[i + 1]`` it lies on (traversed backwards). ``start_m`` / ``end_m`` are metres
along the side from ``face_start``. Sides without departments are end panels (no products). A product's
``position`` is the centre of its front face on the face line; one entry per facing.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, NotRequired, TypedDict, cast

from ..errors import TruthError
from ..inputs import load_json
from .schema import TRUTH as TRUTH_SHAPE
from .schema import check_doc

VERSION = 1


class TruthShelf(TypedDict):
    """A shelf unit: ``polygon`` ``[[x, y], ...]`` counter-clockwise; ``wall_edge`` the edge against the wall."""

    id: int
    polygon: list[list[float]]
    against_wall: bool
    wall_edge: int | None


class TruthDepartment(TypedDict):
    """A department's stretch of a side, metres from ``face_start``."""

    department_id: str
    start_m: float
    end_m: float


class TruthSide(TypedDict):
    """A shelf face in driving order (see the module docstring)."""

    id: int
    shelf_id: int
    edge: int
    face_start: list[float]
    face_end: list[float]
    length_m: float
    departments: list[TruthDepartment]


class TruthProduct(TypedDict):
    """One facing of a product: its stretch of a side, its level and the centre of its front face."""

    product_id: str
    side_id: int
    start_m: float
    end_m: float
    level: int
    z_min_m: float
    z_max_m: float
    position: list[float]


class TruthGap(TypedDict):
    """An empty stretch of a level."""

    side_id: int
    level: int
    start_m: float
    end_m: float


class TruthGlass(TypedDict):
    """A stretch of a side behind glass."""

    side_id: int
    start_m: float
    end_m: float
    z_min_m: float
    z_max_m: float


class TruthObstacle(TypedDict):
    """The movable box: centre ``[x, y]``, square side, height, yaw."""

    center: list[float]
    size_m: float
    height_m: float
    yaw: float


class TruthDocument(TypedDict):
    """A ``truth.json`` (version 1); ``run`` is ``None`` until the run writer fills it in.

    The keys :func:`read_truth` requires are required here; the others (a surveyed store may not have them) are
    ``NotRequired``.
    """

    version: int
    preset: NotRequired[str]
    seed: NotRequired[int | None]
    map: str
    catalog: NotRequired[str]
    section_width_m: NotRequired[float]
    shelf_levels: list[list[float]]
    shelf_edge_m: NotRequired[float]
    shelves: list[TruthShelf]
    sides: list[TruthSide]
    products: list[TruthProduct]
    gaps: NotRequired[list[TruthGap]]
    glass: list[TruthGlass]
    obstacle: TruthObstacle | None
    run: NotRequired[dict[str, Any] | None]
    changes: NotRequired[dict[str, Any]]


DECIMALS = 4
REQUIRED = ("version", "map", "shelf_levels", "shelves", "sides", "products", "glass", "obstacle")


def _round(value: Any) -> Any:
    if isinstance(value, float):
        r = round(value, DECIMALS)
        return 0.0 if r == 0 else r  # no "-0.0"
    if isinstance(value, dict):
        return {k: _round(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_round(v) for v in value]
    return value


def dumps_truth(doc: TruthDocument) -> str:
    """Return the canonical text of a truth document: floats rounded, keys sorted, one-space indent, final newline."""
    return json.dumps(_round(doc), sort_keys=True, indent=1, allow_nan=False) + "\n"


def write_truth(doc: TruthDocument, path: str | Path) -> Path:
    """Write a truth document (from the simulator's ``truth_document``, or one read back and given a ``run``)."""
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(dumps_truth(doc), encoding="utf-8")
    return out


def read_truth(path: str | Path) -> TruthDocument:
    """Read and check a ``truth.json``.

    Raises
    ------
    TruthError
        If the file is missing, not JSON, of another version or lacks a required key.
    """
    src = Path(path)
    if not src.exists():
        raise TruthError(f"{src}: truth file not found")
    doc = load_json(src, error=TruthError)
    if not isinstance(doc, dict):
        raise TruthError(f"{src}: expected a JSON object")
    if doc.get("version") != VERSION:
        raise TruthError(f"{src}: truth version {doc.get('version')!r} not understood (expected {VERSION})")
    missing = [k for k in REQUIRED if k not in doc]
    if missing:
        raise TruthError(f"{src}: missing key(s) {', '.join(missing)}")
    check_doc(doc, TRUTH_SHAPE, src, error=TruthError)  # the keys processing and evaluation read
    return cast(TruthDocument, doc)
