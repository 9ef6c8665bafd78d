"""Read an edited shelf layer back for planning, and refuse what cannot be planned with one-line errors.

A person edits the GeoJSON that ``retailmap shelves`` writes in QGIS or geojson.io: changes a ``kind``,
deletes polygons, draws new ones, merges two into one. :func:`read_layer` takes what the file holds and checks
it against the map: every polygon feature must be a simple polygon of positive area with a known ``kind``,
inside the map, and no two may overlap. Sides in the file are ignored (they are made again from the polygons);
``free_edges`` are kept where they still fit the polygon and probed from the map otherwise.
"""

from __future__ import annotations

import json
import logging
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import shapely
from shapely.geometry import Polygon, shape
from shapely.validation import explain_validity

from ..errors import InputError
from ..maps import OccupancyGrid
from .geojson import POLYGON_KINDS
from .masks import fill_enclosed
from .params import ShelfParams
from .polygons import canonical, free_edges
from .records import Shelf
from .walls import store_floor

log = logging.getLogger(__name__)

#: Two polygons overlapping by more than this (m2) are refused.
OVERLAP_TOL_M2 = 0.01


def _name(i: int, props: dict[str, Any]) -> str:
    """How an error names a feature: its position in the file, and its id if it has one."""
    fid = props.get("id")
    return f"feature {i}" + (f" (id {fid})" if fid is not None else "")


def _polygon(i: int, f: Any, where: str) -> tuple[Polygon, dict[str, Any]] | None:
    """The feature's polygon and properties, ``None`` for a side; raises on anything unusable."""
    if not isinstance(f, dict):
        raise InputError(f"{where}: feature {i} is not a GeoJSON Feature")
    props = f.get("properties") or {}
    if not isinstance(props, dict):
        raise InputError(f"{where}: feature {i}: properties is not an object")
    kind = props.get("kind", "shelf")
    name = _name(i, props)
    if kind == "side":
        return None
    if kind not in POLYGON_KINDS:
        raise InputError(f"{where}: {name}: unknown kind {kind!r} (known: {', '.join(POLYGON_KINDS)}, side)")
    geom = f.get("geometry")
    try:
        g = shape(geom) if geom else None
    except (KeyError, TypeError, ValueError, AttributeError, shapely.errors.GEOSException) as exc:
        raise InputError(f"{where}: {name}: bad geometry ({exc})") from None
    if g is None or g.is_empty:
        raise InputError(f"{where}: {name}: no geometry")
    if g.geom_type == "MultiPolygon" and len(g.geoms) == 1:  # what a merge in QGIS writes
        g = g.geoms[0]
    if g.geom_type != "Polygon":
        raise InputError(f"{where}: {name}: a {kind} must be one Polygon, got {g.geom_type}")
    if not g.is_valid:
        raise InputError(f"{where}: {name}: bad geometry ({explain_validity(g)})")
    if g.area <= 0 or len(g.exterior.coords) < 4:
        raise InputError(f"{where}: {name}: polygon has no area")
    if len(g.interiors):
        raise InputError(f"{where}: {name}: polygon has a hole; draw the shelves around it as separate polygons")
    return g, props


