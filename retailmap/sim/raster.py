"""Rasterizing textured planar rectangles into a pinhole image with a z-buffer.

A :class:`Surface` is a rectangle in the map (shelf faces, floor and ceiling tiles, walls, the box) carrying a
texture pyramid; an :class:`Overlay` is a translucent pane (glass) that adds a reflection over what lies behind it.
:func:`draw_surface` and :func:`draw_overlay` paint one of them into a :class:`View`'s canvas.

Notes
-----
**Homography.** Texel centre ``(s, t)`` of a ``w x h`` level lies at ``P = TL + (s + 1/2) e_x / w +
(t + 1/2) e_y / h`` with ``e_x = TR - TL``, ``e_y = BL - TL``. In optical coordinates ``X_c = R^T (P - C)`` this
is ``X_c = A (s, t, 1)^T`` with columns ``R^T e_x / w``, ``R^T e_y / h`` and ``R^T (TL - C) + ...``, so the image
point is ``K A (s, t, 1)^T``: a homography that :func:`cv2.warpPerspective` applies exactly, for every point of the
plane in front of the camera.

**Clipping.** A homography also maps plane points *behind* the camera (to mirrored places), so the rectangle is
first clipped in 3-D (Sutherland-Hodgman) against the near plane and the four side planes of the view frustum;
only pixels inside the projection of the clipped (convex) polygon are written.

**Depth.** On the plane ``n . X_c = d`` the inverse depth is affine in the pixel:
``1 / z = (n_x (u - c_x) / f_x + n_y (v - c_y) / f_y + n_z) / d``. The z-buffer keeps inverse depth, so a
pixel is written where it is larger (nearer) than what is there.

**Level of detail.** Level ``k`` of the pyramid has ``ppm / 2^k`` texels per metre; at depth ``z`` a metre covers
``f / z`` pixels, so the level with about one texel per pixel is ``floor(log2(ppm z / f))`` at the polygon's mean
depth (this limits aliasing of far, minified faces).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np
import numpy.typing as npt

from ..geometry import FloatArray

Image = npt.NDArray[np.uint8]
#: Sub-pixel bits used when filling the clipped polygon.
FILL_SHIFT = 4


@dataclass(frozen=True, slots=True, eq=False)
class Surface:
    """A textured rectangle: ``corners`` ``(4, 3)`` map metres TL, TR, BR, BL of its upright texture.

    ``levels`` is the texture pyramid (level ``k`` halves level ``k - 1``), ``(h, w, 3)`` BGR or ``(h, w, 4)``
    BGRA ``uint8``. The rectangle is seen from the side where ``TR - TL`` points right and ``BL - TL`` down.
    """

    corners: FloatArray
    levels: tuple[Image, ...]

    @property
    def px_per_m(self) -> float:
        """Texels per metre of level 0 along the texture's x axis."""
        return float(self.levels[0].shape[1]) / max(float(np.linalg.norm(self.corners[1] - self.corners[0])), 1e-12)


@dataclass(frozen=True, slots=True, eq=False)
class Overlay:
    """A translucent pane: ``window`` ``(4, 3)`` corners (mask, depth, facing) over a BGRA ``surface``.

    The surface's plane may differ from the window's: a reflection drawn on a virtual plane behind the glass
    moves with the viewer as a mirrored scene does. Its alpha channel is the reflectance.
    """

    window: FloatArray
    surface: Surface


@dataclass(frozen=True, slots=True, eq=False)
class View:
    """A camera pose and canvas: optical ``rot`` ``(3, 3)`` (columns x, y, z in the map), ``centre`` ``(3,)``.

    ``K`` is the canvas camera matrix, ``width x height`` its size, ``near`` the near plane (metres).
    """

    rot: FloatArray
    centre: FloatArray
    K: FloatArray
    width: int
    height: int
    near: float

    def planes(self) -> FloatArray:
        """``(5, 4)`` frustum half-spaces ``(a, b, c, e)``: ``X_c`` is inside where ``a x + b y + c z + e >= 0``."""
        fx, fy, cx, cy = self.K[0, 0], self.K[1, 1], self.K[0, 2], self.K[1, 2]
        return np.array(
            [
                [0.0, 0.0, 1.0, -self.near],
                [fx, 0.0, cx + 0.5, 0.0],  # u >= -0.5
                [-fx, 0.0, self.width - 0.5 - cx, 0.0],  # u <= width - 0.5
                [0.0, fy, cy + 0.5, 0.0],
                [0.0, -fy, self.height - 0.5 - cy, 0.0],
            ]
        )


