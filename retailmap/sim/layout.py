"""Where the shelving units stand, their faces and sections, and the occupancy grid they make.

Notes
-----
The building is ``floor_width_m x floor_depth_m`` with walls of ``wall_thickness_m`` inside its outline, so the
map's border is the wall. Perimeter units stand against the walls listed in ``perimeter_walls``; the free-standing
units stand in a ``rows x cols`` grid in the box left inside the perimeter units. Along every line the free length
``A - n L`` is shared by the ``n + 1`` aisles equally, so each aisle is ``(A - n L) / (n + 1)``; the layout is
refused (``ConfigError``) when that is below ``aisle_width_m``. Perimeter units on one wall are spread the same
way along it, keeping an aisle to the neighbouring walls and to perimeter units there.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt
import shapely

from ..errors import ConfigError
from ..geometry import FloatArray, GridFrame, Pose2D
from ..maps import FREE, OCCUPIED, OccupancyGrid
from .params import StoreParams
from .records import ShelfUnit

#: Polygon edge (counter-clockwise rectangle from the lower-left corner) that touches each wall.
WALL_EDGE = {"bottom": 0, "right": 1, "top": 2, "left": 3}
#: Tolerance of section counting (floating-point lengths).
EPS = 1e-6
#: Coordinates and along-face positions are kept to 0.1 mm.
DECIMALS = 4


def _rect(x0: float, y0: float, x1: float, y1: float) -> FloatArray:
    """Counter-clockwise corners, rounded to the truth file's 0.1 mm so records and file agree exactly."""
    corners = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=np.float64)
    return np.asarray(np.round(corners, DECIMALS), dtype=np.float64)


def _spread(lo: float, hi: float, n: int, length: float, aisle: float, what: str) -> list[float]:
    """Start coordinates of ``n`` items of ``length`` spread over ``[lo, hi]`` with equal aisles."""
    if n == 0:
        return []
    gap = (hi - lo - n * length) / (n + 1)
    if gap < aisle - EPS:
        raise ConfigError(
            f"store too small: {n} {what} of {length:.2f} m in {hi - lo:.2f} m leave aisles of {gap:.2f} m "
            f"(< {aisle:.3f} m)"
        )
    return [lo + gap + k * (length + gap) for k in range(n)]


def layout_units(p: StoreParams) -> tuple[ShelfUnit, ...]:
    """Lay out the shelving units of a store: perimeter units first (in ``perimeter_walls`` order), then the grid.

    Raises
    ------
    ConfigError
        If the units do not fit with aisles of at least ``aisle_width_m``.
    """
    t = p.wall_thickness_m
    x0, y0, x1, y1 = t, t, p.floor_width_m - t, p.floor_depth_m - t
    count = {w: p.perimeter_walls.count(w) for w in WALL_EDGE}
    d = p.perimeter_depth_m
    ix0, ix1 = x0 + (d if count["left"] else 0.0), x1 - (d if count["right"] else 0.0)
    iy0, iy1 = y0 + (d if count["bottom"] else 0.0), y1 - (d if count["top"] else 0.0)
    plen = p.perimeter_sections * p.section_width_m
    polys: list[tuple[FloatArray, int]] = []
    starts = {
        w: _spread(
            *((ix0, ix1) if w in ("top", "bottom") else (iy0, iy1)),
            count[w],
            plen,
            p.aisle_width_m,
            f"perimeter units on the {w} wall",
        )
        for w in WALL_EDGE
    }
    used = dict.fromkeys(WALL_EDGE, 0)
    for wall in p.perimeter_walls:
        s = starts[wall][used[wall]]
        used[wall] += 1
        rect = {
            "top": (s, y1 - d, s + plen, y1),
            "bottom": (s, y0, s + plen, y0 + d),
            "left": (x0, s, x0 + d, s + plen),
            "right": (x1 - d, s, x1, s + plen),
        }[wall]
        polys.append((_rect(*rect), WALL_EDGE[wall]))
    ulen = p.unit_sections * p.section_width_m
    xs = _spread(ix0, ix1, p.unit_cols, ulen, p.aisle_width_m, "unit columns")
    ys = _spread(iy0, iy1, p.unit_rows, p.unit_depth_m, p.aisle_width_m, "unit rows")
    for yy in reversed(ys):  # rows from the top of the map down, units left to right
        for xx in xs:
            polys.append((_rect(xx, yy, xx + ulen, yy + p.unit_depth_m), -1))
    return tuple(ShelfUnit(i, poly, edge >= 0, edge) for i, (poly, edge) in enumerate(polys))


