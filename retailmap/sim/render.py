"""The side camera's frames: the store's textured surfaces projected at a robot pose, then photometric effects.

:class:`FrameRenderer` draws one frame; :func:`render_run` streams the frames of a whole run for the upload
writer. Geometry follows :mod:`retailmap.camera` exactly (same optical frame, intrinsics and mount), so a
map point projected with :func:`~retailmap.camera.project_points` lands where the renderer drew it.

Notes
-----
Every surface is a plane, so it reaches the *pinhole* image by a homography (:mod:`retailmap.sim.raster`).
Lens distortion is not a homography: with non-zero ``D`` the frame is rendered on an undistorted pinhole canvas
(enlarged to cover what the distorted image sees) and resampled once per frame with :func:`cv2.remap`, using a
map computed once: output pixel ``(u, v)`` reads the canvas at ``K undistort(u, v)``.
Surfaces are drawn front to back (by the mean depth of their clipped polygon) into a z-buffer, so hidden
chunks cost only their culling; translucent glass is added last.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Iterator
from typing import NamedTuple

import cv2
import numpy as np
import numpy.typing as npt

from ..camera import CameraModel, undistort_pixels
from ..errors import ConfigError
from ..geometry import Pose2D, wrap_angle
from ..upload.records import Frame
from .photometric import PhotometricParams, apply_photometric, exposure_walk
from .raster import Footprint, Image, Surface, View, draw_overlay, draw_surface, lod_level, potentially_visible
from .records import Store
from .render_params import RenderParams
from .scene import FaceChunk, Scene

log = logging.getLogger(__name__)

#: Colour of whatever is not part of the store (never seen from inside the walls).
BACKGROUND = (40, 40, 40)
#: The undistorted canvas is at most this many times the image size on each axis.
MAX_CANVAS = 2.0


def _noop(done: int, total: int) -> None:
    del done, total


class Rendered(NamedTuple):
    """A noise-free frame, its inverse depth and the shelf faces in it.

    ``image`` is ``(H, W, 3) uint8`` BGR, ``inv_depth`` ``(H, W) float32`` (1/m along the optical axis, 0 where
    nothing was drawn), ``faces`` the ids of the shelf faces with pixels in the frame.
    """

    image: Image
    inv_depth: npt.NDArray[np.float32]
    faces: tuple[int, ...]


class FrameRenderer:
    """Renders the frames of a side camera in a generated store.

    Parameters
    ----------
    store
        The store.
    camera
        Camera intrinsics, distortion and mount (default: 640 x 480, 60 deg, 0.46 m up, facing right).
    params
        Scene drawing parameters.
    photometric
        Photometric effects applied by :meth:`render`.
    """

    def __init__(
        self,
        store: Store,
        camera: CameraModel | None = None,
        params: RenderParams | None = None,
        photometric: PhotometricParams | None = None,
    ) -> None:
        self.store = store
        self.camera = camera if camera is not None else CameraModel()
        self.params = params if params is not None else RenderParams()
        self.photometric = photometric if photometric is not None else PhotometricParams()
        self.scene = Scene(store, self.params)
        cam = self.camera
        self._maps: tuple[npt.NDArray[np.float32], npt.NDArray[np.float32]] | None = None
        self._K = cam.K
        self._size = (cam.width, cam.height)
        if any(cam.distortion):
            self._distortion_maps()

    def _distortion_maps(self) -> None:
        cam = self.camera
        vv, uu = np.mgrid[0 : cam.height, 0 : cam.width]
        xy = undistort_pixels(cam, np.stack([uu.ravel(), vv.ravel()], axis=1).astype(np.float64))
        u = cam.fx * xy[:, 0] + cam.cx
        v = cam.fy * xy[:, 1] + cam.cy
        lim_u, lim_v = (MAX_CANVAS - 1) / 2 * cam.width, (MAX_CANVAS - 1) / 2 * cam.height
        ox = math.floor(max(float(u.min()) - 1, -lim_u))
        oy = math.floor(max(float(v.min()) - 1, -lim_v))
        w = math.ceil(min(float(u.max()) + 2, cam.width + lim_u)) - ox
        h = math.ceil(min(float(v.max()) + 2, cam.height + lim_v)) - oy
        if not (np.isfinite(u).all() and np.isfinite(v).all()):
            raise ConfigError("camera distortion cannot be inverted over the whole image")
        self._K = cam.K - np.array([[0.0, 0.0, ox], [0.0, 0.0, oy], [0.0, 0.0, 0.0]])
        self._size = (w, h)
        self._maps = (
            (u - ox).reshape(cam.height, cam.width).astype(np.float32),
            (v - oy).reshape(cam.height, cam.width).astype(np.float32),
        )

    def view(self, pose: Pose2D) -> View:
        """The (undistorted) canvas view at robot pose ``pose``."""
        rot, centre = self.camera.optical_in_map(pose)
        return View(rot, centre, self._K, self._size[0], self._size[1], self.params.near_m)

    def render_geometry(self, pose: Pose2D) -> Rendered:
        """Noise-free frame at robot pose ``pose`` (deterministic in the pose), its depth and the faces in it."""
        view = self.view(pose)
        canvas = np.empty((view.height, view.width, 3), np.uint8)
        canvas[:] = BACKGROUND
        zbuf = np.zeros((view.height, view.width), np.float32)
        items: list[tuple[float, int, Footprint, Surface | FaceChunk]] = []
        objects = self.scene.objects
        for k in np.flatnonzero(potentially_visible(view, self.scene.corners)):
            obj = objects[k]
            fp = Footprint(view, obj.corners)
            if fp.ok:
                items.append((fp.depth, len(items), fp, obj))
        items.sort(key=lambda it: (it[0], it[1]))
        faces: set[int] = set()
        for _, _, fp, obj in items:
            if fp.hidden(zbuf):
                continue  # behind what is drawn: no texture needed
            sub = zbuf[fp.y0 : fp.y1, fp.x0 : fp.x1]
            if not (fp.mask & (fp.inv_depth > sub)).any():
                continue
            if isinstance(obj, FaceChunk):
                level = lod_level(self.params.px_per_m, fp.depth, view)
                draw_surface(canvas, zbuf, self.scene.chunk_surface(obj, level), view, fp)
                faces.add(obj.face_id)
            else:
                draw_surface(canvas, zbuf, obj, view, fp)
        for ov in self.scene.overlays:
            draw_overlay(canvas, zbuf, ov, view, self.params.reflection_strength)
        if self._maps is not None:
            canvas = np.asarray(cv2.remap(canvas, *self._maps, cv2.INTER_LINEAR), dtype=np.uint8)
            zbuf = np.asarray(cv2.remap(zbuf, *self._maps, cv2.INTER_NEAREST), dtype=np.float32)
        return Rendered(canvas, zbuf, tuple(sorted(faces)))

    def render(
        self,
        pose: Pose2D,
        rng: np.random.Generator | int | None = None,
        speed_mps: float = 0.0,
        yaw_rate: float = 0.0,
        gain: float = 1.0,
    ) -> Image:
        """Render the frame seen at robot pose ``pose`` with photometric effects.

        Parameters
        ----------
        pose
            Robot (base_link) pose in the map.
        rng
            Seed or generator of the sensor noise; same store, pose and seed give the same frame.
        speed_mps, yaw_rate
            Robot speed (m/s) and yaw rate (rad/s) while the frame is exposed (motion blur).
        gain
            Exposure gain (1 = nominal), e.g. from :func:`~retailmap.sim.photometric.exposure_walk`.

        Returns
        -------
        numpy.ndarray
            ``(H, W, 3) uint8`` BGR frame of the camera's size.
        """
        image, inv_depth, _ = self.render_geometry(pose)
        h, w = inv_depth.shape
        centre = inv_depth[h // 3 : 2 * h // 3, w // 3 : 2 * w // 3]
        seen = centre[centre > 0]
        depth = 1.0 / float(np.median(seen)) if seen.size else None
        return apply_photometric(
            image, rng, speed_mps, yaw_rate, self.photometric, focal_px=self.camera.fx, depth_m=depth, gain=gain
        )


def motion_from_poses(poses: npt.ArrayLike, stamps: npt.ArrayLike) -> tuple[npt.NDArray[np.float64], ...]:
    """Speeds (m/s) and yaw rates (rad/s) ``(N,)`` of a trajectory ``(N, 3)`` by central differences in time."""
    p = np.asarray(poses, dtype=np.float64).reshape(-1, 3)
    t = np.asarray(stamps, dtype=np.float64).reshape(-1)
    if len(p) < 2:
        return np.zeros(len(p)), np.zeros(len(p))
    vx, vy = np.gradient(p[:, 0], t), np.gradient(p[:, 1], t)
    yaw = np.unwrap(p[:, 2])
    return np.hypot(vx, vy), np.asarray(np.gradient(yaw, t), dtype=np.float64)


def render_run(
    store: Store,
    camera: CameraModel,
    poses_true: npt.ArrayLike,
    stamps: npt.ArrayLike,
    rng: np.random.Generator | int | None = None,
    speeds: npt.ArrayLike | None = None,
    yaw_rates: npt.ArrayLike | None = None,
    params: RenderParams | None = None,
    photometric: PhotometricParams | None = None,
    progress: Callable[[int, int], None] = _noop,
) -> Iterator[Frame]:
    """Stream the frames of a run, one at a time (nothing but the current frame is held).

    Parameters
    ----------
    store, camera
        The store and the robot's camera.
    poses_true
        ``(N, 3)`` true robot poses ``(x, y, yaw)`` (map metres, radians) at the frame times.
    stamps
        ``(N,)`` frame timestamps (s).
    rng
        Seed or generator of the exposure walk and the sensor noise.
    speeds, yaw_rates
        ``(N,)`` robot speed (m/s) and yaw rate (rad/s) at each frame; by default differentiated from the poses.
    params, photometric
        Scene and photometric parameters.
    progress
        Called as ``progress(done, total)`` after each frame.

    Yields
    ------
    Frame
        ``Frame(index, stamp, image)`` with ``image`` ``(H, W, 3) uint8`` BGR.
    """
    p = np.asarray(poses_true, dtype=np.float64).reshape(-1, 3)
    t = np.asarray(stamps, dtype=np.float64).reshape(-1)
    if len(t) != len(p):
        raise ConfigError(f"render_run: {len(p)} poses but {len(t)} stamps")
    v_est, w_est = motion_from_poses(p, t)
    v = v_est if speeds is None else np.asarray(speeds, dtype=np.float64).reshape(-1)
    w = w_est if yaw_rates is None else np.asarray(yaw_rates, dtype=np.float64).reshape(-1)
    renderer = FrameRenderer(store, camera, params, photometric)
    gen = np.random.default_rng(rng)
    walk_rng, noise_rng = gen.spawn(2)
    gains = exposure_walk(renderer.photometric, walk_rng)
    for k in range(len(p)):
        pose = Pose2D(float(p[k, 0]), float(p[k, 1]), float(wrap_angle(p[k, 2])))
        image = renderer.render(pose, noise_rng, float(v[k]), float(w[k]), next(gains))
        yield Frame(k, float(t[k]), image)
        progress(k + 1, len(p))
    log.info("rendered %d frames", len(p))
