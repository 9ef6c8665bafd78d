"""Whether a facing looks empty in a run's own frames: a clear view of its place and the shelf back showing.

A facing the latest run did not recognize is not yet out of stock: the recognizer may have missed it (behind
glass, badly lit, a lookalike), or something may have stood between the camera and the shelf. Out-of-stock
detectors look for positive evidence of emptiness, the plain back of the shelf where packs should be. This
module looks at every frame of the run that shows the facing:

1. **in view**: the facing's inner rectangle (its interval inset by ``inset_m`` at both ends, its height
   range inset by ``level_inset_frac``) lies in front of the camera, at most ``max_view_m`` away, with at
   least ``min_visible_frac`` of it inside the image (that part is measured);
2. **clear**: the laser, in the scan nearest the frame, ends on the shelf face at the facing (its range
   toward the facing's centre is the distance to it within ``range_tolerance_m``): nothing (a box, a
   trolley, a person, the shelving unit itself seen from behind) stands in front of it at laser height;
3. **edges**: the share of the rectangle's pixels where the grey-level gradient (Sobel, after a Gaussian blur
   of ``blur_sigma_px``) exceeds ``edge_threshold``: printed packaging has edges (text, logos, pack
   borders) over much of a facing; a shelf back is a plain painted panel with almost none;
4. **colour**: the rectangle's mean chroma (per pixel the largest less the smallest of its blue, green and
   red levels): a shelf back is neutral, packaging is coloured.

Verdict (:class:`FacingView`): ``empty`` when at least ``min_clear_views`` frames saw it clear, the median
edge share over them is at most ``max_edge_fraction`` and their median chroma at most ``max_chroma``;
``stocked`` when they saw it clear with more edges or colour than that (something is there that the run did
not recognize); ``not_seen`` otherwise (hidden or not filmed whole: a listed "check this", never a gap).

Notes
-----
Frames are placed with the poses the run was processed with (``RUN_DIR/poses.csv``: scan-matched), so the
rectangle lands within the run's position noise (millimetres) of the facing; the inset keeps neighbours'
edges out of it. The edge share is a property of the printed surface at about the shelf offset, not of a
tuned scene: print (text, logos, borders) puts 15-55 % of a pack's pixels on edges, a painted or perforated
back panel under sensor noise under 5 % once blurred (measured on the simulator's tuning store, seed 21: 223
packs at least 15 %, 33 of 37 bare stretches under 5 %; the rest were slivers beside uprights). A plain pack
seen in part can show few edges (seed 54: a green pack whose printed band fell outside the frame, 0.5-1.8 %),
but not the back's lack of colour: a grey panel's chroma is sensor noise, a few grey levels (at most 10.9 over
the 146 emptied facings the memory benchmark found on 37 seeds, behind glass too), while packaging art is
coloured (mean chroma at least 43.6 over 448 simulated packs; that green pack 92-97 in its frames).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import numpy.typing as npt

from ..camera import project_points
from ..config import check
from ..errors import RetailmapError
from ..geometry import Pose2D, transform_points
from ..upload.any_upload import read_upload
from ..upload.records import PoseTrack, Upload
from .run_docs import SideRecord

log = logging.getLogger(__name__)

#: The verdicts of :class:`FacingView`.
VERDICTS = ("empty", "stocked", "not_seen")


@dataclass(frozen=True, slots=True)
class ViewParams:
    """How a facing is looked at in a run's frames (TOML sub-table ``[changes.views]``).

    Attributes
    ----------
    verify
        Look at the frames at all; ``false`` reports every candidate as a gap on the detections alone (runs
        without their upload, tests of the rules), and the report says so.
    min_clear_views
        Frames that must show the facing whole and clear before it is judged.
    max_view_m
        Farthest camera-to-facing distance used (1 m: views up to about 50 degrees off the face's normal at
        the 0.61 m shelf offset, so the print is seen at about the scale the run recognized at).
    inset_m
        The rectangle looked at is the facing's interval shortened by this at both ends (on top of the run's
        gap tolerance), so neighbours' edges stay out of it.
    level_inset_frac
        ... and its level's height range shortened by this fraction at top and bottom (shelf edge, price rail).
    range_tolerance_m
        The laser must reach within this of the shelf face toward the facing (else something is in front).
    blur_sigma_px
        Gaussian blur before the gradient (removes sensor noise, keeps print edges).
    edge_threshold
        Grey levels per pixel (Sobel magnitude / 8) above which a pixel is an edge.
    max_edge_fraction
        A facing whose median edge share over its clear views is at most this is empty (the shelf back)...
    max_chroma
        ... when their median mean chroma (grey levels) is at most this too: a neutral back panel, not a plain
        coloured pack (module notes). A store whose shelf backs are coloured needs it raised.
    min_visible_frac
        At least this share of the rectangle must lie in the image (a wide facing near the image's edge
        still counts; its visible part is measured).
    image_margin_px
        The visible part is taken this far inside the image's border.
    max_incidence_deg
        The camera must see the facing at most this far off the face's normal (the ray to the facing's
        centre against the side's line). Within ``max_view_m`` a camera around a unit's corner sees a side's
        end facings almost edge-on, where the packs' plain side faces and the neighbours' depth fill the
        rectangle (seed 42: a stocked end facing read bare, 1.5 % edges).
    """

    verify: bool = True
    min_clear_views: int = 2
    max_view_m: float = 1.0
    inset_m: float = 0.01
    level_inset_frac: float = 0.15
    range_tolerance_m: float = 0.1
    blur_sigma_px: float = 1.5
    edge_threshold: float = 8.0
    max_edge_fraction: float = 0.05
    max_chroma: float = 25.0
    min_visible_frac: float = 0.6
    image_margin_px: int = 4
    max_incidence_deg: float = 50.0

    def __post_init__(self) -> None:
        check(self.min_clear_views >= 1, "min_clear_views must be >= 1")
        check(self.max_view_m > 0, "max_view_m must be > 0")
        check(self.inset_m >= 0, "inset_m must be >= 0")
        check(0 <= self.level_inset_frac < 0.5, "level_inset_frac must be in [0, 0.5)")
        check(self.range_tolerance_m > 0, "range_tolerance_m must be > 0")
        check(self.blur_sigma_px >= 0, "blur_sigma_px must be >= 0")
        check(self.edge_threshold > 0, "edge_threshold must be > 0")
        check(0 <= self.max_edge_fraction <= 1, "max_edge_fraction must be in [0, 1]")
        check(0 <= self.max_chroma <= 255, "max_chroma must be in [0, 255]")
        check(0 < self.min_visible_frac <= 1, "min_visible_frac must be in (0, 1]")
        check(self.image_margin_px >= 0, "image_margin_px must be >= 0")
        check(0 < self.max_incidence_deg <= 90, "max_incidence_deg must be in (0, 90]")


@dataclass(frozen=True, slots=True)
class Facing:
    """A facing to look at: ``[start_m, end_m]`` (run frame) of ``side`` between heights ``z_min_m, z_max_m``."""

    key: int
    side: SideRecord
    start_m: float
    end_m: float
    z_min_m: float
    z_max_m: float


@dataclass(frozen=True, slots=True)
class FacingView:
    """What the run's frames showed of a facing (module notes): views, the median edge share, the verdict."""

    in_view: int
    clear: int
    edge_fraction: float | None
    verdict: str


