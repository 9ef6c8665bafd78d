"""Template views: a product's template image cropped to the product and warped to the scale it shows in a frame.

Web template images show the product on a wide white margin. The margin is found by a white-level test, the
template is cropped to the product's bounding box (which becomes the product's box in the frame), and only
mesh points on the product are described.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from .dense_sift import describe, grid_positions
from .params import RecognitionParams


@dataclass(frozen=True, slots=True)
class TemplateView:
    """Descriptors of one template at one scale and rotation.

    Attributes
    ----------
    descriptors
        ``(N, D)`` float32 descriptors (:func:`~.dense_sift.describe`).
    offsets
        ``(N, 2)`` float32 vectors ``(dx, dy)`` in frame pixels from each descriptor's position to the product
        centre.
    box_px
        ``(w, h)`` of the product box in frame pixels at this scale.
    scale_index
        Index into ``params.scales``.
    """

    descriptors: NDArray[np.float32]
    offsets: NDArray[np.float32]
    box_px: tuple[float, float]
    scale_index: int


def product_mask(image: NDArray[np.uint8], white_level: int) -> NDArray[np.bool_]:
    """Return the ``(H, W)`` mask of pixels that are not the white background (any channel below ``white_level``).

    Small specks are removed and holes filled by a morphological open/close, so a white label printed on the
    product stays part of it when it is enclosed.
    """
    img = image if image.ndim == 3 else image[:, :, None]
    fg = (img[:, :, :3].min(axis=2) < white_level).astype(np.uint8)
    kernel = np.ones((3, 3), np.uint8)
    fg = cv2.morphologyEx(fg, cv2.MORPH_OPEN, kernel)
    # Fill enclosed white regions: flood the background from the border, the rest is product.
    h, w = fg.shape
    pad = np.zeros((h + 2, w + 2), np.uint8)
    pad[1:-1, 1:-1] = fg
    flood = pad.copy()
    cv2.floodFill(flood, np.zeros((h + 4, w + 4), np.uint8), (0, 0), 2)
    return np.asarray(flood[1:-1, 1:-1] != 2)


def crop_to_product(image: NDArray[np.uint8], white_level: int) -> tuple[NDArray[np.uint8], NDArray[np.bool_]]:
    """Crop ``image`` to the bounding box of :func:`product_mask`; returns the crop and its mask.

    An image without white background (a photo) is returned whole with an all-true mask.
    """
    mask = product_mask(image, white_level)
    if mask.sum() < 0.05 * mask.size:
        return image, np.ones(image.shape[:2], bool)
    rows = np.flatnonzero(mask.any(axis=1))
    cols = np.flatnonzero(mask.any(axis=0))
    r0, r1, c0, c1 = rows[0], rows[-1] + 1, cols[0], cols[-1] + 1
    return image[r0:r1, c0:c1], mask[r0:r1, c0:c1]


def template_views(
    image: NDArray[np.uint8], nominal_scale: float | None, size_m: tuple[float, float], params: RecognitionParams
) -> Iterator[TemplateView]:
    """Yield the descriptors of one template at every scale and rotation of ``params``.

    Parameters
    ----------
    image
        BGR (or grey) template image.
    nominal_scale
        Pixels per metre of the camera at the shelf; ``None`` (unknown) resizes the product crop to
        ``params.template_height_px`` pixels high, so templates of any resolution share one nominal scale.
    size_m
        Product front face ``(width, height)`` in metres.
    params
        Recognition parameters (scales, rotations, mesh, patch, contrast).

    Notes
    -----
    With ``nominal_scale`` = p px/m the crop is resized by f = sqrt((w_m p / w_crop)(h_m p / h_crop)), the
    geometric mean of the two axis factors, so a template whose aspect differs slightly from the catalog size
    is not distorted. Each view then applies the factor s f for every s in ``params.scales`` and rotates by
    each angle in ``params.rotations_deg`` about the product centre; offsets are measured after the warp.
    """
    crop, mask = crop_to_product(image, params.white_level)
    h, w = crop.shape[:2]
    base = params.template_height_px / h
    if nominal_scale is not None:
        base = float(np.sqrt((size_m[0] * nominal_scale / w) * (size_m[1] * nominal_scale / h)))
    border = params.patch_px / 2.0
    for si, s in enumerate(params.scales):
        f = base * s
        for angle, aspect in ((r, a) for r in params.rotations_deg for a in params.aspects):
            # Canvas large enough for the rotated, scaled crop plus half a patch of white around it.
            rad = np.deg2rad(angle)
            cw = abs(w * aspect * np.cos(rad)) + abs(h * np.sin(rad))
            ch = abs(w * aspect * np.sin(rad)) + abs(h * np.cos(rad))
            out_w = int(np.ceil(cw * f + 2 * border)) + 1
            out_h = int(np.ceil(ch * f + 2 * border)) + 1
            m = np.asarray(cv2.getRotationMatrix2D((w / 2.0, h / 2.0), angle, f), np.float64)
            m[:, 0] *= aspect  # horizontal foreshortening before the rotation
            m[:, 2] = np.array([out_w / 2.0, out_h / 2.0]) - m[:, :2] @ np.array([w / 2.0, h / 2.0])
            interp = cv2.INTER_AREA if f < 1 else cv2.INTER_LINEAR
            g = np.asarray(cv2.warpAffine(crop, m, (out_w, out_h), flags=interp, borderValue=(255, 255, 255)), np.uint8)
            mk = cv2.warpAffine(mask.astype(np.uint8), m, (out_w, out_h), flags=cv2.INTER_NEAREST, borderValue=0)
            pos = grid_positions(g.shape, params.grid_step_px, border)
            on = mk[np.rint(pos[:, 1]).astype(int), np.rint(pos[:, 0]).astype(int)] > 0
            pos, desc = describe(
                g,
                params.grid_step_px,
                params.patch_px,
                params.min_contrast,
                params.colour_weight,
                pos[on],
                params.root_sift,
            )
            centre = np.array([out_w / 2.0, out_h / 2.0], np.float32)
            yield TemplateView(desc, (centre - pos).astype(np.float32), (w * f * aspect, h * f), si)
