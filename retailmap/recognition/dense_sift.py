"""Dense SIFT: OpenCV's SIFT descriptor computed on a regular keypoint mesh instead of at detected keypoints.

Patches without texture (the white margins of web template images, a blank shelf back) give near-constant
descriptors that match everything; they are masked out by a local contrast test before description.
"""

from __future__ import annotations

from functools import lru_cache

import cv2
import numpy as np
from numpy.typing import NDArray

# OpenCV's SIFT descriptor spans 4 bins of 3 * (keypoint size / 2) pixels each, i.e. 6 x size pixels.
_WINDOW_PER_SIZE = 6.0

_SIFT: list[cv2.SIFT] = []


def _sift() -> cv2.SIFT:
    if not _SIFT:  # one detector object per process: creating it costs more than describing a small image
        _SIFT.append(cv2.SIFT.create())
    return _SIFT[0]


def to_gray(image: NDArray[np.uint8]) -> NDArray[np.uint8]:
    """Return an 8-bit grey image from a grey or BGR(A) one."""
    if image.ndim == 2:
        return image
    code = cv2.COLOR_BGRA2GRAY if image.shape[2] == 4 else cv2.COLOR_BGR2GRAY
    return np.asarray(cv2.cvtColor(image, code), np.uint8)


def grid_positions(shape: tuple[int, ...], step: int, border: float) -> NDArray[np.float32]:
    """Mesh of keypoint centres, centred in the image.

    Parameters
    ----------
    shape
        Image shape ``(rows, cols, ...)``.
    step
        Mesh step in pixels.
    border
        Keep centres at least this far from every image edge.

    Returns
    -------
    (N, 2) float32
        ``(x, y)`` pixel centres, row-major (y slowest).
    """
    rows, cols = shape[:2]

    def axis(n: int) -> NDArray[np.float64]:
        lo, hi = border, n - 1 - border
        if hi < lo:
            return np.zeros(0, np.float64)
        count = int(np.floor((hi - lo) / step)) + 1
        start = lo + ((hi - lo) - (count - 1) * step) / 2.0  # centre the mesh
        return np.asarray(start + step * np.arange(count), np.float64)

    xs, ys = axis(cols), axis(rows)
    gx, gy = np.meshgrid(xs, ys)
    return np.stack([gx.ravel(), gy.ravel()], axis=1).astype(np.float32)


@lru_cache(maxsize=64)
def _mesh(rows: int, cols: int, step: int, patch_px: float) -> tuple[NDArray[np.float32], tuple[cv2.KeyPoint, ...]]:
    """The mesh of an image size and its OpenCV keypoints, made once per size (frames of a run share one).

    Making ~8,000 ``cv2.KeyPoint`` objects in a Python loop costs about 5 ms a frame, a tenth of describing them.
    """
    positions = grid_positions((rows, cols), step, border=patch_px / 2.0)
    positions.setflags(write=False)
    size = patch_px / _WINDOW_PER_SIZE
    return positions, tuple(cv2.KeyPoint(float(x), float(y), size, 0.0) for x, y in positions)


def contrast_mask(
    gray: NDArray[np.uint8], positions: NDArray[np.float32], window: float, min_std: float
) -> NDArray[np.bool_]:
    """Return which positions have a local grey-level standard deviation of at least ``min_std``.

    The standard deviation is over a ``window`` x ``window`` box around each position (box filters of the image
    and its square, so the cost does not depend on the number of positions).
    """
    if len(positions) == 0:
        return np.zeros(0, bool)
    k = max(3, round(window) | 1)
    g = gray.astype(np.float32)
    mean = cv2.boxFilter(g, cv2.CV_32F, (k, k), borderType=cv2.BORDER_REFLECT)
    sq = cv2.boxFilter(g * g, cv2.CV_32F, (k, k), borderType=cv2.BORDER_REFLECT)
    var = np.maximum(sq - mean * mean, 0.0)
    c = np.clip(np.rint(positions[:, 0]).astype(int), 0, gray.shape[1] - 1)
    r = np.clip(np.rint(positions[:, 1]).astype(int), 0, gray.shape[0] - 1)
    return np.asarray(var[r, c] >= min_std * min_std)


