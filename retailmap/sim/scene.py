"""The store as textured rectangles for the camera: shelf faces, room, the movable box, glass reflections.

Shelf faces are split into chunks of at most ``chunk_m`` metres (each chunk gets its own bounding box and level
of detail); their textures are crops of the face atlases (:mod:`retailmap.sim.atlas`), built the first time a
chunk is in view and kept for the ``atlas_cache_faces`` most recently seen faces. The room (floor, ceiling,
walls) and the box are small and drawn up front.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass

import cv2
import numpy as np

from ..geometry import FloatArray
from .atlas import AtlasBuilder
from .raster import Image, Overlay, Surface, pyramid
from .records import Store
from .render_params import RenderParams

#: Shelf faces are split into chunks at most this long.
CHUNK_M = 0.9
#: Room surfaces are split into tiles at most this long.
ROOM_CHUNK_M = 2.0
FLOOR = (150, 160, 166)
GROUT = (118, 124, 128)
CEILING = (205, 205, 200)
LIGHT = (250, 252, 252)
WALL = (196, 204, 208)
SKIRTING = (80, 80, 84)
CARDBOARD = (88, 140, 182)
TAPE = (120, 170, 205)
BOX_PX_PER_M = 400.0
#: Brightness of a box side: ``a + b * bearing / pi`` of its outward normal (the top is unshaded).
BOX_SHADE = (0.8, 0.15)


@dataclass(frozen=True, slots=True)
class FaceChunk:
    """Columns ``[c0, c1)`` of face ``face_id``'s atlas and their corners ``(4, 3)`` TL, TR, BR, BL."""

    face_id: int
    c0: int
    c1: int
    corners: FloatArray


def _lerp(a: FloatArray, b: FloatArray, t: float) -> FloatArray:
    return np.asarray(a + t * (b - a), dtype=np.float64)


def split(corners: FloatArray, texture: Image, max_m: float, levels: int) -> list[Surface]:
    """Cut a textured rectangle into a grid of pieces at most ``max_m`` on a side, each with its own pyramid."""
    tl, tr, br, bl = corners
    h, w = texture.shape[:2]
    nx = max(1, math.ceil(float(np.linalg.norm(tr - tl)) / max_m))
    ny = max(1, math.ceil(float(np.linalg.norm(bl - tl)) / max_m))
    cols, rows = np.linspace(0, w, nx + 1).round().astype(int), np.linspace(0, h, ny + 1).round().astype(int)
    out = []
    for i in range(ny):
        for j in range(nx):
            tx0, tx1, ty0, ty1 = cols[j] / w, cols[j + 1] / w, rows[i] / h, rows[i + 1] / h
            top_a, top_b, bot_a, bot_b = _lerp(tl, bl, ty0), _lerp(tr, br, ty0), _lerp(tl, bl, ty1), _lerp(tr, br, ty1)
            quad = np.array([_lerp(top_a, top_b, tx0), _lerp(top_a, top_b, tx1),
                             _lerp(bot_a, bot_b, tx1), _lerp(bot_a, bot_b, tx0)])  # fmt: skip
            tex = np.ascontiguousarray(texture[rows[i] : rows[i + 1], cols[j] : cols[j + 1]])
            out.append(Surface(quad, pyramid(tex, levels)))
    return out


def vertical_quad(left: FloatArray, right: FloatArray, z0: float, z1: float) -> FloatArray:
    """Corners ``(4, 3)`` of an upright rectangle seen with ``left`` ``(2,)`` on the left, ``right`` on the right."""
    return np.array([[*left, z1], [*right, z1], [*right, z0], [*left, z0]], dtype=np.float64)


