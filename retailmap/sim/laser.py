"""A simulated 2D laser scanner: ray casting on the occupancy grid plus obstacles that are not in the map.

Rays are cast by sphere tracing on the grid's Euclidean distance transform (each step advances by the
distance to the nearest occupied cell, so open space costs a few steps), refined by bisection to a small
fraction of a cell; extra obstacles (the movable box, people) are polygons intersected exactly. Unknown cells
are transparent (a SLAM map's shelf interior is unknown behind its occupied outline); leaving the grid is no
return. Ranges follow ROS ``LaserScan`` semantics: no return is ``+inf``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
from scipy import ndimage

from ..config import check
from ..geometry import Pose2D, compose
from ..maps import OccupancyGrid
from ..upload.records import PoseTrack, ScanSet

FloatArray = npt.NDArray[np.float64]

#: An obstacle not in the map: a shapely polygon or ``(K, 2)`` corners in map metres.
Obstacle = Any


@dataclass(frozen=True, slots=True)
class LaserParams:
    """A 2D laser scanner (defaults: a 270 degree, 0.5 degree, 10 Hz, 20 m store-robot lidar).

    Parameters
    ----------
    angle_min, angle_max, angle_increment
        Beam angles in the laser frame (rad); beam ``i`` at ``angle_min + i * angle_increment``.
    range_min, range_max
        Valid range limits (m).
    noise_sigma
        Standard deviation of the Gaussian range noise (m).
    dropout_prob
        Probability that a beam returns nothing (``inf``), e.g. on glass or dark surfaces.
    rate_hz
        Scan rate.
    mount_x, mount_y, mount_yaw
        The laser's planar pose on base_link (m, m, rad).
    refine_fraction
        Hit distances are refined to this fraction of a grid cell.
    """

    angle_min: float = -0.75 * math.pi
    angle_max: float = 0.75 * math.pi
    angle_increment: float = math.radians(0.5)
    range_min: float = 0.05
    range_max: float = 20.0
    noise_sigma: float = 0.01
    dropout_prob: float = 0.002
    rate_hz: float = 10.0
    mount_x: float = 0.0
    mount_y: float = 0.0
    mount_yaw: float = 0.0
    refine_fraction: float = 0.05

    def __post_init__(self) -> None:
        check(self.angle_increment > 0, f"angle_increment must be > 0, got {self.angle_increment}")
        check(self.angle_max >= self.angle_min, "angle_max must be >= angle_min")
        check(
            0 <= self.range_min < self.range_max,
            f"need 0 <= range_min < range_max, got {self.range_min}, {self.range_max}",
        )
        check(self.noise_sigma >= 0, f"noise_sigma must be >= 0, got {self.noise_sigma}")
        check(0 <= self.dropout_prob < 1, f"dropout_prob must be in [0, 1), got {self.dropout_prob}")
        check(self.rate_hz > 0, f"rate_hz must be > 0, got {self.rate_hz}")
        check(0 < self.refine_fraction <= 1, f"refine_fraction must be in (0, 1], got {self.refine_fraction}")

    @property
    def angles(self) -> FloatArray:
        """``(B,)`` beam angles in the laser frame (rad)."""
        n = math.floor((self.angle_max - self.angle_min) / self.angle_increment + 1e-9) + 1
        return self.angle_min + self.angle_increment * np.arange(n, dtype=np.float64)

    @property
    def mount(self) -> Pose2D:
        """The laser's pose on base_link."""
        return Pose2D(self.mount_x, self.mount_y, self.mount_yaw)


def obstacle_edges(obstacles: Sequence[Obstacle]) -> FloatArray:
    """All edges ``(E, 2, 2)`` (start, end) of polygonal obstacles (shapely polygons or ``(K, 2)`` corners)."""
    edges: list[FloatArray] = []
    for ob in obstacles:
        ring = np.asarray(ob.exterior.coords if hasattr(ob, "exterior") else ob, dtype=np.float64)[:, :2]
        if len(ring) > 1 and np.allclose(ring[0], ring[-1]):
            ring = ring[:-1]
        edges.append(np.stack([ring, np.roll(ring, -1, axis=0)], axis=1))
    return np.concatenate(edges) if edges else np.zeros((0, 2, 2))