def edge_fraction(gray: npt.NDArray[np.uint8], mask: npt.NDArray[np.bool_], params: ViewParams) -> float:
    """Share of the ``mask`` pixels of ``gray`` whose blurred gradient exceeds ``params.edge_threshold``."""
    ys, xs = np.nonzero(mask)
    y0, y1, x0, x1 = ys.min(), ys.max() + 1, xs.min(), xs.max() + 1
    pad = 3 + math.ceil(3 * params.blur_sigma_px)
    ya, xa = max(0, y0 - pad), max(0, x0 - pad)
    crop = gray[ya : y1 + pad, xa : x1 + pad].astype(np.float32)
    if params.blur_sigma_px > 0:
        crop = np.asarray(cv2.GaussianBlur(crop, (0, 0), params.blur_sigma_px), dtype=np.float32)
    gx = cv2.Sobel(crop, cv2.CV_32F, 1, 0, ksize=3)
    gy = cv2.Sobel(crop, cv2.CV_32F, 0, 1, ksize=3)
    mag = np.hypot(gx, gy) / 8.0
    sub = mask[ya : y1 + pad, xa : x1 + pad]
    return float(np.mean(mag[sub] > params.edge_threshold))


def mean_chroma(image: npt.NDArray[np.uint8], mask: npt.NDArray[np.bool_]) -> float:
    """Mean over the ``mask`` pixels of a BGR ``image`` of each pixel's largest less smallest channel level."""
    ys, xs = np.nonzero(mask)
    y0, y1, x0, x1 = ys.min(), ys.max() + 1, xs.min(), xs.max() + 1
    crop = image[y0:y1, x0:x1].astype(np.int16)
    return float(np.mean((crop.max(axis=2) - crop.min(axis=2))[mask[y0:y1, x0:x1]]))


def _corners(f: Facing, params: ViewParams) -> npt.NDArray[np.float64]:
    """The facing's inner rectangle as ``(4, 3)`` map points (on the face line), in drawing order."""
    s = f.side
    a, b = f.start_m + params.inset_m, f.end_m - params.inset_m
    dz = params.level_inset_frac * (f.z_max_m - f.z_min_m)
    z0, z1 = f.z_min_m + dz, f.z_max_m - dz
    pa, pb = np.array(s.point(a)), np.array(s.point(b))
    return np.array([[*pa, z0], [*pb, z0], [*pb, z1], [*pa, z1]], dtype=np.float64)


def _incidence_deg(ray: npt.NDArray[np.float64], line: npt.NDArray[np.float64]) -> float:
    """Angle (degrees) between the camera's ray to a facing and the normal of the side's line (either way)."""
    n = float(np.hypot(*ray) * np.hypot(*line))
    if n == 0:
        return 0.0
    along = abs(float(np.dot(ray, line))) / n  # cosine to the line = sine to the normal
    return math.degrees(math.asin(min(1.0, along)))


