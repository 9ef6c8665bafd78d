"""Texture atlases of shelf faces: everything a camera sees on one side of a unit, drawn once.

A face's atlas is its front as a shopper sees it (image left = ``face_end``, see
:meth:`~retailmap.sim.records.Face.texture_quad`), from the floor to the unit's top: a kick plate, on each shelf
level the dark back panel (pegboard) with the products standing on the shelf, the shelf edge strips with price
labels, metal uprights between sections, a top panel, and glass doors' tint and frames. Reflections on the glass
are view-dependent and drawn per frame (:mod:`retailmap.sim.scene`).

Notes
-----
Column ``c`` of a face of length ``L`` drawn ``W`` texels wide holds along-face position ``L - (c + 1/2) L / W``;
row ``r`` holds height ``top - (r + 1/2) / ppm``. Each atlas has its own generator seeded by
``(texture_seed, face id)``, so an atlas does not depend on which faces were drawn before it.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import cv2
import numpy as np

from ..errors import ConfigError
from .packaging import render_packaging
from .raster import Image
from .records import Face, Store
from .render_params import RenderParams

BACK_PANEL = (52, 50, 48)
PEG_HOLE = (28, 27, 26)
PEG_PITCH_M = 0.0254
KICK_PLATE = (70, 62, 58)
TOP_PANEL = (150, 140, 128)
END_PANEL = (135, 126, 116)
UPRIGHT = (110, 110, 112)
EDGE_STRIP = (206, 208, 210)
EDGE_LIP = (150, 152, 155)
LABEL = (238, 246, 248)
LABEL_INK = (30, 30, 30)
GLASS_TINT = (150, 140, 95)
GLASS_FRAME = (185, 185, 190)
GRAIN_TILE = 257


@dataclass(frozen=True, slots=True)
class _Axes:
    """Texel coordinates of one atlas (see the module notes)."""

    length_m: float
    width: int
    top_m: float
    px_per_m: float

    def x(self, along_m: float) -> float:
        """Texel x of ``along_m`` (texel edges at integers)."""
        return (self.length_m - along_m) * self.width / self.length_m

    def y(self, z_m: float) -> float:
        """Texel y of height ``z_m`` (texel edges at integers)."""
        return (self.top_m - z_m) * self.px_per_m

    def col(self, along_m: float) -> int:
        """Column of the texel edge nearest ``along_m``."""
        return round(self.x(along_m))

    def row(self, z_m: float) -> int:
        """Row of the texel edge nearest height ``z_m``."""
        return round(self.y(z_m))


class AtlasBuilder:
    """Draws face atlases of ``store`` at ``params.px_per_m``; product art is drawn once per product and kept."""

    def __init__(self, store: Store, params: RenderParams) -> None:
        top = store.params.shelf_levels[-1][1]
        if params.unit_top_m < top:
            raise ConfigError(f"unit_top_m {params.unit_top_m} is below the highest shelf level's top {top}")
        self.store = store
        self.params = params
        self.products = {p.id: p for p in store.catalog.catalog.products}
        self._art: dict[str, Image] = {}

    def art(self, product_id: str) -> Image:
        """The product's packaging at the atlas resolution (cached)."""
        img = self._art.get(product_id)
        if img is None:
            p = self.products[product_id]
            img = render_packaging(self.store.catalog.design(product_id), p.width_m, p.height_m, self.params.px_per_m)
            self._art[product_id] = img
        return img

    def size(self, face: Face) -> tuple[int, int]:
        """Atlas ``(height, width)`` in texels."""
        ppm = self.params.px_per_m
        return max(8, round(self.params.unit_top_m * ppm)), max(8, round(face.length_m * ppm))

    def build(self, face: Face) -> Image:
        """Draw the atlas of ``face``: ``(H, W, 3) uint8`` BGR, see the module notes for its coordinates."""
        p, sp = self.params, self.store.params
        rng = np.random.default_rng([p.texture_seed, face.id])
        h, w = self.size(face)
        ax = _Axes(face.length_m, w, p.unit_top_m, p.px_per_m)
        if len(face.sections) == 0:
            img = np.empty((h, w, 3), np.uint8)
            img[:] = END_PANEL
            self._grain(img, rng, 6.0)
            return img
        img = self._back_panel(h, w, rng)
        z_first = sp.shelf_levels[0][0] - sp.shelf_edge_m
        img[ax.row(z_first) :] = KICK_PLATE
        img[: ax.row(sp.shelf_levels[-1][1])] = TOP_PANEL
        self._uprights(img, face, ax)
        for level, (_z0, z1) in enumerate(sp.shelf_levels):
            self._level(img, face, ax, level, z1)
        for z0, _ in sp.shelf_levels:
            self._edge(img, face, ax, z0, rng)
        for pane in self.store.glass:
            if pane.side_id == face.id:
                self._glass(img, ax, pane.start_m, pane.end_m, pane.z_min_m, pane.z_max_m)
        self._lighting(img, face, rng)
        self._grain(img, rng, 2.5)
        return img

    def _lighting(self, img: Image, face: Face, rng: np.random.Generator) -> None:
        """Brighter under the ceiling lights and toward the top (a separable gain, mean about 1)."""
        p = self.params
        h, w = img.shape[:2]
        along = face.length_m - (np.arange(w) + 0.5) * face.length_m / w
        phase = rng.uniform(0, 2 * math.pi)
        gx = 1.0 + p.light_variation * np.cos(2 * math.pi * along / p.light_spacing_m + phase)
        gy = 1.0 + p.light_variation * np.linspace(0.5, -0.5, h)
        gain = (gy[:, None] * gx[None, :]).astype(np.float32)
        img[:] = np.clip(img * gain[..., None], 0, 255).astype(np.uint8)

    def _back_panel(self, h: int, w: int, rng: np.random.Generator) -> Image:
        """Pegboard: one hole per cell of a whole number of texels, tiled from a random phase."""
        pitch = max(4, round(PEG_PITCH_M * self.params.px_per_m))
        cell = np.empty((pitch, pitch, 3), np.uint8)
        cell[:] = BACK_PANEL
        half = (pitch - 1) / 2
        cv2.circle(cell, (round(half * 16), round(half * 16)), round(0.12 * pitch * 16), PEG_HOLE, -1, cv2.LINE_AA, 4)
        oy, ox = (int(v) for v in rng.integers(0, pitch, size=2))
        reps = (-(-(h + oy) // pitch), -(-(w + ox) // pitch), 1)
        return np.ascontiguousarray(np.tile(cell, reps)[oy : oy + h, ox : ox + w])

    def _uprights(self, img: Image, face: Face, ax: _Axes) -> None:
        half = 0.5 * self.params.upright_m
        sp = self.store.params
        r0, r1 = ax.row(sp.shelf_levels[-1][1]), ax.row(sp.shelf_levels[0][0])
        for a in np.unique(face.sections.ravel()):
            c0, c1 = sorted((ax.col(float(a) + half), ax.col(float(a) - half)))
            img[r0:r1, max(0, c0) : c1] = UPRIGHT

    def _level(self, img: Image, face: Face, ax: _Axes, level: int, z_top: float) -> None:
        """Products of one level, then the shadow of the shelf above over the level's clear space."""
        for pl in self.store.face_placements(face.id):
            if pl.level != level:
                continue
            self._paste(img, self.art(pl.product_id), ax.x(pl.end_m), ax.x(pl.start_m), ax.y(pl.z_max_m),
                        ax.y(pl.z_min_m))  # fmt: skip
        p = self.params
        n = round(p.shadow_m * p.px_per_m)
        r_top = ax.row(z_top)
        if n > 0:
            ramp = 1.0 - p.shadow_strength * np.linspace(1.0, 0.0, n, dtype=np.float32) ** 2
            band = img[r_top : r_top + n].astype(np.float32) * ramp[:, None, None]
            img[r_top : r_top + n] = band.astype(np.uint8)

    @staticmethod
    def _paste(img: Image, art: Image, x0: float, x1: float, y0: float, y1: float) -> None:
        """Resample ``art`` onto the texel box ``[x0, x1] x [y0, y1]`` (sub-texel exact: the truth's edges)."""
        c0, r0 = max(0, math.floor(x0)), max(0, math.floor(y0))
        c1, r1 = min(img.shape[1], math.ceil(x1)), min(img.shape[0], math.ceil(y1))
        h, w = art.shape[:2]
        sx, sy = (x1 - x0) / w, (y1 - y0) / h
        # art pixel centre (i + 1/2) lands at x0 + (i + 1/2) sx, i.e. region pixel centre minus 1/2
        m = np.array([[sx, 0.0, x0 - c0 + 0.5 * sx - 0.5], [0.0, sy, y0 - r0 + 0.5 * sy - 0.5]])
        region = np.ascontiguousarray(img[r0:r1, c0:c1])
        cv2.warpAffine(art, m, (c1 - c0, r1 - r0), dst=region, flags=cv2.INTER_LINEAR,
                       borderMode=cv2.BORDER_TRANSPARENT)  # fmt: skip
        img[r0:r1, c0:c1] = region

    def _edge(self, img: Image, face: Face, ax: _Axes, z0: float, rng: np.random.Generator) -> None:
        """The shelf edge strip below height ``z0`` with a price label under each product run of that level."""
        sp, p = self.store.params, self.params
        r0, r1 = ax.row(z0), ax.row(z0 - sp.shelf_edge_m)
        lo, hi = ax.col(float(face.sections[-1][1])), ax.col(float(face.sections[0][0]))
        img[r0:r1, lo:hi] = EDGE_STRIP
        img[r0 : r0 + 2, lo:hi] = EDGE_LIP
        img[r1 - 2 : r1, lo:hi] = EDGE_LIP
        level = next(i for i, (a, _) in enumerate(sp.shelf_levels) if a == z0)
        here = [q for q in self.store.face_placements(face.id) if q.level == level]
        for _, run in itertools.groupby(here, key=lambda q: q.product_id):
            first = next(iter(run))
            lw, lh = round(p.label_width_m * p.px_per_m), round(p.label_height_m * p.px_per_m)
            c = ax.col(first.start_m) - lw  # the label starts under the run's first facing
            r = (r0 + r1 - lh) // 2
            self._label(img, max(lo, c), r, lw, lh, rng)

    @staticmethod
    def _label(img: Image, x: int, y: int, w: int, h: int, rng: np.random.Generator) -> None:
        """A white price label: a price in small print and barcode-like bars (no product name to read off)."""
        cv2.rectangle(img, (x, y), (x + w - 1, y + h - 1), LABEL, -1)
        price = f"{rng.integers(1, 20)}.{rng.integers(0, 100):02d}"
        cv2.putText(img, price, (x + 2, y + h // 2), cv2.FONT_HERSHEY_PLAIN, h / 30.0, LABEL_INK, 1, cv2.LINE_AA)
        bx = x + 2
        while bx < x + w - 3:
            bw = int(rng.integers(1, 3))
            cv2.rectangle(img, (bx, y + h // 2 + 2), (bx + bw - 1, y + h - 3), LABEL_INK, -1)
            bx += bw + int(rng.integers(1, 3))

    def _glass(self, img: Image, ax: _Axes, start_m: float, end_m: float, z_min: float, z_max: float) -> None:
        """Tint behind a glass door and its frame and handle (the reflections come per frame)."""
        p = self.params
        c0, c1, r0, r1 = ax.col(end_m), ax.col(start_m), ax.row(z_max), ax.row(z_min)
        region = img[r0:r1, c0:c1].astype(np.float32)
        region = (1 - p.glass_tint) * region + p.glass_tint * np.array(GLASS_TINT, np.float32)
        img[r0:r1, c0:c1] = region.astype(np.uint8)
        t = max(1, round(p.glass_frame_m * p.px_per_m))
        cv2.rectangle(img, (c0, r0), (c1 - 1, r1 - 1), GLASS_FRAME, t)
        hx = c0 + 2 * t
        cv2.rectangle(img, (hx, (2 * r0 + r1) // 3), (hx + t // 2, (r0 + 2 * r1) // 3), GLASS_FRAME, -1)

    @staticmethod
    def _grain(img: Image, rng: np.random.Generator, sigma: float) -> None:
        """Fixed low-amplitude texture noise (paint and print grain), so flat areas are not perfectly flat.

        A ``GRAIN_TILE`` square of noise repeats over the atlas (cheap; no period is visible at this amplitude).
        """
        tile = np.round(rng.normal(0.0, sigma, size=(GRAIN_TILE, GRAIN_TILE))).astype(np.int16)
        h, w = img.shape[:2]
        noise = np.tile(tile, (-(-h // GRAIN_TILE), -(-w // GRAIN_TILE)))[:h, :w]
        img[:] = np.clip(img.astype(np.int16) + noise[..., None], 0, 255).astype(np.uint8)