def layer_from_geojson(
    doc: Any, grid: OccupancyGrid, params: ShelfParams | None = None, *, where: str = "shelf layer"
) -> tuple[Shelf, ...]:
    """Check an edited shelf layer against ``grid`` and make its shelves and fixtures.

    Parameters
    ----------
    doc
        The parsed GeoJSON FeatureCollection.
    grid
        The map the layer belongs to.
    params
        ``free_probe_m`` and ``free_min_fraction`` for edges whose flags are missing or no longer fit.
    where
        Names the layer in error messages.

    Returns
    -------
    tuple
        Every polygon as a :class:`Shelf` (``kind`` as in the file), ids as given; features without an id, or
        repeating one, get the next free ids (logged).

    Raises
    ------
    InputError
        One line naming the feature: not a FeatureCollection, unknown kind, bad geometry (not a polygon,
        self-intersecting, no area, a hole), off the map, or overlapping another polygon.
    """
    p = params or ShelfParams()
    if not isinstance(doc, dict) or doc.get("type") != "FeatureCollection" or not isinstance(doc.get("features"), list):
        raise InputError(f"{where}: not a GeoJSON FeatureCollection")
    extent = np.asarray(grid.frame.extent(), dtype=np.float64)
    world = Polygon(extent).buffer(grid.resolution)
    found: list[tuple[int, Polygon, dict[str, Any]]] = []
    for i, f in enumerate(doc["features"]):
        got = _polygon(i, f, where)
        if got is None:
            continue
        g, props = got
        if not world.contains(g):
            x0, y0, x1, y1 = g.bounds
            raise InputError(
                f"{where}: {_name(i, props)}: off the map (polygon spans x {x0:.2f}..{x1:.2f}, y {y0:.2f}..{y1:.2f} m)"
            )
        found.append((i, g, props))
    tree = shapely.STRtree([g for _, g, _ in found])
    for a, (i, g, props) in enumerate(found):
        for b in tree.query(g):
            if b <= a:
                continue
            j, h, other = found[int(b)]
            overlap = g.intersection(h).area
            if overlap > OVERLAP_TOL_M2:
                raise InputError(
                    f"{where}: {_name(i, props)} and {_name(j, other)} overlap by {overlap:.2f} m2 "
                    "(merge them or move one)"
                )
    return _shelves(found, grid, p)


def _shelves(
    found: Sequence[tuple[int, Polygon, dict[str, Any]]], grid: OccupancyGrid, p: ShelfParams
) -> tuple[Shelf, ...]:
    """Make the records: CCW rings, ids, kinds, free-edge flags (kept if they fit, else probed)."""
    used: set[int] = set()
    ids: list[int | None] = []
    for _, _, props in found:
        fid = props.get("id")
        ok = isinstance(fid, int) and not isinstance(fid, bool) and fid >= 0 and fid not in used
        ids.append(int(fid) if ok else None)  # type: ignore[arg-type]
        if ok:
            used.add(int(fid))  # type: ignore[arg-type]
    next_id = max(used, default=-1) + 1
    probe = None
    out = []
    for (i, g, props), fid in zip(found, ids, strict=True):
        if fid is None:
            fid, next_id = next_id, next_id + 1
            log.info("shelf layer feature %d has no usable id; numbered %d", i, fid)
        ring = np.asarray(g.exterior.coords, dtype=np.float64)[:-1]
        poly = canonical(ring)
        kind = str(props.get("kind", "shelf"))
        wall = kind == "wall_shelf" or (kind == "shelf" and bool(props.get("against_wall", False)))
        kind = "wall_shelf" if wall else kind
        flags = props.get("free_edges")
        same_ring = len(poly) == len(ring) and np.allclose(poly, ring)
        if isinstance(flags, list) and len(flags) == len(poly) and same_ring:
            edges = tuple(bool(v) for v in flags)
        else:
            if probe is None:
                probe = _floor(grid, p)
            edges = free_edges(poly, probe, grid.frame, p)
        reason = str(props.get("reason") or "drawn in the shelf layer")
        out.append(Shelf(int(fid), poly, wall, edges, kind, reason))
    return tuple(out)


def _floor(grid: OccupancyGrid, p: ShelfParams) -> np.ndarray:
    """The store floor free edges are probed against (as extraction does, the wall taken as all obstacles)."""
    filled, _ = fill_enclosed(grid.occupied, grid.unknown, grid.free, 1.0, p.speck_max_m2 / grid.resolution**2)
    return store_floor(grid.free & ~filled, np.zeros_like(filled))


def read_layer(path: str | Path, grid: OccupancyGrid, params: ShelfParams | None = None) -> tuple[Shelf, ...]:
    """Read and check the shelf layer at ``path`` (see :func:`layer_from_geojson`)."""
    src = Path(path)
    try:
        doc = json.loads(src.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError(f"{src}: file not found") from None
    except UnicodeDecodeError:
        raise InputError(f"{src}: not a UTF-8 text file") from None
    except json.JSONDecodeError as exc:
        raise InputError(f"{src}: not valid JSON ({exc.msg} at line {exc.lineno})") from None
    return layer_from_geojson(doc, grid, params, where=str(src))
