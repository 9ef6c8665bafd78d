"""A processed run (``RUN_DIR``) as the store database records it: sides, department spans, objects, hash.

The run's identity is :func:`content_hash`: SHA-256 over the exact bytes of ``virtual_map.json`` and
``departments.json`` (not ``report.json``, whose timings differ between two processings of one upload). Adding
the same run twice is recognized by it. The store's identity is the map it was processed on
(:func:`map_hash`, over the grid's cells, resolution and origin) and the shelf layer found on it
(:func:`shelf_hash`, over every side's id, shelf and end points to the centimetre).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import InputError
from ..inputs import load_json, read_bytes
from ..maps import OccupancyGrid

HASHED_FILES = ("virtual_map.json", "departments.json")


@dataclass(frozen=True, slots=True)
class SideRecord:
    """A shelf side: id, shelf, ``face_start`` / ``face_end`` (map metres) and length."""

    side_id: int
    shelf_id: int
    start: tuple[float, float]
    end: tuple[float, float]
    length_m: float

    def point(self, along_m: float) -> tuple[float, float]:
        """The map position ``along_m`` metres from ``face_start``."""
        t = along_m / self.length_m if self.length_m > 0 else 0.0
        return (self.start[0] + t * (self.end[0] - self.start[0]), self.start[1] + t * (self.end[1] - self.start[1]))


@dataclass(frozen=True, slots=True)
class SpanRecord:
    """A department's stretch ``[start_m, end_m]`` of one side."""

    side_id: int
    start_m: float
    end_m: float
    department_id: str


@dataclass(frozen=True, slots=True)
class ObjectRecord:
    """A recognized object: where (side, level, interval, map position), what (``product_id``) and how sure."""

    object_id: int
    side_id: int
    level: int
    start_m: float
    end_m: float
    position: tuple[float, float]
    product_id: str
    probability: float
    observations: int
    probs: tuple[tuple[str, float], ...] = ()


@dataclass(frozen=True, slots=True, eq=False)
class RunDocs:
    """What the database takes from a ``RUN_DIR``."""

    run_dir: Path
    content_hash: str
    sides: tuple[SideRecord, ...]
    spans: tuple[SpanRecord, ...]
    objects: tuple[ObjectRecord, ...]
    map_path: Path | None
    catalog_path: Path | None
    frames_used: int | None


def content_hash(run_dir: Path) -> str:
    """SHA-256 (hex) of the run's hashed documents, each preceded by its name."""
    h = hashlib.sha256()
    for name in HASHED_FILES:
        h.update(name.encode() + b"\0")
        h.update(read_bytes(run_dir / name))
    return h.hexdigest()


def map_hash(grid: OccupancyGrid) -> str:
    """SHA-256 of a map's cells, shape, resolution and origin (not of its file names)."""
    h = hashlib.sha256()
    h.update(repr((grid.data.shape, round(grid.resolution, 6))).encode())
    o = grid.frame.origin
    h.update(repr((round(o.x, 4), round(o.y, 4), round(o.yaw, 6))).encode())
    h.update(grid.data.tobytes())
    return h.hexdigest()


def shelf_hash(sides: tuple[SideRecord, ...]) -> str:
    """SHA-256 of the shelf layer: every side's id, shelf id and end points rounded to 1 cm."""
    rows = [(s.side_id, s.shelf_id, *(round(v, 2) for v in (*s.start, *s.end))) for s in sides]
    return hashlib.sha256(json.dumps(sorted(rows)).encode()).hexdigest()


def _load(path: Path) -> Any:
    if not path.exists():
        raise InputError(f"{path}: not found (is {path.parent} a processed run?)")
    return load_json(path)


def _input_path(report: dict[str, Any], key: str, run_dir: Path) -> Path | None:
    value = (report.get("inputs") or {}).get(key)
    if not value:
        return None
    p = Path(value)
    for cand in (p, run_dir / p, run_dir.parent / p):
        if cand.exists():
            return cand
    return p


def _xy(value: Any) -> tuple[float, float]:
    return (float(value[0]), float(value[1]))


def _side(s: dict[str, Any]) -> SideRecord:
    return SideRecord(
        int(s["side_id"]), int(s["shelf_id"]), _xy(s["face_start"]), _xy(s["face_end"]), float(s["length_m"])
    )


def _object(o: dict[str, Any]) -> ObjectRecord:
    return ObjectRecord(
        object_id=int(o["id"]),
        side_id=int(o["side_id"]),
        level=int(o["level"]),
        start_m=float(o["start_m"]),
        end_m=float(o["end_m"]),
        position=_xy(o["position"]),
        product_id=str(o["label"]),
        probability=float(o["confidence"]),
        observations=int(o["observations"]),
        probs=tuple((str(k), float(v)) for k, v in o.get("probs", {}).items()),
    )


def read_run(run_dir: str | Path) -> RunDocs:
    """Read a processed run.

    Raises
    ------
    InputError
        If a document is missing, not JSON or lacks a field.
    """
    root = Path(run_dir)
    if not root.is_dir():
        raise InputError(f"{root}: run folder not found")
    vm = _load(root / "virtual_map.json")
    dep = _load(root / "departments.json")
    report_path = root / "report.json"
    report = _load(report_path) if report_path.exists() else {}
    try:
        sides = tuple(_side(s) for s in dep["sides"])
        spans = tuple(
            SpanRecord(int(s["side_id"]), float(d["start_m"]), float(d["end_m"]), str(d["department_id"]))
            for s in dep["sides"]
            for d in s["departments"]
            if float(d["end_m"]) - float(d["start_m"]) > 1e-6  # snapping can leave empty spans
        )
        objects = tuple(_object(o) for o in vm["objects"])
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        raise InputError(f"{root}: run documents malformed ({type(exc).__name__}: {exc})") from None
    frames = (report.get("frames") or {}).get("used")
    return RunDocs(
        root,
        content_hash(root),
        sides,
        spans,
        objects,
        _input_path(report, "map", root),
        _input_path(report, "catalog", root),
        None if frames is None else int(frames),
    )