def pyramid(image: Image, levels: int) -> tuple[Image, ...]:
    """``image`` and up to ``levels - 1`` successive :func:`cv2.pyrDown` halvings (stopping at 8 pixels)."""
    out = [image]
    while len(out) < levels and min(out[-1].shape[:2]) >= 16:
        out.append(np.asarray(cv2.pyrDown(out[-1]), dtype=np.uint8))
    return tuple(out)


def clip_polygon(points: FloatArray, planes: FloatArray) -> FloatArray:
    """Clip a convex polygon ``(N, 3)`` against half-spaces ``(P, 4)`` (Sutherland-Hodgman); ``(M, 3)``, maybe empty."""
    poly = points
    for p in planes:
        if len(poly) == 0:
            break
        dist = poly @ p[:3] + p[3]
        out: list[FloatArray] = []
        for i in range(len(poly)):
            j = (i + 1) % len(poly)
            if dist[i] >= 0:
                out.append(poly[i])
            if (dist[i] >= 0) != (dist[j] >= 0):
                t = dist[i] / (dist[i] - dist[j])
                out.append(poly[i] + t * (poly[j] - poly[i]))
        poly = np.array(out).reshape(-1, 3)
    return poly


def potentially_visible(view: View, corners: FloatArray) -> npt.NDArray[np.bool_]:
    """Cheap culling of many rectangles ``(M, 4, 3)`` at once: ``(M,)`` false where one surely is not in view.

    A rectangle is out if it is seen from behind or all its corners lie outside one frustum plane.
    """
    cam = (corners - view.centre) @ view.rot
    normal = np.cross(cam[:, 1] - cam[:, 0], cam[:, 3] - cam[:, 0])
    front = np.einsum("ij,ij->i", normal, cam[:, 0]) > 0
    planes = view.planes()
    dist = cam @ planes[:, :3].T + planes[:, 3]  # (M, 4 corners, 5 planes)
    outside = np.any(np.all(dist < 0, axis=1), axis=1)
    return np.asarray(front & ~outside)


class Footprint:
    """Where a plane rectangle lands in a view: bbox ``[x0, x1) x [y0, y1)``, fill mask, inverse depth.

    ``ok`` is false when nothing of it is in the view (outside the frustum, or seen from behind). ``depth`` is
    the mean depth of the clipped polygon's vertices, ``inv_max`` its largest inverse depth (inverse depth is
    affine over the polygon, so that is at a vertex). :meth:`hidden` is a cheap exact-or-conservative test;
    ``mask`` and ``inv_depth`` (both over the bbox) are computed when first used.
    """

    def __init__(self, view: View, corners: FloatArray) -> None:
        self.ok = False
        cam = (corners - view.centre) @ view.rot
        ex, ey = cam[1] - cam[0], cam[3] - cam[0]
        normal = np.array([ex[1] * ey[2] - ex[2] * ey[1], ex[2] * ey[0] - ex[0] * ey[2], ex[0] * ey[1] - ex[1] * ey[0]])
        d = float(normal @ cam[0])  # normal = e_x x e_y points away from a viewer who sees the front
        if d <= 0:  # seen from behind
            return
        planes = view.planes()
        dist = cam @ planes[:, :3].T + planes[:, 3]
        cut = ~(dist >= 0).all(axis=0)
        poly = clip_polygon(cam, planes[cut]) if cut.any() else cam
        if len(poly) < 3:
            return
        px = poly[:, :2] / poly[:, 2:3] * (view.K[0, 0], view.K[1, 1]) + view.K[:2, 2]
        x0, y0 = (max(0, math.floor(v + 0.5)) for v in px.min(axis=0))
        x1 = min(view.width, math.floor(px[:, 0].max() + 0.5) + 1)
        y1 = min(view.height, math.floor(px[:, 1].max() + 0.5) + 1)
        if x1 <= x0 or y1 <= y0:
            return
        self.ok = True
        self.x0, self.y0, self.x1, self.y1 = x0, y0, x1, y1
        self.depth = float(poly[:, 2].mean())
        self.inv_max = float(1.0 / poly[:, 2].min())
        self._px, self._normal, self._d, self._K = px, normal, d, view.K
        self._mask: npt.NDArray[np.bool_] | None = None
        self._inv: npt.NDArray[np.float32] | None = None

    def hidden(self, zbuf: npt.NDArray[np.float32]) -> bool:
        """True when everything in the bbox is already nearer than this polygon's nearest point."""
        return bool(zbuf[self.y0 : self.y1, self.x0 : self.x1].min() >= self.inv_max)

    @property
    def mask(self) -> npt.NDArray[np.bool_]:
        """``(y1 - y0, x1 - x0)`` bool: pixels inside the clipped polygon."""
        if self._mask is None:
            mask = np.zeros((self.y1 - self.y0, self.x1 - self.x0), dtype=np.uint8)
            pts = np.round((self._px - (self.x0, self.y0)) * (1 << FILL_SHIFT)).astype(np.int32)
            cv2.fillConvexPoly(mask, pts, 1, cv2.LINE_8, FILL_SHIFT)
            self._mask = mask.view(bool)
        return self._mask

    @property
    def inv_depth(self) -> npt.NDArray[np.float32]:
        """``(y1 - y0, x1 - x0)`` float32 inverse depth of the plane at each bbox pixel."""
        if self._inv is None:
            n, d, k = self._normal, self._d, self._K
            fx, fy, cx, cy = k[0, 0], k[1, 1], k[0, 2], k[1, 2]
            a, b = n[0] / (fx * d), n[1] / (fy * d)
            c = (n[2] - n[0] * cx / fx - n[1] * cy / fy) / d
            u = np.arange(self.x0, self.x1, dtype=np.float32)
            v = np.arange(self.y0, self.y1, dtype=np.float32)
            self._inv = (np.float32(a) * u)[None, :] + (np.float32(b) * v + np.float32(c))[:, None]
        return self._inv


