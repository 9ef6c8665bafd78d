"""The map as a laser sees it: wall points with normals in a KD-tree, a distance field, and scans as points.

A laser return lies on the face of an occupied cell that borders free space, not at the cell's centre, so the
wall points are the midpoints of those faces. Registration (:mod:`retailmap.localization.icp`) finds nearest
wall points in the :class:`~scipy.spatial.cKDTree`; the coarse search (:mod:`retailmap.localization.search`)
reads the distance to the nearest wall from a per-cell field.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy import ndimage
from scipy.spatial import cKDTree

from ..geometry import GridFrame, Pose2D, transform_points
from ..maps import OccupancyGrid

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True, slots=True, eq=False)
class WallModel:
    """The map's laser-visible walls.

    Attributes
    ----------
    points
        ``(N, 2)`` wall points (m, map frame).
    normals
        ``(N, 2)`` unit normals of the walls at the points.
    tree
        KD-tree over ``points``.
    distance
        ``(H, W)`` distance (m) from each cell centre to the nearest occupied cell that borders free space.
    frame
        The grid's placement (for ``distance``).
    """

    points: FloatArray
    normals: FloatArray
    tree: cKDTree
    distance: FloatArray
    frame: GridFrame

    def distance_at(self, world: FloatArray) -> FloatArray:
        """Distance (m) to the nearest wall at map points ``(..., 2)`` (the field's largest value off the grid)."""
        idx = self.frame.world_to_index(world)
        h, w = self.distance.shape
        on = (idx[..., 0] >= 0) & (idx[..., 0] < h) & (idx[..., 1] >= 0) & (idx[..., 1] < w)
        r = np.clip(idx[..., 0], 0, h - 1)
        c = np.clip(idx[..., 1], 0, w - 1)
        far = float(self.distance.max()) if self.distance.size else 0.0
        return np.where(on, self.distance[r, c], far)


def wall_model(grid: OccupancyGrid, neighbours: int = 8) -> WallModel:
    """Build the wall model of a map.

    Parameters
    ----------
    grid
        The store map.
    neighbours
        Neighbours (besides the point itself) whose spread gives a point's normal.

    Notes
    -----
    Wall points sit half a cell from an occupied cell's centre toward each free 4-neighbour. The normal of a
    point is the eigenvector of the smallest eigenvalue of the covariance of it and its nearest wall points:
    across a straight wall the points do not spread, along it they do (a slightly rotated map's staircase of
    faces still gives the wall's direction).
    """
    occ = grid.occupied
    pad_free = np.pad(grid.free, 1, constant_values=False)
    rows_l: list[FloatArray] = []
    cols_l: list[FloatArray] = []
    seen = np.zeros_like(occ)
    for dr, dc in ((-1, 0), (1, 0), (0, -1), (0, 1)):
        beside = occ & pad_free[1 + dr : 1 + dr + occ.shape[0], 1 + dc : 1 + dc + occ.shape[1]]
        seen |= beside
        r, c = np.nonzero(beside)
        rows_l.append(np.asarray(r + 0.5 * dr, dtype=np.float64))
        cols_l.append(np.asarray(c + 0.5 * dc, dtype=np.float64))
    rows, cols = np.concatenate(rows_l), np.concatenate(cols_l)
    pts = grid.frame.cell_to_world(rows, cols).reshape(-1, 2)
    if seen.any():
        dist = np.asarray(ndimage.distance_transform_edt(~seen), dtype=np.float64) * grid.resolution
    else:
        dist = np.full(occ.shape, np.inf)
    if len(pts) < 2:
        return WallModel(pts, np.zeros_like(pts), cKDTree(pts if len(pts) else np.zeros((0, 2))), dist, grid.frame)
    tree = cKDTree(pts)
    k = min(neighbours + 1, len(pts))
    _, idx = tree.query(pts, k=k)
    nb = pts[np.asarray(idx).reshape(len(pts), k)]
    d = nb - nb.mean(axis=1, keepdims=True)
    cov = np.einsum("nki,nkj->nij", d, d)
    _, vecs = np.linalg.eigh(cov)
    return WallModel(pts, np.ascontiguousarray(vecs[:, :, 0]), tree, dist, grid.frame)


def scan_points(
    ranges: npt.ArrayLike,
    angles: npt.ArrayLike,
    mount: Pose2D,
    range_min: float,
    max_range_m: float,
    beam_stride: int = 1,
) -> FloatArray:
    """Usable returns of one scan as ``(K, 2)`` points on base_link (m): finite, in range, every ``beam_stride``-th."""
    r = np.asarray(ranges, dtype=np.float64)[::beam_stride]
    a = np.asarray(angles, dtype=np.float64)[::beam_stride]
    with np.errstate(invalid="ignore"):
        ok = np.isfinite(r) & (r >= range_min) & (r <= max_range_m)
    local = np.stack([r[ok] * np.cos(a[ok]), r[ok] * np.sin(a[ok])], axis=1)
    return transform_points(mount, local).reshape(-1, 2)
