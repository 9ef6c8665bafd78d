"""Side coverage: which stretches of every shelf face a run's camera saw, from poses, camera model and map.

One function serves both halves of the project: the simulator measures coverage from the *true* trajectory
(into ``truth.json``), processing measures it from the *recorded* poses of the frames it could use. A face is
sampled along its length every ``step_m``; a sample counts as seen by a frame when, for every height in
``heights_m``, the point projects inside the image (:func:`retailmap.camera.project_points`, distortion
included), lies within ``max_view_m`` of the camera, is looked at from the aisle side of the face at most
``max_incidence_rad`` off its normal, and the line of sight from the camera to it crosses no occupied cell of
an optional occlusion grid (walls, other shelves, the movable box). A side's filmed fraction is the share of
its samples seen by at least one frame.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ..camera import CameraModel, project_points
from ..config import check
from ..geometry import FloatArray, GridFrame, Pose2D
from ..maps import OccupancyGrid
from ..shelves.masks import rasterize_polygons
from ..shelves.records import ShelfSide
from .projection import face_normal

BoolArray = npt.NDArray[np.bool_]

#: A side counts as filmed when at least this fraction of its length was seen (issue 8).
FILMED_FRACTION = 0.9


@dataclass(frozen=True, slots=True)
class CoverageParams:
    """What counts as seeing a stretch of a shelf face.

    Attributes
    ----------
    step_m
        Sampling step along each face (m); fractions are exact to about one step per stretch end.
    heights_m
        Heights above the floor (m) that must all be in the image for a stretch to count as seen (default: the
        middle of each of the model store's two shelf levels).
    max_view_m
        Farthest camera-to-point distance that counts (m), as processing's ``max_view_m``.
    max_incidence_rad
        Largest angle between the line of sight and the face normal (grazing views do not count).
    filmed_fraction
        A side is *filmed* when at least this share of its length was seen.
    """

    step_m: float = 0.02
    heights_m: tuple[float, ...] = (0.325, 0.605)
    max_view_m: float = 2.5
    max_incidence_rad: float = math.radians(60.0)
    filmed_fraction: float = FILMED_FRACTION

    def __post_init__(self) -> None:
        object.__setattr__(self, "heights_m", tuple(float(h) for h in self.heights_m))
        check(self.step_m > 0 and math.isfinite(self.step_m), f"step_m must be positive, got {self.step_m}")
        check(len(self.heights_m) >= 1 and all(h >= 0 for h in self.heights_m), "heights_m needs heights >= 0")
        check(self.max_view_m > 0, f"max_view_m must be positive, got {self.max_view_m}")
        check(0 < self.max_incidence_rad <= math.pi / 2, "max_incidence_rad must be in (0, pi/2]")
        check(0 < self.filmed_fraction <= 1, f"filmed_fraction must be in (0, 1], got {self.filmed_fraction}")


@dataclass(frozen=True, slots=True, eq=False)
class CoverageSide:
    """A shelf face to measure: ``(2,)`` ends in map metres and ``(2,)`` unit normal pointing into the aisle."""

    id: int
    face_start: FloatArray
    face_end: FloatArray
    normal: FloatArray

    @property
    def length_m(self) -> float:
        """Length of the face (m)."""
        return float(np.hypot(*(self.face_end - self.face_start)))

    @classmethod
    def from_shelf_side(cls, side: ShelfSide) -> CoverageSide:
        """The face of an extracted :class:`~retailmap.shelves.records.ShelfSide` (normal toward its drive)."""
        return cls(side.id, side.face_start.copy(), side.face_end.copy(), face_normal(side))

    @classmethod
    def from_truth_side(cls, side: dict[str, object]) -> CoverageSide:
        """The face of a ``truth.json`` side: the shelf lies right of ``face_start -> face_end``."""
        a = np.asarray(side["face_start"], dtype=np.float64)
        b = np.asarray(side["face_end"], dtype=np.float64)
        d = (b - a) / max(float(np.hypot(*(b - a))), 1e-12)
        return cls(int(side["id"]), a, b, np.array([-d[1], d[0]]))  # type: ignore[call-overload]


@dataclass(frozen=True, slots=True)
class OcclusionGrid:
    """Cells that block the line of sight (``(H, W)`` bool ``mask`` on ``frame``); everything off the grid is free."""

    mask: BoolArray
    frame: GridFrame

    @classmethod
    def from_grid(cls, grid: OccupancyGrid, extra_polygons: Iterable[FloatArray] = ()) -> OcclusionGrid:
        """The map's occupied cells plus obstacles not in the map (``(K, 2)`` map-metre polygons)."""
        mask = grid.occupied.copy()
        polys = list(extra_polygons)
        if polys:
            mask |= rasterize_polygons(polys, grid.frame)
        return cls(mask, grid.frame)

    def clear(self, origin: FloatArray, targets: FloatArray, stop_short_m: FloatArray) -> BoolArray:
        """Whether the segments ``origin -> targets (N, 2)``, each shortened by ``stop_short_m (N,)``, are free.

        The march steps half a cell; the last ``stop_short_m`` metres are not checked (the face's own cells).
        """
        d = targets - origin
        full = np.hypot(d[:, 0], d[:, 1])
        reach = np.maximum(full - stop_short_m, 0.0)
        step = 0.5 * self.frame.resolution
        n = math.ceil(float(reach.max(initial=0.0)) / step) + 1
        t = np.arange(n) * step  # (n,)
        u = d / np.maximum(full, 1e-12)[:, None]
        pts = origin[None, None, :] + t[None, :, None] * u[:, None, :]  # (N, n, 2)
        idx = self.frame.world_to_index(pts.reshape(-1, 2)).reshape(len(d), n, 2)
        h, w = self.mask.shape
        on = (idx[..., 0] >= 0) & (idx[..., 0] < h) & (idx[..., 1] >= 0) & (idx[..., 1] < w)
        hit = np.zeros(on.shape, dtype=bool)
        hit[on] = self.mask[idx[..., 0][on], idx[..., 1][on]]
        hit &= t[None, :] <= reach[:, None]
        return np.asarray(~hit.any(axis=1))


@dataclass(frozen=True, slots=True)
class SideCoverage:
    """How much of one side was seen: ``seen`` stretches in metres from ``face_start``, merged and sorted."""

    side_id: int
    length_m: float
    filmed_fraction: float
    seen: tuple[tuple[float, float], ...]
    frames: int

    def filmed(self, threshold: float = FILMED_FRACTION) -> bool:
        """Whether at least ``threshold`` of the side's length was seen."""
        return self.filmed_fraction >= threshold - 1e-12


def _samples(side: CoverageSide, step: float) -> FloatArray:
    """Along-face centres ``(M,)`` of ``M = ceil(length / step)`` equal cells covering the face."""
    m = max(1, math.ceil(side.length_m / step - 1e-9))
    return np.asarray((np.arange(m) + 0.5) * (side.length_m / m), dtype=np.float64)


def seen_mask(
    camera: CameraModel,
    pose: Pose2D,
    side: CoverageSide,
    along: FloatArray,
    params: CoverageParams,
    occlusion: OcclusionGrid | None = None,
) -> BoolArray:
    """Which along-face positions ``(M,)`` of ``side`` the frame taken at ``pose`` sees (see the module notes)."""
    direction = (side.face_end - side.face_start) / max(side.length_m, 1e-12)
    xy = side.face_start[None, :] + along[:, None] * direction[None, :]
    _, centre = camera.optical_in_map(pose)
    sight = xy - centre[None, :2]
    dist = np.hypot(sight[:, 0], sight[:, 1])
    # looking at the face's front: the line of sight runs against the normal, within the incidence limit
    cos_inc = -(sight @ side.normal) / np.maximum(dist, 1e-12)
    ok = (dist <= params.max_view_m) & (cos_inc >= math.cos(params.max_incidence_rad) - 1e-12)
    if not ok.any():
        return ok
    for z in params.heights_m:
        pts = np.column_stack([xy, np.full(len(xy), z)])
        _, vis = project_points(camera, pose, pts)
        ok &= vis
    if occlusion is not None and ok.any():
        k = np.flatnonzero(ok)
        # stop the march 1.5 cells short of the face line, measured across it
        short = 1.5 * occlusion.frame.resolution / np.maximum(cos_inc[k], 1e-3)
        ok[k] = occlusion.clear(centre[:2], xy[k], short)
    return ok


def _intervals(along: FloatArray, seen: BoolArray, half: float) -> tuple[tuple[float, float], ...]:
    """Merge seen sample cells ``along +- half`` into ``(start_m, end_m)`` stretches."""
    out: list[tuple[float, float]] = []
    for a in along[seen]:
        lo, hi = float(a - half), float(a + half)
        if out and lo <= out[-1][1] + 1e-9:
            out[-1] = (out[-1][0], hi)
        else:
            out.append((lo, hi))
    return tuple(out)


def side_coverage(
    camera: CameraModel,
    poses: npt.ArrayLike,
    sides: Sequence[CoverageSide],
    params: CoverageParams | None = None,
    *,
    occlusion: OcclusionGrid | None = None,
    frame_sides: Sequence[int | None] | None = None,
) -> tuple[SideCoverage, ...]:
    """Measure what share of each side's length the frames taken at ``poses`` saw.

    Parameters
    ----------
    camera
        The camera and its mount on the robot.
    poses
        ``(N, 3)`` robot poses (x, y, yaw, map metres) at the frames' times: the true trajectory (simulator)
        or the recorded poses of the frames processing used.
    sides
        The faces to measure.
    params
        What counts as seen.
    occlusion
        Cells blocking the line of sight (none: nothing occludes).
    frame_sides
        Optional ``(N,)`` side id each frame counts for (``None``: no side), as processing assigns one side per
        frame; without it a frame counts for every side it sees.

    Returns
    -------
    tuple of SideCoverage
        One per side, in the order of ``sides``.

    Notes
    -----
    A face of length ``L`` is cut into ``M = ceil(L / step)`` equal cells; the filmed fraction is the share of
    cells whose centre some frame sees, so it is exact up to half a cell at each end of every seen stretch.
    Only sides within ``max_view_m`` of the camera are tested per frame.
    """
    prm = params or CoverageParams()
    arr = np.asarray(poses, dtype=np.float64).reshape(-1, 3)
    if frame_sides is not None and len(frame_sides) != len(arr):
        raise ValueError(f"frame_sides has {len(frame_sides)} entries for {len(arr)} poses")
    samples = [_samples(s, prm.step_m) for s in sides]
    seen = [np.zeros(len(a), dtype=bool) for a in samples]
    frames = [0] * len(sides)
    ends = np.array([[*s.face_start, *s.face_end] for s in sides], dtype=np.float64).reshape(-1, 4)
    centres = np.array([camera.optical_in_map(Pose2D(*p))[1][:2] for p in arr]).reshape(-1, 2)
    for k, p in enumerate(arr):
        pose = Pose2D(float(p[0]), float(p[1]), float(p[2]))
        near = _segment_distance(centres[k], ends) <= prm.max_view_m
        for i in np.flatnonzero(near).tolist():
            if frame_sides is not None and frame_sides[k] != sides[i].id:
                continue
            m = seen_mask(camera, pose, sides[i], samples[i], prm, occlusion)
            if m.any():
                seen[i] |= m
                frames[i] += 1
    out = []
    for s, a, m, f in zip(sides, samples, seen, frames, strict=True):
        half = 0.5 * s.length_m / len(a)
        out.append(SideCoverage(s.id, s.length_m, float(m.mean()), _intervals(a, m, half), f))
    return tuple(out)


def _segment_distance(p: FloatArray, ends: FloatArray) -> FloatArray:
    """Distance ``(S,)`` from point ``p`` to each segment ``ends[i] = (ax, ay, bx, by)``."""
    a, b = ends[:, :2], ends[:, 2:]
    e = b - a
    u = np.clip(np.sum((p - a) * e, axis=1) / np.maximum(np.sum(e * e, axis=1), 1e-18), 0.0, 1.0)
    return np.asarray(np.hypot(*(a + u[:, None] * e - p).T), dtype=np.float64)
