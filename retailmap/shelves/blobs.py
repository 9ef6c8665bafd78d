"""Obstacle blobs -> shelf candidates: the outer wall, perimeter shelving, SLAM insides, touching racks.

A blob is a pair ``(cols, rows)`` of int64 cell arrays; :func:`segment` returns the candidates with a flag
saying whether each stands against the outer wall.
"""

from __future__ import annotations

import itertools

import cv2
import numpy as np
import numpy.typing as npt

from ..maps import OccupancyGrid
from .interiors import interior_labels
from .joints import split_joints, split_twins
from .masks import Mask, border_connected, cells, open_thick
from .params import ShelfParams
from .walls import wall_thickness

Cells = tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]


def _wall_labels(
    labels: npt.NDArray[np.int32], stats: npt.NDArray[np.int32], exterior: Mask, grid: OccupancyGrid, p: ShelfParams
) -> set[int]:
    """Labels of the components that form the outer wall."""
    touch = np.concatenate([labels[0], labels[-1], labels[:, 0], labels[:, -1]])
    near_ext = cv2.dilate(exterior.astype(np.uint8), np.ones((3, 3), np.uint8)) > 0
    walls = set(np.unique(touch).tolist()) | set(np.unique(labels[near_ext]).tolist())
    walls.discard(0)
    min_cells = p.wall_enclose_min_m2 / grid.resolution**2
    for k in range(1, len(stats)):
        x, y, w, h = (int(v) for v in stats[k, :4])
        if k in walls or w * h < min_cells:
            continue
        if _encloses_floor(labels[y : y + h, x : x + w] == k, grid.free[y : y + h, x : x + w], min_cells):
            walls.add(k)
    return walls


def _encloses_floor(sub: Mask, free: Mask, min_cells: float) -> bool:
    """Whether a blob (``sub``, cropped with ``free`` to its bounding box) encloses the store floor: a wall.

    It does if its holes hold at least ``min_cells`` free cells, or, for a blob whose box is at least ten times
    that, if it is a wall with doors (:func:`_encloses_with_door`).
    """
    holes = ~border_connected(~sub) & ~sub
    if holes.any() and free[holes].sum() >= min_cells:
        return True
    return sub.size >= 10 * min_cells and _encloses_with_door(sub, free, 10 * min_cells)


def _encloses_with_door(sub: Mask, free: Mask, min_free_cells: float) -> bool:
    """Whether a component is a wall with doors: a thin outline whose convex hull holds much free floor.

    A wall with a door in it encloses no hole, but it covers less than a quarter of its convex hull and the hull
    holds at least ``min_free_cells`` free cells (joined gondolas, even a comb, fill their hull far more).
    """
    contours, _ = cv2.findContours(sub.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    hull = cv2.convexHull(np.vstack(contours))
    inside = np.zeros(sub.shape, np.uint8)
    cv2.fillConvexPoly(inside, hull, 1)
    area = int(inside.sum())
    return area > 0 and sub.sum() < 0.25 * area and int((free & (inside > 0) & ~sub).sum()) >= min_free_cells


def _blobs(mask: Mask) -> list[tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]]:
    """Cells ``(cols, rows)`` of each 8-connected component of ``mask``."""
    n, labels = cv2.connectedComponents(mask.astype(np.uint8), connectivity=8)
    ys, xs = np.nonzero(labels)
    order = np.argsort(labels[ys, xs], kind="stable")
    lab = labels[ys, xs][order]
    cuts = np.searchsorted(lab, np.arange(1, n + 1))
    return [(xs[order][a:b], ys[order][a:b]) for a, b in itertools.pairwise(cuts)]


def _labelled_blobs(labels: npt.NDArray[np.int32], n: int) -> list[tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]]:
    """Cells ``(cols, rows)`` of the blobs ``1 .. n`` of a label image."""
    ys, xs = np.nonzero(labels)
    lab = labels[ys, xs]
    order = np.argsort(lab, kind="stable")
    cuts = np.searchsorted(lab[order], np.arange(1, n + 2))
    return [(xs[order][a:b], ys[order][a:b]) for a, b in itertools.pairwise(cuts)]