def _clear(upload: Upload, stamp: float, pose: Pose2D, target: npt.NDArray[np.float64], tol: float) -> bool:
    """Whether the laser's beam toward ``target`` (``(2,)`` map metres, on the face) ends there, within ``tol``.

    Shorter: something stands in front (or the camera is behind the unit, seeing its other side); longer:
    the beam passes the face (a gap in the shelving, a map error); neither is a clear view of the facing.
    """
    scans = upload.scans
    origin = transform_points(pose, np.array([scans.mount.x, scans.mount.y]))
    d = target - origin
    dist = float(np.hypot(*d))
    angle = math.atan2(d[1], d[0]) - pose.yaw - scans.mount.yaw
    r = scans.range_along(stamp, angle, window=math.radians(0.5), min_valid=1)
    return r is not None and abs(r - dist) <= tol


def look_at_facings(
    upload: Upload, poses: PoseTrack, facings: Sequence[Facing], params: ViewParams | None = None
) -> dict[int, FacingView]:
    """Look at every facing in every frame of ``upload`` (placed with ``poses``) and judge it (module notes)."""
    p = params or ViewParams()
    if not facings:
        return {}
    cam = upload.camera
    corners = {f.key: _corners(f, p) for f in facings}
    centres = {f.key: np.array(f.side.point((f.start_m + f.end_m) / 2)) for f in facings}
    lines = {f.key: np.subtract(f.side.end, f.side.start, dtype=np.float64) for f in facings}
    fractions: dict[int, list[float]] = {f.key: [] for f in facings}
    colours: dict[int, list[float]] = {f.key: [] for f in facings}
    in_view = dict.fromkeys(corners, 0)
    keys = list(corners)
    xy = np.array([centres[k] for k in keys])  # (N, 2): the frames' distance prefilter, vectorized
    for frame in upload.frames():
        pose = poses.interpolate(frame.stamp)
        if pose is None:
            continue
        _rot, centre = cam.optical_in_map(pose)
        gray: npt.NDArray[np.uint8] | None = None
        h, w = frame.image.shape[:2]
        m = p.image_margin_px
        near = np.flatnonzero(np.hypot(xy[:, 0] - centre[0], xy[:, 1] - centre[1]) <= p.max_view_m)
        for key in (keys[i] for i in near):
            pts = corners[key]
            ray = centres[key] - centre[:2]
            if float(np.hypot(*ray)) > p.max_view_m or _incidence_deg(ray, lines[key]) > p.max_incidence_deg:
                continue
            px, _ok = project_points(cam, pose, pts)
            if not bool(np.all(np.isfinite(px))) or np.abs(px).max() > 4 * (w + h):
                continue  # behind the camera, or far outside the view
            quad = np.round(px).astype(np.int32)
            area = abs(float(cv2.contourArea(quad.astype(np.float32))))
            mask = np.zeros((h, w), np.uint8)
            cv2.fillConvexPoly(mask, quad, 1)
            if m:
                mask[:m], mask[-m:], mask[:, :m], mask[:, -m:] = 0, 0, 0, 0
            inside = float(mask.sum())
            if area < 16 or inside < p.min_visible_frac * area:
                continue
            in_view[key] += 1
            if not _clear(upload, frame.stamp, pose, centres[key], p.range_tolerance_m):
                continue
            if gray is None:
                gray = np.asarray(cv2.cvtColor(frame.image, cv2.COLOR_BGR2GRAY), dtype=np.uint8)
            sel = mask.astype(bool)
            fractions[key].append(edge_fraction(gray, sel, p))
            colours[key].append(mean_chroma(frame.image, sel))
    out = {}
    for key in corners:
        fr = fractions[key]
        if len(fr) < p.min_clear_views:
            out[key] = FacingView(in_view[key], len(fr), float(np.median(fr)) if fr else None, "not_seen")
            continue
        med = float(np.median(fr))
        bare = med <= p.max_edge_fraction and float(np.median(colours[key])) <= p.max_chroma
        out[key] = FacingView(in_view[key], len(fr), med, "empty" if bare else "stocked")
    return out


def read_processed_poses(path: Path) -> PoseTrack:
    """The poses a run was processed with (``RUN_DIR/poses.csv``: ``timestamp,x,y,yaw``)."""
    try:
        rows = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
        return PoseTrack(np.ascontiguousarray(rows[:, 0]), np.ascontiguousarray(rows[:, 1:4]))
    except (OSError, ValueError, IndexError) as exc:
        raise RetailmapError(f"{path}: poses not readable ({exc})") from None


def open_run_views(run_dir: Path, upload_path: Path | None) -> tuple[Upload, PoseTrack] | str:
    """The run's upload and processed poses, or why they cannot be looked at (a warning line)."""
    if upload_path is None:
        return f"{run_dir}: report.json names no upload"
    if not upload_path.exists():
        return f"{upload_path}: the run's upload is gone"
    try:
        upload = read_upload(upload_path)
        poses = read_processed_poses(run_dir / "poses.csv") if (run_dir / "poses.csv").exists() else upload.poses
    except RetailmapError as exc:
        return str(exc)
    return upload, poses
