"""Shelves and sides as a GeoJSON FeatureCollection in map metres, and back.

Coordinates are map-frame metres (not longitude/latitude; RFC 7946's CRS rule is waived, as for any local
plan). Each feature has ``properties.kind``:

- ``"shelf"`` (free-standing), ``"wall_shelf"`` (against the wall) or ``"fixture"`` (not shelving, not filmed
  by default): a Polygon (one closed CCW ring) with ``id``, ``reason`` (why it got its kind),
  ``against_wall`` and ``free_edges`` (one flag per edge: filmed or not);
- ``"side"``: a LineString ``[start, end]`` in driving order with ``id``, ``shelf_id``, ``edge``, ``face_start``,
  ``face_end`` and ``offset_m``.

The file is the store's shelf layer: a person reviews it in any GeoJSON editor (QGIS, geojson.io), changes a
``kind``, deletes, adds or merges polygons, and :func:`retailmap.shelves.layer.read_layer` reads it back for
planning (sides are then made again from the polygons).
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from .records import Shelf, ShelfSide

#: The kinds a shelf-layer polygon may have.
POLYGON_KINDS = ("shelf", "wall_shelf", "fixture")


def _pt(p: Any) -> list[float]:
    return [float(p[0]), float(p[1])]


def to_geojson(shelves: Iterable[Shelf], sides: Iterable[ShelfSide] = (), *, name: str = "") -> dict[str, Any]:
    """Build the FeatureCollection of shelves (Polygons) and sides (LineStrings)."""
    features: list[dict[str, Any]] = []
    for s in shelves:
        ring = [_pt(p) for p in s.polygon]
        features.append(
            {
                "type": "Feature",
                "geometry": {"type": "Polygon", "coordinates": [[*ring, ring[0]]]},
                "properties": {
                    "kind": "wall_shelf" if s.kind == "shelf" and s.against_wall else s.kind,
                    "id": int(s.id),
                    "reason": s.reason,
                    "against_wall": bool(s.against_wall),
                    "free_edges": [bool(f) for f in s.free_edges],
                },
            }
        )
    for d in sides:
        features.append(
            {
                "type": "Feature",
                "geometry": {"type": "LineString", "coordinates": [_pt(d.start), _pt(d.end)]},
                "properties": {
                    "kind": "side",
                    "id": int(d.id),
                    "shelf_id": int(d.shelf_id),
                    "edge": int(d.edge),
                    "face_start": _pt(d.face_start),
                    "face_end": _pt(d.face_end),
                    "offset_m": float(d.offset_m),
                },
            }
        )
    doc: dict[str, Any] = {"type": "FeatureCollection", "features": features}
    if name:
        doc["name"] = name
    return doc


def from_geojson(doc: dict[str, Any], *, where: str = "GeoJSON") -> tuple[tuple[Shelf, ...], tuple[ShelfSide, ...]]:
    """Read shelves (fixtures too) and sides back from a FeatureCollection made by :func:`to_geojson`.

    No checks beyond the structure; an edited layer goes through :func:`retailmap.shelves.layer.read_layer`.

    Raises
    ------
    InputError
        If the document is not such a FeatureCollection (``where`` names it in the message).
    """
    try:
        if doc.get("type") != "FeatureCollection":
            raise InputError(f"{where}: not a GeoJSON FeatureCollection")
        shelves: list[Shelf] = []
        sides: list[ShelfSide] = []
        for f in doc["features"]:
            props, geom = f["properties"], f["geometry"]
            kind = props.get("kind")
            if kind in POLYGON_KINDS:
                ring = np.asarray(geom["coordinates"][0], dtype=np.float64)
                if len(ring) > 1 and np.array_equal(ring[0], ring[-1]):
                    ring = ring[:-1]
                edges = tuple(bool(v) for v in props.get("free_edges", ()))
                wall = kind == "wall_shelf" or (kind == "shelf" and bool(props.get("against_wall", False)))
                kind = "wall_shelf" if wall else kind
                reason = str(props.get("reason", ""))
                shelves.append(Shelf(int(props["id"]), ring, wall, edges, kind, reason))
            elif kind == "side":
                (x0, y0), (x1, y1) = geom["coordinates"]
                sides.append(
                    ShelfSide(
                        int(props["id"]),
                        int(props["shelf_id"]),
                        int(props["edge"]),
                        np.array([x0, y0], dtype=np.float64),
                        np.array([x1, y1], dtype=np.float64),
                        np.asarray(props["face_start"], dtype=np.float64),
                        np.asarray(props["face_end"], dtype=np.float64),
                        float(props["offset_m"]),
                    )
                )
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise InputError(f"{where}: malformed shelf feature ({exc!r})") from None
    return tuple(shelves), tuple(sides)


def write_geojson(
    path: str | Path, shelves: Iterable[Shelf], sides: Iterable[ShelfSide] = (), *, name: str = ""
) -> Path:
    """Write :func:`to_geojson` to ``path`` (UTF-8, indented); returns the path."""
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(to_geojson(shelves, sides, name=name), indent=1) + "\n", encoding="utf-8")
    return out


def read_geojson(path: str | Path) -> tuple[tuple[Shelf, ...], tuple[ShelfSide, ...]]:
    """Read shelves and sides from a file written by :func:`write_geojson`."""
    p = Path(path)
    try:
        doc = json.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError(f"{p}: file not found") from None
    except json.JSONDecodeError as exc:
        raise InputError(f"{p}: not valid JSON ({exc.msg} at line {exc.lineno})") from None
    if not isinstance(doc, dict):
        raise InputError(f"{p}: not a GeoJSON FeatureCollection")
    return from_geojson(doc, where=str(p))
