"""Seeded generators of benchmark instances beyond the shared files: Campos-style DRPP, stacker-crane ATSP, stores.

- ``campos_drpp``: a directed rural postman instance with the structure of the Campos & Savall P80 files
  (``../shared/data/drpp``): the first ``k`` vertices carry the required arcs, split into weakly connected
  components of 2-8 vertices; the rest of the digraph is non-required arcs; an arc of each component runs both
  ways now and then; costs uniform in 1..200 as in the P80 files; strongly connected (a random Hamiltonian
  circuit of non-required arcs, then random arcs up to a mean out-degree of about 3). With
  ``parallel=True`` some required arcs get a cheaper non-required copy, as in the ``.1`` / ``.3_3`` files.
  Written in the Campos file format so the reader and CLI are exercised.
- ``stacker_crane_atsp``: the structure of TSPLIB's rbg family (Ascheuer's stacker-crane instances): each job
  picks up at one rack position and drops at another; ``c_ij`` = travel from job ``i``'s drop to job ``j``'s
  pick-up on a line of ``slots`` positions (many equal, small integer costs). The real rbg358/403/443 are not
  in ``../shared/data``; these are stand-ins of the same family, not those instances.
- ``store_params``: the ``large`` simulator preset with a bigger grid of units (300-500 shelf sides).
- ``irregular_store``: a drawn plan of rows of gondolas that are not all alike, as stores are: every row its own
  depth and aisle, every gondola its own number of sections, the cross aisles of one row not in line with the
  next. No two units repeat exactly, so the route has none of the perfect grid's symmetric twins.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from shapely.geometry import box

from retailmap.maps import FREE, OccupancyGrid
from retailmap.sim import preset
from retailmap.sim.params import StoreParams
from retailmap.sim.plan_drawing import rasterize_plan, uniform_round


def campos_drpp(path: Path, n_vertices: int, n_components: int, seed: int, *, parallel: bool = False) -> Path:
    """Write a Campos-format DRPP instance with ``n_vertices`` vertices and ``n_components`` required components."""
    rng = np.random.default_rng(seed)
    sizes = rng.integers(2, 9, size=n_components)
    while sizes.sum() > n_vertices // 2:
        sizes = np.maximum(sizes - 1, 2)
    arcs: dict[tuple[int, int, int], int] = {}  # (tail, head, status) -> cost
    start = 1
    for size in sizes.tolist():
        members = list(range(start, start + size))
        start += size
        for k in range(1, size):  # a random spanning tree of the component, each edge oriented at random
            a, b = members[k], members[int(rng.integers(0, k))]
            t, h = (a, b) if rng.random() < 0.5 else (b, a)
            arcs[(t, h, 1)] = int(rng.integers(1, 201))
            if rng.random() < 0.2:
                arcs[(h, t, 1)] = int(rng.integers(1, 201))
    order = rng.permutation(np.arange(1, n_vertices + 1)).tolist()
    for a, b in zip(order, order[1:] + order[:1], strict=True):
        if (a, b, 1) not in arcs:
            arcs[(a, b, 0)] = int(rng.integers(1, 201))
    while len(arcs) < 3 * n_vertices:
        a, b = (int(v) for v in rng.integers(1, n_vertices + 1, size=2))
        if a != b and (a, b, 0) not in arcs and (a, b, 1) not in arcs:
            arcs[(a, b, 0)] = int(rng.integers(1, 201))
    if parallel:
        for t, h, status in [k for k in arcs if k[2] == 1]:
            if rng.random() < 0.3 and (t, h, 0) not in arcs:
                arcs[(t, h, 0)] = max(1, arcs[(t, h, status)] // 2)
    lines = [str(n_vertices), str(int(sizes.sum())), str(len(arcs)), str(n_components)]
    lines.append(",".join(str(s) for s in sizes.tolist()))
    lines += [f"{t},{h},{cost},{status}" for (t, h, status), cost in arcs.items()]
    path.write_bytes(("\r\n".join(lines) + "\r\n").encode("ascii"))
    return path


def stacker_crane_atsp(n: int, seed: int, slots: int = 60) -> np.ndarray:
    """``(n, n) int64`` stacker-crane ATSP: ``c_ij = |drop_i - pick_j|`` on a rack of ``slots`` positions."""
    rng = np.random.default_rng(seed)
    pick = rng.integers(0, slots, size=n)
    drop = rng.integers(0, slots, size=n)
    costs = np.abs(drop[:, None] - pick[None, :]).astype(np.int64)
    np.fill_diagonal(costs, 0)
    return costs


def store_params(rows: int, cols: int) -> StoreParams:
    """The ``large`` preset with a ``rows x cols`` grid of free-standing units, the floor sized to fit."""
    return preset(
        "large", unit_rows=rows, unit_cols=cols, floor_width_m=6.6 * cols + 3.0, floor_depth_m=2.9 * rows + 5.0
    )


def irregular_store(seed: int, rows: int, per_row: int, resolution: float = 0.05) -> OccupancyGrid:
    """A walled store of ``rows`` rows of ``per_row`` gondolas of drawn, unequal sizes (about ``4 rows per_row`` sides).

    Notes
    -----
    Per store: a section length in 1.0-1.33 m. Per row: a depth in 0.9-1.3 m and the aisle after it in
    1.6-2.8 m. Per gondola: 3-6 sections and the cross aisle after it in 1.6-3.0 m (2 sections 1.3 m deep are
    squarish: the default rules call such a blob a fixture). Walls 0.3 m thick, 2.5 m of free floor inside
    them round the rows. Dimensions are rounded to 5 cm, as a drawn plan's are.
    """
    rng = np.random.default_rng(seed)
    section = uniform_round(rng, 1.0, 1.33, 0.01)
    boxes, width, y = [], 0.0, 2.5
    for _ in range(rows):
        depth, x = uniform_round(rng, 0.9, 1.3), 2.5
        for _ in range(per_row):
            length = section * int(rng.integers(3, 7))
            boxes.append(box(x, y, x + length, y + depth))
            x += length + uniform_round(rng, 1.6, 3.0)
        width = max(width, x)
        y += depth + uniform_round(rng, 1.6, 2.8)
    w, h, t = width + 2.5 - 1.6, y + 2.5 - 1.6, 0.3  # the last cross aisle and row aisle become the floor's margin
    walls = [box(0, 0, w, t), box(0, h - t, w, h), box(0, 0, t, h), box(w - t, 0, w, h)]
    return rasterize_plan((w, h), boxes + walls, FREE, None, resolution, f"irregular-{seed}-{rows}x{per_row}")