def ray_edge_distances(origin: FloatArray, dirs: FloatArray, edges: FloatArray) -> FloatArray:
    """Distance along each unit ray ``(B, 2)`` from ``origin`` to the first edge it crosses (``inf`` if none).

    Notes
    -----
    Solving ``o + t u = a + s (b - a)`` with 2-D cross products: ``t = (a - o) x e / (u x e)``,
    ``s = (a - o) x u / (u x e)``; a hit needs ``t >= 0`` and ``0 <= s <= 1``.
    """
    if len(edges) == 0:
        return np.full(len(dirs), np.inf)
    a = edges[:, 0]
    e = edges[:, 1] - a
    ao = a - origin
    den = dirs[:, 0:1] * e[None, :, 1] - dirs[:, 1:2] * e[None, :, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (ao[None, :, 0] * e[None, :, 1] - ao[None, :, 1] * e[None, :, 0]) / den
        s = (ao[None, :, 0] * dirs[:, 1:2] - ao[None, :, 1] * dirs[:, 0:1]) / den
    hit = (np.abs(den) > 1e-12) & (t >= 0) & (s >= 0) & (s <= 1)
    return np.asarray(np.where(hit, t, np.inf).min(axis=1), dtype=np.float64)


class LaserSimulator:
    """Ray caster for one map: precomputes the distance transform once, then casts scans from any pose."""

    def __init__(self, grid: OccupancyGrid, params: LaserParams | None = None) -> None:
        self.grid = grid
        self.params = params or LaserParams()
        self._occ = grid.occupied
        res = grid.resolution
        self._occ_flat = self._occ.ravel()
        dist = ndimage.distance_transform_edt(~self._occ) * res if self._occ.any() else None
        self._dist_flat = None if dist is None else np.asarray(dist, dtype=np.float64).ravel()
        self._min_step = 0.5 * res

    def _lookup(self, rc: FloatArray) -> tuple[npt.NDArray[np.bool_], npt.NDArray[np.bool_], FloatArray]:
        """Occupied, on-grid and clearance (m) at fractional cells ``rc (N, 2)``."""
        h, w = self._occ.shape
        r = np.floor(rc[:, 0] + 0.5).astype(np.int64)
        c = np.floor(rc[:, 1] + 0.5).astype(np.int64)
        on = (r >= 0) & (r < h) & (c >= 0) & (c < w)
        flat = np.where(on, r * w + c, 0)
        occ = on & self._occ_flat[flat]
        clear = self._dist_flat[flat] if self._dist_flat is not None else np.full(len(rc), np.inf)
        return occ, on, clear

    def cast(self, origin: npt.ArrayLike, angles: npt.ArrayLike, max_range: float) -> FloatArray:
        """Exact-within-a-cell distances ``(B,)`` from ``origin`` (map metres) along map-frame ``angles``.

        Returns ``inf`` where the ray leaves the grid or exceeds ``max_range`` without hitting.

        Notes
        -----
        Marching happens in fractional cell coordinates (the map -> cell map is affine, so a ray stays a ray):
        ``rc(t) = rc0 + t drc`` with ``drc`` the cell-space image of the unit direction.
        """
        o = np.asarray(origin, dtype=np.float64).reshape(2)
        ang = np.asarray(angles, dtype=np.float64).reshape(-1)
        dirs = np.stack([np.cos(ang), np.sin(ang)], axis=1)
        frame = self.grid.frame
        rc0 = frame.world_to_cell(o[None, :])[0]
        drc = frame.world_to_cell(o[None, :] + dirs) - rc0
        out = np.full(ang.size, np.inf)
        t = np.zeros(ang.size)
        prev = np.zeros(ang.size)
        active = np.arange(ang.size)
        # a point may sit anywhere in its cell and the obstacle anywhere in its own: keep 1.5 cells of slack
        slack = 1.5 * self.grid.resolution
        while active.size:
            occ, on, clear = self._lookup(rc0 + t[active, None] * drc[active])
            hit = active[occ]
            if hit.size:
                out[hit] = self._refine(rc0, drc[hit], prev[hit], t[hit])
            keep = ~occ & on
            active = active[keep]
            step = np.maximum(clear[keep] - slack, self._min_step)
            prev[active] = t[active]
            t[active] += step
            active = active[t[active] <= max_range]
        return out

    def _refine(self, rc0: FloatArray, drc: FloatArray, lo: FloatArray, hi: FloatArray) -> FloatArray:
        """Bisect between the last free and first occupied distances to ``refine_fraction`` of a cell."""
        lo, hi = lo.copy(), hi.copy()
        tol = self.params.refine_fraction * self.grid.resolution
        while hi.size and float(np.max(hi - lo)) > tol:
            mid = 0.5 * (lo + hi)
            occ, _, _ = self._lookup(rc0 + mid[:, None] * drc)
            hi = np.where(occ, mid, hi)
            lo = np.where(occ, lo, mid)
        return hi

    def scan(
        self,
        pose: Pose2D,
        extra_obstacles: Sequence[Obstacle] = (),
        rng: np.random.Generator | int | None = None,
        *,
        angles: npt.ArrayLike | None = None,
        max_range: float | None = None,
        noise: bool = True,
    ) -> npt.NDArray[np.float32]:
        """Simulate one scan from robot pose ``pose``: ``(B,) float32`` ranges, beams of ``params.angles``.

        Parameters
        ----------
        pose
            The robot (base_link) pose in the map; the laser sits at ``params.mount`` on it.
        extra_obstacles
            Obstacles not in the map (shapely polygons or ``(K, 2)`` corners).
        rng
            Seed or generator of the range noise and dropouts.
        angles
            Beam angles in the laser frame (default: ``params.angles``), e.g. a coarser set for a controller.
        max_range
            Cast no further than this (default ``params.range_max``).
        noise
            Add noise and dropouts (False: exact geometry).
        """
        p = self.params
        lp = compose(pose, p.mount)
        beam = p.angles if angles is None else np.asarray(angles, dtype=np.float64).reshape(-1)
        reach = p.range_max if max_range is None else min(max_range, p.range_max)
        world = lp.yaw + beam
        r = self.cast((lp.x, lp.y), world, reach)
        edges = obstacle_edges(extra_obstacles)
        if len(edges):
            r = np.minimum(
                r, ray_edge_distances(np.array([lp.x, lp.y]), np.stack([np.cos(world), np.sin(world)], 1), edges)
            )
        if noise:
            g = np.random.default_rng(rng)
            r = r + g.normal(0.0, p.noise_sigma, r.size) if p.noise_sigma > 0 else r
            if p.dropout_prob > 0:
                r = np.where(g.random(r.size) < p.dropout_prob, np.inf, r)
        r = np.where(r > reach, np.inf, r)
        return np.asarray(r, dtype=np.float32)


def simulate_scan(
    grid: OccupancyGrid,
    pose: Pose2D,
    params: LaserParams | None = None,
    extra_obstacles: Sequence[Obstacle] = (),
    rng: np.random.Generator | int | None = None,
) -> npt.NDArray[np.float32]:
    """Simulate one scan (see :meth:`LaserSimulator.scan`); build a :class:`LaserSimulator` to cast many."""
    return LaserSimulator(grid, params).scan(pose, extra_obstacles, rng)


def scan_points(angles: npt.ArrayLike, ranges: npt.ArrayLike, mount: Pose2D) -> FloatArray:
    """Convert valid returns to points ``(P, 2)`` in base_link, from laser-frame ``angles (B,)`` and ``ranges (B,)``."""
    a = np.asarray(angles, dtype=np.float64)
    r = np.asarray(ranges, dtype=np.float64)
    ok = np.isfinite(r)
    local = np.stack([r[ok] * np.cos(a[ok]), r[ok] * np.sin(a[ok])], axis=1)
    c, s = math.cos(mount.yaw), math.sin(mount.yaw)
    return np.asarray(local @ np.array([[c, s], [-s, c]]) + np.array([mount.x, mount.y]), dtype=np.float64)


def scan_run(
    laser: LaserSimulator,
    stamps: npt.ArrayLike,
    poses: npt.ArrayLike,
    extra_obstacles: Sequence[Obstacle] = (),
    rng: np.random.Generator | int | None = None,
) -> ScanSet:
    """Simulate scans at ``laser.params.rate_hz`` along a true trajectory (``stamps (N,)`` s, ``poses (N, 3)``).

    Each scan is cast from the true pose interpolated at its stamp; the result is the upload's
    :class:`~retailmap.upload.records.ScanSet` (laser-frame angles, the laser mount on base_link).
    """
    p = laser.params
    truth = PoseTrack(np.asarray(stamps, dtype=np.float64), np.asarray(poses, dtype=np.float64))
    t0, t1 = truth.span
    dt = 1.0 / p.rate_hz
    t = np.asarray(t0 + dt * np.arange(math.floor((t1 - t0) / dt + 1e-9) + 1), dtype=np.float64)
    at, _ = truth.interpolate_many(t)
    g = np.random.default_rng(rng)
    ranges = np.stack([laser.scan(Pose2D(*row), extra_obstacles, g) for row in at.tolist()])
    return ScanSet(t, p.angles, ranges, p.range_min, p.range_max, p.mount)
