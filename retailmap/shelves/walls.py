"""The store's wall thickness, estimated from the map, and the store floor that shelf faces must look onto."""

from __future__ import annotations

import cv2
import numpy as np

from .masks import Mask


def wall_thickness(wall: Mask, resolution: float, cap_m: float) -> float:
    """Estimate the thickness of the store's walls in metres.

    Parameters
    ----------
    wall
        ``(H, W)`` the wall components (walls with any shelving and gondolas joined to them).
    resolution
        Cell size in metres.
    cap_m
        Walls are at most this thick: thicker crests (wall shelving, joined gondolas) are left out.

    Returns
    -------
    float
        The median crest thickness of the wall, ``cap_m`` when the map has no wall thinner than that, 0 when
        it has no wall at all.

    Notes
    -----
    The exact Euclidean distance ``d`` from each wall cell to the nearest non-wall cell peaks on the wall's
    crest line; a band ``k`` cells thick has ``d = (k + 1) / 2`` on its crest if ``k`` is odd, ``k / 2`` if
    even, so ``k ~ 2 d - 1/2`` cells (half a cell either way). Crest
    cells are the wall cells whose ``d`` is the maximum of their 3 x 3 neighbourhood (corner spurs of the
    medial axis are not: their ``d`` grows toward the crest). The median over crest cells thinner than
    ``cap_m`` weights each wall stretch by its length, so the thin wall dominates however much of it carries
    shelving, as long as some stretch is bare.
    """
    if not wall.any():
        return 0.0
    padded = np.pad(wall.astype(np.uint8), 1, constant_values=0)
    dist = cv2.distanceTransform(padded, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)[1:-1, 1:-1]
    crest = wall & (dist >= cv2.dilate(dist, np.ones((3, 3), np.uint8)) - 1e-6)
    thick = (2.0 * dist[crest] - 0.5) * resolution
    thin = thick[thick <= cap_m]
    if len(thin) == 0:
        return cap_m
    return float(max(resolution, np.median(thin)))


def store_floor(free: Mask, wall: Mask) -> Mask:
    """The free cells inside the store: free space within the convex hull of the outer wall.

    A rasterized planimetry may be free (white) outside its walls too, and a door joins that to the inside;
    it is not floor the robot films from, and a shelf face looking onto it (the back of wall shelving) is not
    filmed. Without a wall (a plan of the sales floor only) every free cell is floor.
    """
    if not wall.any():
        return free
    ys, xs = np.nonzero(wall)
    hull = cv2.convexHull(np.stack([xs, ys], axis=1).astype(np.int32))
    inside = np.zeros(wall.shape, np.uint8)
    cv2.fillConvexPoly(inside, hull, 1)
    return free & (inside > 0)