class Scene:
    """Every surface of ``store`` the camera can see (see the module notes)."""

    def __init__(self, store: Store, params: RenderParams) -> None:
        self.store, self.params = store, params
        self.atlas = AtlasBuilder(store, params)
        self.room: list[Surface] = self._room()
        self.box: list[Surface] = self._box()
        self.chunks: list[FaceChunk] = []
        for face in store.faces:
            _, w = self.atlas.size(face)
            n = max(1, math.ceil(face.length_m / CHUNK_M - 1e-9))
            quad = face.texture_quad(0.0, face.length_m, 0.0, params.unit_top_m)
            for c0, c1 in zip(np.linspace(0, w, n + 1).round().astype(int)[:-1],
                              np.linspace(0, w, n + 1).round().astype(int)[1:], strict=True):  # fmt: skip
                corners = np.array([_lerp(quad[0], quad[1], c0 / w), _lerp(quad[0], quad[1], c1 / w),
                                    _lerp(quad[3], quad[2], c1 / w), _lerp(quad[3], quad[2], c0 / w)])  # fmt: skip
                self.chunks.append(FaceChunk(face.id, int(c0), int(c1), corners))
        self.overlays: list[Overlay] = [self._glass(i) for i in range(len(store.glass))]
        #: Everything opaque, and their corners ``(M, 4, 3)`` for culling in one go.
        self.objects: list[Surface | FaceChunk] = [*self.room, *self.box, *self.chunks]
        self.corners: FloatArray = np.stack([o.corners for o in self.objects])
        self._near: OrderedDict[int, dict[int, Surface]] = OrderedDict()
        self._far: dict[int, dict[int, Surface]] = {}

    def chunk_surface(self, chunk: FaceChunk, level: int = 0) -> Surface:
        """The textured surface of a chunk good down to pyramid ``level`` (builds its face's atlas if needed).

        Levels from ``far_level`` on come from a small copy kept for every face; nearer views use the full
        atlas, kept for the ``atlas_cache_faces`` most recently seen faces.
        """
        fid = chunk.face_id
        if level >= self.params.far_level and fid in self._far:
            return self._far[fid][chunk.c0]
        if fid in self._near:
            self._near.move_to_end(fid)
        else:
            atlas = self.atlas.build(self.store.faces[fid])
            near, far = {}, {}
            for c in self.chunks:
                if c.face_id == fid:
                    levels = pyramid(np.ascontiguousarray(atlas[:, c.c0 : c.c1]), self.params.pyramid_levels)
                    near[c.c0] = Surface(c.corners, levels)
                    far[c.c0] = Surface(c.corners, levels[min(self.params.far_level, len(levels) - 1) :])
            self._near[fid] = near
            self._far[fid] = far
            if len(self._near) > self.params.atlas_cache_faces:
                self._near.popitem(last=False)
            if level >= self.params.far_level:  # the same surface as when the face is cached: history-free
                return far[chunk.c0]
        return self._near[fid][chunk.c0]

    def _room(self) -> list[Surface]:
        """Floor tiles, ceiling with light panels and the four inner walls with a skirting board."""
        sp, p = self.store.params, self.params
        t = sp.wall_thickness_m
        x0, y0, x1, y1 = t, t, sp.floor_width_m - t, sp.floor_depth_m - t
        rng = np.random.default_rng([p.texture_seed, 1 << 20])
        out: list[Surface] = []
        ppm = p.floor_px_per_m
        w, h = round((x1 - x0) * ppm), round((y1 - y0) * ppm)
        floor = np.empty((h, w, 3), np.uint8)
        floor[:] = FLOOR
        n_tile = p.floor_tile_m * ppm
        for k in range(math.ceil(w / n_tile)):
            for m in range(math.ceil(h / n_tile)):
                shade = tuple(int(c + rng.normal(0, 4)) for c in FLOOR)
                cv2.rectangle(floor, (round(k * n_tile), round(m * n_tile)),
                              (round((k + 1) * n_tile), round((m + 1) * n_tile)), shade, -1)  # fmt: skip
                cv2.rectangle(floor, (round(k * n_tile), round(m * n_tile)),
                              (round((k + 1) * n_tile), round((m + 1) * n_tile)), GROUT, 1)  # fmt: skip
        # seen from above: image right = +x, image down = -y
        quad = np.array([[x0, y1, 0.0], [x1, y1, 0.0], [x1, y0, 0.0], [x0, y0, 0.0]])
        out += split(quad, floor, ROOM_CHUNK_M, p.pyramid_levels)
        ceiling = np.empty((h, w, 3), np.uint8)
        ceiling[:] = CEILING
        panel = 0.6 * ppm
        for k in range(math.ceil(w / panel)):
            for m in range(math.ceil(h / panel)):
                a, b = (round(k * panel), round(m * panel)), (round((k + 1) * panel), round((m + 1) * panel))
                cv2.rectangle(ceiling, a, b, LIGHT if (k % 4, m % 4) == (1, 1) else CEILING, -1)
                cv2.rectangle(ceiling, a, b, GROUT, 1)
        # seen from below: image right = +x, image down = +y
        quad = np.array([[x0, y0, p.ceiling_m], [x1, y0, p.ceiling_m], [x1, y1, p.ceiling_m], [x0, y1, p.ceiling_m]])
        out += split(quad, ceiling, ROOM_CHUNK_M, p.pyramid_levels)
        corners = [np.array(c) for c in ((x0, y0), (x1, y0), (x1, y1), (x0, y1))]
        for i in range(4):  # walking the room counter-clockwise, a wall is seen with its end on the left
            ca, cb = corners[i], corners[(i + 1) % 4]
            length = float(np.linalg.norm(cb - ca))
            wall = np.empty((round(p.ceiling_m * p.wall_px_per_m), round(length * p.wall_px_per_m), 3), np.uint8)
            wall[:] = WALL
            wall[-max(1, round(0.1 * p.wall_px_per_m)) :] = SKIRTING
            out += split(vertical_quad(cb, ca, 0.0, p.ceiling_m), wall, ROOM_CHUNK_M, p.pyramid_levels)
        return out

    def _box(self) -> list[Surface]:
        """The movable cardboard box: four sides and the top."""
        ob = self.store.obstacle
        if ob is None:
            return []
        fp = ob.footprint
        n = max(8, round(ob.size_m * BOX_PX_PER_M))
        hz = max(8, round(ob.height_m * BOX_PX_PER_M))
        rng = np.random.default_rng([self.params.texture_seed, 1 << 21])
        out = []
        for i in range(4):  # counter-clockwise footprint: from outside, corner i is on the left
            side = np.empty((hz, n, 3), np.uint8)
            side[:] = CARDBOARD
            side[: hz // 8] = TAPE
            cv2.putText(side, "THIS SIDE UP", (n // 10, hz // 2), cv2.FONT_HERSHEY_SIMPLEX, n / 420, (40, 60, 80), 2)
            # ceiling light from one side: faces turned away from it are darker than the lit top
            edge = fp[(i + 1) % 4] - fp[i]
            lit = BOX_SHADE[0] + BOX_SHADE[1] * math.atan2(-edge[0], edge[1]) / math.pi  # outward normal's bearing
            side = np.clip(side * abs(lit) + rng.normal(0, 5, side.shape[:2])[..., None], 0, 255).astype(np.uint8)
            out.append(Surface(vertical_quad(fp[i], fp[(i + 1) % 4], 0.0, ob.height_m), pyramid(side, 4)))
        top = np.empty((n, n, 3), np.uint8)
        top[:] = CARDBOARD
        top[:, n // 2 - n // 12 : n // 2 + n // 12] = TAPE
        z = ob.height_m  # from above: rows run from fp[3] -> fp[0], columns from fp[0] -> fp[1]
        quad = np.array([[*fp[3], z], [*fp[2], z], [*fp[1], z], [*fp[0], z]])
        out.append(Surface(quad, pyramid(top, 4)))
        return out

    def _glass(self, index: int) -> Overlay:
        """Glass door ``index``: its pane in front of the face and streaks on a virtual plane behind it."""
        p = self.params
        pane = self.store.glass[index]
        face = self.store.faces[pane.side_id]
        n3 = np.array([*face.normal, 0.0])
        window = face.texture_quad(pane.start_m, pane.end_m, pane.z_min_m, pane.z_max_m) - p.glass_offset_m * n3
        ext_a, ext_z = 2.0 * p.reflection_depth_m, 1.5 * p.reflection_depth_m
        mirror = face.texture_quad(pane.start_m - ext_a, pane.end_m + ext_a, pane.z_min_m - ext_z,
                                   pane.z_max_m + ext_z) + p.reflection_depth_m * n3  # fmt: skip
        ppm = p.reflection_px_per_m
        w = round(float(np.linalg.norm(mirror[1] - mirror[0])) * ppm)
        h = round(float(np.linalg.norm(mirror[3] - mirror[0])) * ppm)
        rng = np.random.default_rng([p.texture_seed, 1 << 22, index])
        tex = np.zeros((h, w, 4), np.uint8)
        tex[..., :3] = 255
        alpha = np.full((h, w), 0.08, np.float32)  # a faint sheen everywhere
        yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
        slope = math.tan(math.radians(rng.uniform(25, 40)))
        pos = xx + slope * yy  # constant along the diagonal streaks
        x = float(rng.uniform(0, 0.3 * w))
        while x < w + slope * h:
            width = float(rng.uniform(0.04, 0.25)) * ppm
            alpha += float(rng.uniform(0.25, 0.6)) * np.exp(-0.5 * ((pos - x) / width) ** 2)
            x += float(rng.uniform(0.4, 1.2)) * ppm
        tex[..., 3] = np.clip(alpha * 255.0, 0, 255).astype(np.uint8)
        return Overlay(window, Surface(mirror, pyramid(tex, p.pyramid_levels)))