def _shelf_sized(xs: npt.NDArray[np.int64], ys: npt.NDArray[np.int64], p: ShelfParams, res: float) -> bool:
    """Whether a blob is at least ``min_area_m2`` and its minimum-area rectangle ``min_length_m`` long."""
    if len(xs) * res * res < p.min_area_m2:
        return False
    (_, _), (w, h), _ = cv2.minAreaRect(np.stack([xs, ys], axis=1).astype(np.float32))
    return (max(w, h) + 1.0) * res >= p.min_length_m


def _depth_m(xs: npt.NDArray[np.int64], ys: npt.NDArray[np.int64], res: float) -> float:
    """Shorter side of a blob's minimum-area rectangle in metres."""
    (_, _), (w, h), _ = cv2.minAreaRect(np.stack([xs, ys], axis=1).astype(np.float32))
    return (min(w, h) + 1.0) * res


def split_necks(
    xs: npt.NDArray[np.int64], ys: npt.NDArray[np.int64], p: ShelfParams, res: float
) -> list[tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]]:
    """Split a blob at necks thinner than ``neck_width_m`` and trim thin spurs.

    The opened parts are used only if the shelf-sized ones hold at least three quarters of the blob's cells; a
    blob thinner than the neck width (a joined dashed rack, a rack drawn as a thin box) is returned whole.
    """
    if p.neck_width_m <= 0:
        return [(xs, ys)]
    x0, y0 = xs.min(), ys.min()
    sub = np.zeros((ys.max() - y0 + 1, xs.max() - x0 + 1), dtype=bool)
    sub[ys - y0, xs - x0] = True
    opened = open_thick(np.pad(sub, 1), p.neck_width_m / res + 1.0)[1:-1, 1:-1]
    parts = [(px + x0, py + y0) for px, py in _blobs(opened) if _shelf_sized(px, py, p, res)]
    if sum(len(px) for px, _ in parts) < 0.75 * len(xs):
        return [(xs, ys)]
    return parts


def _drop_wall_insides(
    seeded: npt.NDArray[np.int32], wall: Mask, grid: OccupancyGrid, p: ShelfParams
) -> npt.NDArray[np.int32]:
    """Unseed the SLAM insides of the outer wall that are the wall's own inside, not shelving against it.

    A wall thicker than a few cells shows in a laser map as two faces with unknown cells between, and that
    inside is seeded like a shelf's. A seed that encloses the store floor as a wall does
    (:func:`_encloses_floor`) is the wall: its cells go back to the wall, whose thickened stretches are then
    cut out as wall shelving like those of a drawn wall. A shelf never encloses the floor.
    """
    ids = np.unique(seeded[wall & (seeded > 0)])
    min_cells = p.wall_enclose_min_m2 / grid.resolution**2
    out = seeded
    for k in ids.tolist():
        ys, xs = np.nonzero(seeded == k)
        y0, x0 = int(ys.min()), int(xs.min())
        sub = np.zeros((int(ys.max()) - y0 + 1, int(xs.max()) - x0 + 1), dtype=bool)
        sub[ys - y0, xs - x0] = True
        if _encloses_floor(sub, grid.free[y0 : y0 + sub.shape[0], x0 : x0 + sub.shape[1]], min_cells):
            out = np.where(seeded == k, 0, out)
    return out


