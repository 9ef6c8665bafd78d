"""The ground-truth file ``truth.json`` of a simulated store (and, once the robot has run, of the run).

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
      "run": null                     filled in by the run writer (:func:`retailmap.sim.run.simulate_run`):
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
from typing import Any

from ..errors import TruthError
from .records import Store

VERSION = 1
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


def truth_document(store: Store, map_name: str = "map.yaml", catalog_name: str = "planogram_db") -> dict[str, Any]:
    """Return the truth of ``store`` as a JSON-ready dict (schema in the module docstring)."""
    p = store.params
    ob = store.obstacle
    return {
        "version": VERSION,
        "preset": p.preset,
        "seed": store.seed,
        "map": map_name,
        "catalog": catalog_name,
        "section_width_m": p.section_width_m,
        "shelf_levels": [list(lv) for lv in p.shelf_levels],
        "shelf_edge_m": p.shelf_edge_m,
        "shelves": [
            {"id": u.id, "polygon": u.polygon.tolist(), "against_wall": u.against_wall, "wall_edge": u.wall_edge}
            for u in store.units
        ],
        "sides": [
            {
                "id": f.id,
                "shelf_id": f.unit_id,
                "edge": f.edge,
                "face_start": f.face_start.tolist(),
                "face_end": f.face_end.tolist(),
                "length_m": f.length_m,
                "departments": [
                    {"department_id": d.department_id, "start_m": d.start_m, "end_m": d.end_m} for d in f.departments
                ],
            }
            for f in store.faces
        ],
        "products": [
            {
                "product_id": q.product_id,
                "side_id": q.side_id,
                "start_m": q.start_m,
                "end_m": q.end_m,
                "level": q.level,
                "z_min_m": q.z_min_m,
                "z_max_m": q.z_max_m,
                "position": list(q.position),
            }
            for q in sorted(store.placements, key=lambda q: (q.side_id, q.level, q.start_m))
        ],
        "gaps": [
            {"side_id": g.side_id, "level": g.level, "start_m": g.start_m, "end_m": g.end_m}
            for g in sorted(store.gaps, key=lambda g: (g.side_id, g.level, g.start_m))
        ],
        "glass": [
            {"side_id": g.side_id, "start_m": g.start_m, "end_m": g.end_m, "z_min_m": g.z_min_m, "z_max_m": g.z_max_m}
            for g in store.glass
        ],
        "obstacle": None
        if ob is None
        else {"center": list(ob.center), "size_m": ob.size_m, "height_m": ob.height_m, "yaw": ob.yaw},
        "run": None,
    }


def dumps_truth(doc: dict[str, Any]) -> str:
    """Return the canonical text of a truth document: floats rounded, keys sorted, one-space indent, final newline."""
    return json.dumps(_round(doc), sort_keys=True, indent=1, allow_nan=False) + "\n"


def write_truth(doc: dict[str, Any], path: str | Path) -> Path:
    """Write a truth document (e.g. from :func:`truth_document`, or one read back and given a ``run``)."""
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(dumps_truth(doc), encoding="utf-8")
    return out


def read_truth(path: str | Path) -> dict[str, Any]:
    """Read and check a ``truth.json``.

    Raises
    ------
    TruthError
        If the file is missing, not JSON, of another version or lacks a required key.
    """
    src = Path(path)
    try:
        doc = json.loads(src.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise TruthError(f"{src}: truth file not found") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise TruthError(f"{src}: not valid JSON ({exc})") from None
    if not isinstance(doc, dict):
        raise TruthError(f"{src}: expected a JSON object")
    if doc.get("version") != VERSION:
        raise TruthError(f"{src}: truth version {doc.get('version')!r} not understood (expected {VERSION})")
    missing = [k for k in REQUIRED if k not in doc]
    if missing:
        raise TruthError(f"{src}: missing key(s) {', '.join(missing)}")
    return doc
