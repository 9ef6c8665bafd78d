"""Does a verified template explain the box's colours? A photometric check after the homography.

Variants of one brand share the print layout: a product outside the catalog (the vanilla yoghurt beside the
catalog's strawberry one) matches the catalog variant's logo and layout with many homography inliers. What
differs is colour over large areas. Each template keeps a coarse grid of mean chromaticity (intensity-free, so
lighting gain cancels); the grid's cell centres are mapped into the image by the fitted homography and the
image's chromaticity there is compared.
"""

from __future__ import annotations

import cv2
import numpy as np
from numpy.typing import NDArray

COLOUR_GRID = (12, 6)
"""Rows x columns of the template colour grid."""

WORST_SHARE = 5
"""The residual is the mean over the worst 1 / WORST_SHARE of the cells: a flavour picture is a small part."""


def chromaticity(image: NDArray[np.uint8]) -> NDArray[np.float32]:
    """``(H, W, 2)`` float32 ``(r, g) / (r + g + b)`` of a BGR image (grey: 1/3 everywhere)."""
    if image.ndim == 2:
        return np.full((*image.shape, 2), 1.0 / 3.0, np.float32)
    f = image[:, :, :3].astype(np.float32) + 1.0
    total = f.sum(axis=2, keepdims=True)
    return np.concatenate([f[:, :, 2:3] / total, f[:, :, 1:2] / total], axis=2).astype(np.float32)


def colour_grid(crop: NDArray[np.uint8], mask: NDArray[np.bool_]) -> NDArray[np.float32]:
    """``(R, C, 4)``: mean BGR of the product pixels per cell and their share of the cell."""
    rows, cols = COLOUR_GRID
    h, w = crop.shape[:2]
    chrom = _bgr(crop)
    out = np.zeros((rows, cols, 4), np.float32)
    for r in range(rows):
        for c in range(cols):
            y0, y1 = r * h // rows, max(r * h // rows + 1, (r + 1) * h // rows)
            x0, x1 = c * w // cols, max(c * w // cols + 1, (c + 1) * w // cols)
            m = mask[y0:y1, x0:x1]
            if m.any():
                out[r, c, :3] = chrom[y0:y1, x0:x1][m].mean(axis=0)
                out[r, c, 3] = m.mean()
    return out


def colour_residual(
    integral: NDArray[np.float64], grid: NDArray[np.float32], size: tuple[float, float], hom: NDArray[np.float64]
) -> float:
    """Mean chromaticity distance between the template's cells and the image where ``hom`` maps them.

    Parameters
    ----------
    integral
        ``(H + 1, W + 1, 3)`` integral image of the image's BGR channels (:func:`chroma_integral`).
    grid
        The template's :func:`colour_grid`.
    size
        Template ``(w, h)`` in the coordinates ``hom`` maps from.
    hom
        3 x 3 homography from template to image pixels.

    Notes
    -----
    Cell (r, c) of the template has centre ((c + 1/2) w / C, (r + 1/2) h / R); the image's mean chromaticity is
    taken over the box of the mapped cell (centre H(p), sides the mapped cell's extent), divided per channel by
    the median image / template ratio over the cells (white balance and exposure at the product cancel), and
    compared as chromaticity (r, g) / (r + g + b). Cells with less than
    90 % product pixels or mapped outside the image are skipped; the residual is the mean L2 distance over the
    worst fifth of the others (0: same colours; saturated yellow to red is ~0.2): variants of a brand differ in
    a flavour picture or band, a small part of the package. ``inf`` when under a quarter can be compared.
    """
    rows, cols = COLOUR_GRID
    w, h = size
    cs, rs = np.meshgrid((np.arange(cols) + 0.5) * w / cols, (np.arange(rows) + 0.5) * h / rows)
    pts = np.stack([cs.ravel(), rs.ravel()], axis=1).astype(np.float32)
    corner = pts + np.array([w / cols / 2, h / rows / 2], np.float32)
    q = cv2.perspectiveTransform(pts[None], hom)[0]
    qc = cv2.perspectiveTransform(corner[None], hom)[0]
    half = np.maximum(np.abs(qc - q), 0.5)
    ih, iw = integral.shape[0] - 1, integral.shape[1] - 1
    x0 = np.floor(q[:, 0] - half[:, 0]).astype(int)
    x1 = np.ceil(q[:, 0] + half[:, 0]).astype(int)
    y0 = np.floor(q[:, 1] - half[:, 1]).astype(int)
    y1 = np.ceil(q[:, 1] + half[:, 1]).astype(int)
    valid = (grid[:, :, 3].ravel() >= 0.9) & (x0 >= 0) & (y0 >= 0) & (x1 <= iw) & (y1 <= ih) & (x1 > x0) & (y1 > y0)
    if valid.sum() < 0.25 * rows * cols:
        return float("inf")
    x0, x1, y0, y1 = x0[valid], x1[valid], y0[valid], y1[valid]
    sums = integral[y1, x1] - integral[y0, x1] - integral[y1, x0] + integral[y0, x0]
    mean = sums / ((x1 - x0) * (y1 - y0))[:, None] + 1.0
    ref = grid[:, :, :3].reshape(-1, 3)[valid] + 1.0
    mean = mean / np.median(mean / ref, axis=0)  # the photo's white balance and exposure at the product
    dist = np.sort(np.linalg.norm(_chroma(mean) - _chroma(ref), axis=1))
    return float(dist[-max(1, len(dist) // WORST_SHARE) :].mean())


def chroma_integral(image: NDArray[np.uint8]) -> NDArray[np.float64]:
    """``(H + 1, W + 1, 3)`` float64 integral image of the BGR channels."""
    return np.asarray(cv2.integral(_bgr(image).astype(np.float64)), np.float64)


def _bgr(image: NDArray[np.uint8]) -> NDArray[np.float32]:
    return np.asarray(np.repeat(image[:, :, None], 3, axis=2) if image.ndim == 2 else image[:, :, :3], np.float32)


def _chroma(bgr: NDArray[np.float64]) -> NDArray[np.float64]:
    """``(N, 2)`` chromaticity ``(r, g) / (r + g + b)`` of ``(N, 3)`` BGR rows."""
    total = bgr.sum(axis=1, keepdims=True)
    return np.asarray(np.concatenate([bgr[:, 2:3], bgr[:, 1:2]], axis=1) / total, np.float64)
