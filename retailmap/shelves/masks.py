"""Mask operations of shelf extraction, and the inflated free-space mask shared with route planning.

Masks are ``(H, W)`` bool arrays in image order (row 0 at the top). Lengths arrive in metres and become cells
here, through the grid's resolution only.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import cv2
import numpy as np
import numpy.typing as npt

from ..geometry import FloatArray, GridFrame
from ..maps import OccupancyGrid
from .records import Shelf

Mask = npt.NDArray[np.bool_]


def cells(length_m: float, frame: GridFrame) -> float:
    """Convert a length in metres to a (fractional) number of cells of ``frame``."""
    return length_m / frame.resolution


def disk(diameter_cells: float) -> npt.NDArray[np.uint8]:
    """Make a round structuring element about ``diameter_cells`` across (odd size, at least 1)."""
    k = max(1, round(diameter_cells))
    k += 1 - k % 2
    return np.asarray(cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (k, k)), dtype=np.uint8)


def close_gaps(mask: Mask, gap_cells: float) -> Mask:
    """Close gaps of at least ``gap_cells`` cells in ``mask`` (square closing of odd side ``>= floor(gap) + 1``).

    The side is odd because OpenCV's even kernels are anchored off-centre and shift the closed mask by a cell.
    """
    k = math.floor(gap_cells + 1e-9) + 1
    k += 1 - k % 2
    if k <= 1:
        return mask.copy()
    kernel = np.ones((k, k), np.uint8)
    out = cv2.morphologyEx(
        mask.astype(np.uint8), cv2.MORPH_CLOSE, kernel, borderType=cv2.BORDER_CONSTANT, borderValue=0
    )
    return np.asarray(out > 0) | mask


def open_thick(mask: Mask, diameter_cells: float) -> Mask:
    """Keep the parts of ``mask`` a disk of ``diameter_cells`` fits into (morphological opening).

    Notes
    -----
    The opening removes every structure thinner than the disk (a wall, an outline, a neck between two blobs)
    and keeps thicker ones with their corners rounded by the disk's radius; the minimum-area rectangle of an
    opened rectangle is the rectangle itself, because opening keeps the extreme points of each side.
    """
    out = cv2.morphologyEx(
        mask.astype(np.uint8), cv2.MORPH_OPEN, disk(diameter_cells), borderType=cv2.BORDER_CONSTANT, borderValue=0
    )
    return np.asarray(out > 0) & mask


def border_connected(mask: Mask) -> Mask:
    """Cells of ``mask`` connected (4-neighbourhood) to the image border through ``mask``."""
    n, found = cv2.connectedComponents(mask.astype(np.uint8), connectivity=4)
    labels = np.asarray(found, dtype=np.int32)
    edge = np.concatenate([labels[0], labels[-1], labels[:, 0], labels[:, -1]])
    hit = np.zeros(n, dtype=bool)
    hit[np.unique(edge)] = True
    hit[0] = False
    connected: Mask = hit[labels] & mask
    return connected


def fill_enclosed(
    occupied: Mask, unknown: Mask, free: Mask, gap_cells: float, speck_max_cells: float
) -> tuple[Mask, Mask]:
    """Everything that is not store floor: occupied cells plus what they enclose.

    Parameters
    ----------
    occupied, unknown, free
        ``(H, W)`` masks of the map (``occupied`` after gap closing and dash joining).
    gap_cells
        Free channels up to this wide between non-free cells are closed first (SLAM rays leaking into a shelf).
    speck_max_cells
        Free pockets smaller than this that do not reach the image border are filled too.

    Returns
    -------
    filled
        ``occupied`` plus enclosed unknown cells (a SLAM shelf's inside) and enclosed free specks.
    exterior
        The unknown cells connected to the image border (outside the mapped building).
    """
    exterior = border_connected(unknown & ~occupied)
    blocked = (close_gaps(occupied | unknown, gap_cells) | occupied) & ~exterior
    pocket = free & ~blocked
    _, found, found_stats, _ = cv2.connectedComponentsWithStats(pocket.astype(np.uint8), connectivity=4)
    labels, stats = np.asarray(found, dtype=np.int32), np.asarray(found_stats)
    small = stats[:, cv2.CC_STAT_AREA] < speck_max_cells
    small[0] = False
    edge = np.unique(np.concatenate([labels[0], labels[-1], labels[:, 0], labels[:, -1]]))
    small[edge] = False
    return blocked | np.asarray(small[labels]), exterior


def rasterize_polygons(polygons: Iterable[FloatArray], frame: GridFrame) -> Mask:
    """``(H, W)`` mask of the cells whose centres lie inside any of the map-frame ``(N, 2)`` polygons."""
    img = np.zeros((frame.height, frame.width), np.uint8)
    shift = 4
    for poly in polygons:
        rc = frame.world_to_cell(np.asarray(poly, dtype=np.float64))
        pts = np.rint(rc[:, ::-1] * (1 << shift)).astype(np.int32)
        cv2.fillPoly(img, [pts], 1, lineType=cv2.LINE_8, shift=shift)
    return np.asarray(img > 0)


def inflated_free_mask(grid: OccupancyGrid, robot_radius_m: float, shelves: Iterable[Shelf] = ()) -> Mask:
    """Cells where the robot's centre may be: free, and farther than ``robot_radius_m`` from anything else.

    Parameters
    ----------
    grid
        The map; its occupied and unknown cells and everything off the map are obstacles.
    robot_radius_m
        The robot's radius in metres (0: every free cell).
    shelves
        Extracted shelves whose polygons are obstacles too (they cover the gaps between rack legs).

    Returns
    -------
    numpy.ndarray
        ``(H, W)`` bool, True where the robot can stand.

    Notes
    -----
    A cell is drivable when the Euclidean distance from its centre to the centre of every blocked cell exceeds
    the radius (exact distance transform on the mask padded with a blocked border).
    """
    blocked = ~grid.free | rasterize_polygons((s.polygon for s in shelves), grid.frame)
    padded = np.pad((~blocked).astype(np.uint8), 1, constant_values=0)
    dist = cv2.distanceTransform(padded, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)[1:-1, 1:-1]
    return np.asarray(dist * grid.resolution > robot_radius_m) & ~blocked