def lod_level(px_per_m: float, depth_m: float, view: View) -> int:
    """Pyramid level (>= 0) with about one texel per pixel for a texture of ``px_per_m`` at ``depth_m``."""
    f = 0.5 * (view.K[0, 0] + view.K[1, 1])
    return max(0, math.floor(math.log2(max(px_per_m * depth_m / f, 1e-9))))


def _warp(view: View, surface: Surface, fp: Footprint, channels: int) -> Image:
    """The surface's texture warped into the footprint's bbox at the level of detail for its depth."""
    level = min(lod_level(surface.px_per_m, fp.depth, view), len(surface.levels) - 1)
    tex = surface.levels[level]
    h, w = tex.shape[:2]
    tl, tr, _, bl = (surface.corners - view.centre) @ view.rot
    ex, ey = (tr - tl) / w, (bl - tl) / h
    a = np.stack([ex, ey, tl + 0.5 * ex + 0.5 * ey], axis=1)
    shift = np.array([[1.0, 0.0, -fp.x0], [0.0, 1.0, -fp.y0], [0.0, 0.0, 1.0]])
    hom = shift @ view.K @ a
    size = (fp.x1 - fp.x0, fp.y1 - fp.y0)
    out = cv2.warpPerspective(tex, hom, size, flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    return np.asarray(out, dtype=np.uint8).reshape(size[1], size[0], channels)


def draw_surface(
    canvas: Image, zbuf: npt.NDArray[np.float32], surface: Surface, view: View, fp: Footprint | None = None
) -> bool:
    """Paint an opaque ``surface`` into ``canvas`` ``(H, W, 3)`` where it is nearer than ``zbuf`` ``(H, W)``.

    ``fp`` is the surface's footprint if already computed. Returns whether any pixel was written.
    """
    fp = fp if fp is not None else Footprint(view, surface.corners)
    if not fp.ok:
        return False
    sub_z = zbuf[fp.y0 : fp.y1, fp.x0 : fp.x1]
    write = fp.mask & (fp.inv_depth > sub_z)
    if not write.any():
        return False
    warped = _warp(view, surface, fp, 3)
    np.copyto(canvas[fp.y0 : fp.y1, fp.x0 : fp.x1], warped, where=write[..., None])
    np.copyto(sub_z, fp.inv_depth, where=write)
    return True


def draw_overlay(canvas: Image, zbuf: npt.NDArray[np.float32], overlay: Overlay, view: View, strength: float) -> None:
    """Add a translucent ``overlay`` (alpha times ``strength``) where its window is nearest (z-buffer updated)."""
    fp = Footprint(view, overlay.window)
    if not fp.ok:
        return
    sub_z = zbuf[fp.y0 : fp.y1, fp.x0 : fp.x1]
    write = fp.mask & (fp.inv_depth > sub_z)
    if not write.any():
        return
    warped = _warp(view, overlay.surface, fp, 4).astype(np.float32)
    alpha = warped[..., 3:4] * np.float32(strength / 255.0)
    sub_c = canvas[fp.y0 : fp.y1, fp.x0 : fp.x1]
    lit = np.clip(sub_c.astype(np.float32) + alpha * warped[..., :3], 0.0, 255.0).astype(np.uint8)
    np.copyto(sub_c, lit, where=write[..., None])
    np.copyto(sub_z, fp.inv_depth, where=write)
