"""Generate a whole store from a seed: layout, map, catalog, stocked shelves, glass and the movable box."""

from __future__ import annotations

import logging
import math

import cv2
import numpy as np
import numpy.typing as npt

from ..errors import ConfigError
from ..maps import OccupancyGrid
from .catalog_gen import generate_catalog
from .layout import face_sections, layout_units, polygon_mask, rasterize, unit_faces
from .params import StoreParams
from .records import Face, Obstacle, ShelfUnit, Store
from .stocking import department_sequence, place_glass, spans_of, stock_faces

log = logging.getLogger(__name__)

#: Random positions tried for the obstacle before giving up.
OBSTACLE_TRIES = 500


def build_faces(units: tuple[ShelfUnit, ...], p: StoreParams) -> list[Face]:
    """Every face of every unit in driving order, with its sections (no departments yet)."""
    faces: list[Face] = []
    for u in units:
        for edge, a, b in unit_faces(u):
            length = float(np.hypot(*(b - a)))
            is_end = not u.against_wall and edge in (1, 3)
            panel = is_end and not p.end_stands  # a bare end panel carries no products
            sections = np.zeros((0, 2)) if panel else face_sections(length, p.section_width_m)
            faces.append(Face(len(faces), u.id, edge, a, b, sections, ()))
    return faces


def _free_components(blocked: npt.NDArray[np.bool_], radius_cells: float) -> int:
    """Count the connected components of the space a robot of ``radius_cells`` can stand in (8-connected)."""
    free = (~blocked).astype(np.uint8)
    dist = cv2.distanceTransform(free, cv2.DIST_L2, 5)
    ok = (dist > radius_cells).astype(np.uint8)
    n, _ = cv2.connectedComponents(ok, connectivity=8)
    return int(n) - 1


def _dock_cell(grid: OccupancyGrid, clearance_m: npt.NDArray[np.float32], radius_m: float) -> tuple[int, int] | None:
    """``(row, col)`` of the cell nearest the map-frame origin where a robot of ``radius_m`` can stand.

    ``clearance_m`` is each cell's distance (metres) to the nearest occupied cell.
    """
    rows, cols = np.nonzero(clearance_m > radius_m)
    if rows.size == 0:
        return None
    xy = grid.frame.cell_to_world(rows, cols)
    k = int(np.argmin(np.hypot(xy[:, 0], xy[:, 1])))
    return int(rows[k]), int(cols[k])


def place_obstacle(grid: OccupancyGrid, p: StoreParams, rng: np.random.Generator) -> Obstacle:
    """Put the movable box at a random free place that keeps every reachable place reachable.

    Notes
    -----
    Candidate centres keep ``size / sqrt(2) + obstacle_clearance_m`` from every occupied cell (the box clear of
    shelves and walls at any yaw). A candidate is accepted when the free space inflated by ``robot_radius_m``
    has as many connected components with the box as without it: the box splits no region, so a robot can
    still drive around it. The robot's dock (the place a robot can stand nearest the map origin, where
    :func:`~retailmap.routing.plan.plan_route` starts by default) is kept clear: no centre within
    ``size / sqrt(2) + 2 robot_radius_m + obstacle_clearance_m`` of it, so the robot can leave it (a box parked
    beside the dock once kept a revisit's robot from driving at all).

    Raises
    ------
    ConfigError
        If no such place is found.
    """
    res = grid.resolution
    occ = grid.occupied
    dist = cv2.distanceTransform((~occ).astype(np.uint8), cv2.DIST_L2, 5) * res
    need = p.obstacle_size_m / math.sqrt(2) + p.obstacle_clearance_m
    rows, cols = np.nonzero(dist >= need)
    if rows.size == 0:
        raise ConfigError("no free place is wide enough for the obstacle")
    radius = p.robot_radius_m / res
    dock = _dock_cell(grid, dist, p.robot_radius_m)
    keep = (need + 2.0 * p.robot_radius_m) / res
    base = _free_components(occ, radius)
    for _ in range(OBSTACLE_TRIES):
        k = int(rng.integers(rows.size))
        if dock is not None and math.hypot(rows[k] - dock[0], cols[k] - dock[1]) < keep:
            continue  # rejected in the loop, not filtered before it: every other seed keeps its box
        jitter = rng.uniform(-0.5, 0.5, size=2)
        xy = grid.frame.cell_to_world(rows[k] + jitter[0], cols[k] + jitter[1])
        yaw = float(rng.uniform(-math.pi / 4, math.pi / 4))
        ob = Obstacle((round(float(xy[0]), 4), round(float(xy[1]), 4)), p.obstacle_size_m, p.obstacle_height_m,
                      round(yaw, 4))  # fmt: skip
        if _free_components(occ | polygon_mask(grid.frame, ob.footprint), radius) == base:
            return ob
    raise ConfigError(
        f"could not place the obstacle clear of the dock without cutting the store in {OBSTACLE_TRIES} tries"
    )


def generate_store(params: StoreParams, rng: np.random.Generator | int | None = None) -> Store:
    """Generate a store with complete ground truth.

    Parameters
    ----------
    params
        The store's parameters (see :func:`retailmap.sim.params.preset`).
    rng
        Seed or generator. The same integer seed gives the same store, catalog and truth.

    Returns
    -------
    Store
        Map, catalog, units, faces with department spans, product placements, gaps, glass and obstacle.

    Raises
    ------
    ConfigError
        If the parameters cannot make a valid store (units do not fit with 5 ft aisles, too few sections for
        the departments, no place for the obstacle or the glass).
    """
    seed = rng if isinstance(rng, int) else None
    gen = np.random.default_rng(rng)
    cat_rng, dept_rng, stock_rng, glass_rng, obstacle_rng = gen.spawn(5)
    sim_catalog = generate_catalog(params, cat_rng)
    units = layout_units(params)
    faces = build_faces(units, params)
    n_sections = sum(len(f.sections) for f in faces)
    seq = department_sequence(n_sections, [d.id for d in sim_catalog.catalog.departments], params, dept_rng)
    done: list[Face] = []
    k = 0
    for f in faces:
        n = len(f.sections)
        done.append(
            Face(f.id, f.unit_id, f.edge, f.face_start, f.face_end, f.sections, spans_of(f.sections, seq[k : k + n]))
        )
        k += n
    faces_t = tuple(done)
    placements, gaps = stock_faces(faces_t, sim_catalog.catalog.products, params, stock_rng)
    glass = place_glass(faces_t, params, glass_rng)
    grid = rasterize(params, units, name=f"{params.preset}_store")
    obstacle = place_obstacle(grid, params, obstacle_rng) if params.obstacle else None
    log.info(
        "store %s: %d units, %d faces, %d sections, %d placements",
        params.preset, len(units), len(faces_t), n_sections, len(placements),
    )  # fmt: skip
    return Store(params, seed, grid, sim_catalog, units, faces_t, placements, gaps, glass, obstacle)