def unit_faces(unit: ShelfUnit) -> list[tuple[int, FloatArray, FloatArray]]:
    """List the faces of a unit as ``(edge, face_start, face_end)`` in clockwise (driving) order, wall edge left out.

    Notes
    -----
    The counter-clockwise edge ``i`` runs ``polygon[i] -> polygon[i + 1]``; circling clockwise visits edges
    ``i = 0, n-1, ..., 1`` and runs each backwards, which keeps the unit on the robot's right.
    """
    n = len(unit.polygon)
    out = []
    for i in [0, *range(n - 1, 0, -1)]:
        if i != unit.wall_edge:
            out.append((i, unit.polygon[(i + 1) % n].copy(), unit.polygon[i].copy()))
    return out


def face_sections(length_m: float, section_m: float) -> FloatArray:
    """``(S, 2)`` along-face intervals of the whole sections on a face, centred (slack split at both ends)."""
    n = math.floor(length_m / section_m + EPS)
    margin = max(0.0, (length_m - n * section_m) / 2)
    k = np.arange(n, dtype=np.float64)
    out = np.stack([margin + k * section_m, margin + (k + 1) * section_m], axis=1).reshape(n, 2)
    return np.round(out, DECIMALS) + 0.0  # + 0.0 turns -0.0 into 0.0


def polygon_mask(frame: GridFrame, polygon: npt.ArrayLike) -> npt.NDArray[np.bool_]:
    """``(H, W)`` mask of the cells whose centres lie inside (or on) a map-metre polygon ``(N, 2)``."""
    poly = shapely.Polygon(np.asarray(polygon, dtype=np.float64))
    mask = np.zeros((frame.height, frame.width), dtype=bool)
    corners = frame.world_to_cell(np.asarray(poly.exterior.coords))
    r0, c0 = np.floor(corners.min(axis=0)).astype(int) - 1
    r1, c1 = np.ceil(corners.max(axis=0)).astype(int) + 1
    r0, c0 = max(r0, 0), max(c0, 0)
    r1, c1 = min(r1, frame.height - 1), min(c1, frame.width - 1)
    if r1 < r0 or c1 < c0:
        return mask
    rr, cc = np.mgrid[r0 : r1 + 1, c0 : c1 + 1]
    xy = frame.cell_to_world(rr.ravel(), cc.ravel())
    inside = shapely.contains_xy(shapely.buffer(poly, 1e-9), xy[:, 0], xy[:, 1])
    mask[rr.ravel()[inside], cc.ravel()[inside]] = True
    return mask


def rasterize(p: StoreParams, units: tuple[ShelfUnit, ...], name: str = "map") -> OccupancyGrid:
    """Draw the occupancy grid as a floor plan: walls and units occupied, everything else free (no unknown cells)."""
    res = p.resolution_m
    w, h = round(p.floor_width_m / res), round(p.floor_depth_m / res)
    frame = GridFrame(res, Pose2D(0.0, 0.0, 0.0), h, w)
    data = np.full((h, w), FREE, dtype=np.int8)
    t = max(1, round(p.wall_thickness_m / res))
    data[:t, :] = data[-t:, :] = data[:, :t] = data[:, -t:] = OCCUPIED
    for u in units:
        data[polygon_mask(frame, u.polygon)] = OCCUPIED
    return OccupancyGrid(data, frame, name=name)
