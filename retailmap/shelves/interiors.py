"""Split SLAM shelves by their interiors: each closed outline encloses its own unknown inside.

Racks standing end to end show as outlines that touch; filled, they would be one blob. Their insides, though,
stay apart (an 8-connected outline separates 4-connected regions), so each inside is a seed, and the outline
cells around it, up to ``outline_max_m`` away, go to the nearest seed.
"""

from __future__ import annotations

import cv2
import numpy as np
import numpy.typing as npt
from scipy import ndimage

from ..geometry import GridFrame
from .masks import Mask, cells
from .params import ShelfParams


def interior_labels(
    filled: Mask, occupied: Mask, frame: GridFrame, params: ShelfParams
) -> tuple[npt.NDArray[np.int32], int]:
    """Label the seeded shelves of a SLAM map.

    Parameters
    ----------
    filled
        ``(H, W)`` obstacles after filling enclosed unknown cells.
    occupied
        ``(H, W)`` occupied cells (the outlines).
    frame, params
        Grid placement; ``interior_min_m2`` and ``outline_max_m``.

    Returns
    -------
    labels
        ``(H, W)`` int32: ``k >= 1`` for the cells of seeded blob ``k`` (its inside and its outline), else 0.
    n
        Number of seeded blobs.

    Notes
    -----
    The insides are the 4-connected components of at least ``interior_min_m2`` of ``filled`` whose border is at
    least half occupied (an outline, not a grey smear beside a dashed rack), without the
    occupied outlines; occupied specks smaller than that count as inside, so that the dots a SLAM map shows
    within a shelf do not break its inside apart. An
    exact Euclidean distance transform to the union of the insides gives every cell its nearest inside; cells of
    ``filled`` within ``outline_max_m`` of it join that blob. Blobs too small to be shelves are not seeds (the
    compartments of a rack between its cross beams): their cells stay with the unseeded obstacles.
    """
    min_cells = params.interior_min_m2 / frame.resolution**2
    _, found, found_stats, _ = cv2.connectedComponentsWithStats(occupied.astype(np.uint8), connectivity=8)
    olab, ostats = np.asarray(found, dtype=np.int32), np.asarray(found_stats)
    speck = ostats[:, cv2.CC_STAT_AREA] < min_cells
    speck[0] = False
    inside = filled & ~(occupied & ~speck[olab])
    n, found, found_stats, _ = cv2.connectedComponentsWithStats(inside.astype(np.uint8), connectivity=4)
    lab, stats = np.asarray(found, dtype=np.int32), np.asarray(found_stats)
    keep = stats[:, cv2.CC_STAT_AREA] >= min_cells
    keep[0] = False
    for j in np.nonzero(keep)[0]:
        keep[j] = _outlined(lab, int(j), stats[j], occupied)
    new_id = np.zeros(n, dtype=np.int32)
    new_id[keep] = np.arange(1, int(keep.sum()) + 1, dtype=np.int32)
    seeds = new_id[lab]
    n_seeds = int(keep.sum())
    if n_seeds == 0:
        return seeds, 0
    dist, idx = ndimage.distance_transform_edt(seeds == 0, return_indices=True)
    nearest = seeds[idx[0], idx[1]]
    out = np.where(filled & (dist <= cells(params.outline_max_m, frame)), nearest, 0).astype(np.int32)
    return _keep_shelf_sized(out, n_seeds, frame, params)


def _outlined(lab: npt.NDArray[np.int32], k: int, stat: npt.NDArray[np.int32], occupied: Mask) -> bool:
    """Whether at least half the cells bordering inside ``k`` are occupied (a SLAM outline, not a grey smear)."""
    x, y, w, h = (int(v) for v in stat[:4])
    y0, x0 = max(0, y - 1), max(0, x - 1)
    sub = lab[y0 : y + h + 1, x0 : x + w + 1] == k
    ring = (cv2.dilate(sub.astype(np.uint8), np.ones((3, 3), np.uint8)) > 0) & ~sub
    occ = occupied[y0 : y + h + 1, x0 : x + w + 1]
    return bool(occ[ring].mean() >= 0.5) if ring.any() else False


def _keep_shelf_sized(
    labels: npt.NDArray[np.int32], n: int, frame: GridFrame, params: ShelfParams
) -> tuple[npt.NDArray[np.int32], int]:
    """Drop seeded blobs too small to be shelves (a rack's compartments between cross beams) and renumber."""
    ys, xs = np.nonzero(labels)
    lab = labels[ys, xs]
    order = np.argsort(lab, kind="stable")
    cuts = np.searchsorted(lab[order], np.arange(1, n + 2))
    new_id = np.zeros(n + 1, dtype=np.int32)
    kept = 0
    for k in range(1, n + 1):
        sel = order[cuts[k - 1] : cuts[k]]
        if len(sel) * frame.resolution**2 < params.min_area_m2:
            continue
        (_, _), (w, h), _ = cv2.minAreaRect(np.stack([xs[sel], ys[sel]], axis=1).astype(np.float32))
        if (max(w, h) + 1.0) * frame.resolution < params.min_length_m:
            continue
        kept += 1
        new_id[k] = kept
    return new_id[labels], kept