def dense_sift(
    gray: NDArray[np.uint8],
    step: int,
    patch_px: float,
    min_contrast: float = 0.0,
    positions: NDArray[np.float32] | None = None,
    root: bool = False,
) -> tuple[NDArray[np.float32], NDArray[np.float32]]:
    """Compute upright SIFT descriptors on a regular mesh.

    Parameters
    ----------
    gray
        ``(H, W)`` uint8 image.
    step
        Mesh step in pixels (ignored when ``positions`` is given).
    patch_px
        Width of the descriptor window in pixels.
    min_contrast
        Drop positions whose patch has a grey-level standard deviation below this (0 keeps all).
    positions
        ``(N, 2)`` float32 ``(x, y)`` centres to use instead of the mesh.
    root
        Return RootSIFT (square root of the L1-normalized descriptor; still unit L2 norm).

    Returns
    -------
    positions : (M, 2) float32
        ``(x, y)`` centres that were kept.
    descriptors : (M, 128) float32
        Unit-L2-norm SIFT descriptors, one row per kept position.

    Notes
    -----
    Orientation is fixed at 0: products on a shelf stand upright, and dense matching relies on the mesh
    rather than on per-keypoint normalization. Descriptors that come out all zero are dropped.
    """
    size = patch_px / _WINDOW_PER_SIZE
    if positions is None:
        positions, mesh_kps = _mesh(gray.shape[0], gray.shape[1], step, float(patch_px))
        keep = contrast_mask(gray, positions, patch_px, min_contrast) if min_contrast > 0 else None
        kps = list(mesh_kps) if keep is None else [mesh_kps[i] for i in np.flatnonzero(keep)]
    else:
        if min_contrast > 0:
            positions = positions[contrast_mask(gray, positions, patch_px, min_contrast)]
        kps = [cv2.KeyPoint(float(x), float(y), size, 0.0) for x, y in positions]
    if not kps:
        return np.zeros((0, 2), np.float32), np.zeros((0, 128), np.float32)
    kps_out, desc = _sift().compute(gray, kps)
    if desc is None or len(kps_out) == 0:
        return np.zeros((0, 2), np.float32), np.zeros((0, 128), np.float32)
    pos = np.asarray(cv2.KeyPoint.convert(kps_out), np.float32).reshape(-1, 2)
    desc = desc.astype(np.float32)
    if root:
        # RootSIFT (Arandjelovic & Zisserman 2012): L2 of sqrt(L1-normalized) = Hellinger kernel on histograms.
        l1 = desc.sum(axis=1)
        keep = l1 > 0
        return pos[keep], np.sqrt(desc[keep] / l1[keep, None])
    norm = np.linalg.norm(desc, axis=1)
    keep = norm > 0
    return pos[keep], desc[keep] / norm[keep, None]


def colour_features(
    image: NDArray[np.uint8], positions: NDArray[np.float32], patch_px: float, weight: float
) -> NDArray[np.float32]:
    """Mean chroma of the four quadrants of each patch, the colour complement of grey SIFT.

    Parameters
    ----------
    image
        ``(H, W, 3)`` BGR uint8 image (a grey image gives zeros).
    positions
        ``(N, 2)`` float32 ``(x, y)`` patch centres.
    patch_px
        Patch width in pixels (the quadrants are ``patch_px / 2`` wide).
    weight
        Scale of the features relative to the unit-norm SIFT part.

    Returns
    -------
    (N, 8) float32
        ``weight`` x (a*, b*) / 128 of CIE Lab for the top-left, top-right, bottom-left, bottom-right quadrant.

    Notes
    -----
    Appended to SIFT, the squared distance becomes ||s - s'||^2 + weight^2 ||c - c'||^2: packages of one brand
    that share the print layout but differ in colour (milk fat levels, juice flavours) are told apart.
    """
    if image.ndim == 2 or len(positions) == 0:
        return np.zeros((len(positions), 8), np.float32)
    lab = cv2.cvtColor(image[:, :, :3], cv2.COLOR_BGR2Lab).astype(np.float32)
    ab = (lab[:, :, 1:] - 128.0) / 128.0
    q = max(1, round(patch_px / 2))
    mean = np.asarray(cv2.boxFilter(ab, cv2.CV_32F, (q, q), borderType=cv2.BORDER_REFLECT), dtype=np.float32)
    h, w = image.shape[:2]
    out = []
    for dy in (-0.25, 0.25):
        for dx in (-0.25, 0.25):
            c = np.clip(np.rint(positions[:, 0] + dx * patch_px).astype(int), 0, w - 1)
            r = np.clip(np.rint(positions[:, 1] + dy * patch_px).astype(int), 0, h - 1)
            out.append(mean[r, c])
    features: NDArray[np.float32] = (weight * np.concatenate(out, axis=1)).astype(np.float32)
    return features


def describe(
    image: NDArray[np.uint8],
    step: int,
    patch_px: float,
    min_contrast: float,
    colour_weight: float,
    positions: NDArray[np.float32] | None = None,
    root: bool = False,
) -> tuple[NDArray[np.float32], NDArray[np.float32]]:
    """Dense SIFT (:func:`dense_sift`) with the :func:`colour_features` appended when ``colour_weight`` > 0.

    Returns
    -------
    positions : (M, 2) float32
    descriptors : (M, 128) or (M, 136) float32
    """
    pos, desc = dense_sift(to_gray(image), step, patch_px, min_contrast, positions, root)
    if colour_weight <= 0:
        return pos, desc
    return pos, np.concatenate([desc, colour_features(image, pos, patch_px, colour_weight)], axis=1)