def segment(
    filled: Mask, occupied: Mask, exterior: Mask, grid: OccupancyGrid, p: ShelfParams
) -> tuple[list[tuple[npt.NDArray[np.int64], npt.NDArray[np.int64], bool]], Mask, float]:
    """Cut the obstacles into shelf candidates.

    Parameters
    ----------
    filled
        ``(H, W)`` obstacles with enclosed unknown filled.
    occupied
        ``(H, W)`` occupied cells (outlines), after gap closing and dash joining.
    exterior
        ``(H, W)`` unknown cells outside the building.
    grid, p
        The map and the parameters.

    Returns
    -------
    candidates
        ``(cols, rows, against_wall)`` per candidate blob.
    wall
        ``(H, W)`` the outer wall without perimeter shelving and the shelves seeded in it.
    wall_thickness_m
        The wall thickness ``t`` used (given, or estimated by :func:`~retailmap.shelves.walls.wall_thickness`).

    Notes
    -----
    Components that touch the image border or the exterior, or enclose free floor, are the outer wall. In a
    wall component every shelf-sized SLAM inside (see :func:`interior_labels`) is a shelf, unless it encloses
    the store floor (the inside of a thick wall seen on both faces, :func:`_drop_wall_insides`), and what a
    disk ``max(wall_shelf_ratio * t, t + wall_shelf_extra_m)`` across fits into is perimeter shelving (a wall
    stretch markedly thicker than the wall), cut into units where gondolas join it or each other
    (:func:`~retailmap.shelves.joints.split_joints`). A SLAM inside is cut only where it is too deep for one
    shelf, or into twin gondolas back to back (:func:`~retailmap.shelves.joints.split_twins`). A free-standing
    component is split by its insides only if they make up at least half of it (racks standing end to end);
    otherwise it is one blob, split at necks thinner than ``neck_width_m``.
    """
    res = grid.resolution
    seeded, n_seeded = interior_labels(filled, occupied, grid.frame, p)
    _, raw_labels, raw_stats, _ = cv2.connectedComponentsWithStats(filled.astype(np.uint8), connectivity=8)
    labels: npt.NDArray[np.int32] = np.asarray(raw_labels, dtype=np.int32)
    stats: npt.NDArray[np.int32] = np.asarray(raw_stats, dtype=np.int32)
    wall_ids = _wall_labels(labels, stats, exterior, grid, p)
    is_wall = np.zeros(len(stats), dtype=bool)
    is_wall[sorted(wall_ids)] = True
    seed_cells = np.bincount(labels[seeded > 0], minlength=len(stats))
    use_seeds = is_wall | (seed_cells >= 0.5 * stats[:, cv2.CC_STAT_AREA])
    use_seeds[0] = False
    seeded = np.where(use_seeds[labels], seeded, 0)
    seeded = _drop_wall_insides(seeded, is_wall[labels], grid, p)
    wall_all = is_wall[labels] & (seeded == 0)
    t = p.wall_thickness_m or wall_thickness(wall_all, res, p.wall_max_thickness_m)
    thick = open_thick(wall_all, max(p.wall_shelf_ratio * t, t + p.wall_shelf_extra_m) / res + 1.0)
    wall = wall_all & ~thick
    near_wall = cv2.dilate((wall | exterior).astype(np.uint8), np.ones((3, 3), np.uint8)) > 0
    min_contact = cells(p.min_edge_m, grid.frame)
    out: list[tuple[npt.NDArray[np.int64], npt.NDArray[np.int64], bool]] = [
        (a, b, True) for xs, ys in _blobs(thick) for a, b in split_joints(xs, ys, p, res, trim=True)
    ]
    for xs, ys in _labelled_blobs(seeded, n_seeded):
        if len(xs):
            against = bool(near_wall[ys, xs].sum() >= min_contact)
            # SLAM insides are ragged: cut what would be too deep for one shelf (joined racks, a T), and twins
            parts = (
                split_joints(xs, ys, p, res) if _depth_m(xs, ys, res) > p.max_depth_m else split_twins(xs, ys, p, res)
            )
            out += [(a, b, against) for a, b in parts]
    loose = filled & ~is_wall[labels] & ~use_seeds[labels]
    for xs, ys in _blobs(loose):
        out += [(a, b, False) for px, py in split_necks(xs, ys, p, res) for a, b in split_joints(px, py, p, res)]
    return out, wall, float(t)
