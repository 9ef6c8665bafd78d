"""Frame selection: recognize only the frames a shelf stretch needs, spare the ones that would see it again.

At 0.5 m/s and 4 frames/s the camera moves 12.5 cm between frames while each frame sees about 0.6 m of the
shelf, so every product is in view for about five frames. Recognizing all of them costs five times the work
of seeing every product once. :func:`select_frames` recognizes frames at most ``1 / min_views`` of a
footprint apart, so every stretch of a side falls in about ``min_views`` recognized frames, and any frame that
is the last to see a stretch no recognized frame has seen; the others are passed on as :class:`SparedFrame`:
usable (they count for coverage and ``filmed_fraction``), but not recognized.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ..camera import CameraModel
from ..mapping.projection import ProjectionParams, project_pixels
from .admission import AdmittedFrame, FrameRecord, SkippedFrame, SparedFrame

#: Length of the bins in which each side's recognized views are counted (metres along the side).
BIN_M = 0.05


@dataclass(frozen=True, slots=True)
class Footprint:
    """The stretch of one side a frame's detections can come from: ``[start_m, end_m]`` along ``side_id``."""

    side_id: int
    start_m: float
    end_m: float


def footprint(
    camera: CameraModel, frame: AdmittedFrame, edge_margin_frac: float, projection: ProjectionParams
) -> Footprint | None:
    """Where the recognized part of ``frame`` meets its side's face, at the middle image row.

    The recognized part is the frame (a far frame's central ``1 / scale`` window) less ``edge_margin_frac`` of
    its width at each edge, where detections are dropped. ``None`` when an edge ray misses the face plane.
    """
    w = camera.width
    cw = w / max(frame.scale, 1.0)
    x0 = 0.5 * (w - cw)
    xs = (x0 + edge_margin_frac * cw, x0 + (1.0 - edge_margin_frac) * cw)
    y = 0.5 * (camera.height - 1)
    _, along, _, _ = project_pixels(camera, frame.pose, frame.view, [[xs[0], y], [xs[1], y]], projection)
    if not np.isfinite(along).all():
        return None
    a, b = sorted(float(v) for v in along)
    length = frame.view.side.face_length
    return Footprint(frame.view.side.id, max(a, 0.0), min(b, length))


def _added(fp: Footprint, prev: Footprint) -> float:
    """Metres of ``fp`` outside ``prev`` (same side)."""
    overlap = max(0.0, min(fp.end_m, prev.end_m) - max(fp.start_m, prev.start_m))
    return (fp.end_m - fp.start_m) - overlap


class _ViewCounts:
    """Recognized views per :data:`BIN_M` bin of every side."""

    def __init__(self) -> None:
        self._counts: dict[int, npt.NDArray[np.int64]] = {}

    def bins(self, fp: Footprint) -> npt.NDArray[np.int64]:
        """Indices of the bins whose centres lie in ``fp``."""
        first = math.ceil(fp.start_m / BIN_M - 0.5)
        last = math.floor(fp.end_m / BIN_M - 0.5)
        return np.arange(max(first, 0), last + 1, dtype=np.int64)

    def counts(self, side_id: int, bins: npt.NDArray[np.int64]) -> npt.NDArray[np.int64]:
        c = self._counts.get(side_id)
        if c is None or not len(bins):
            return np.zeros(len(bins), np.int64)
        inside = bins < len(c)
        out = np.zeros(len(bins), np.int64)
        out[inside] = c[bins[inside]]
        return out

    def add(self, fp: Footprint) -> None:
        bins = self.bins(fp)
        if not len(bins):
            return
        c = self._counts.get(fp.side_id, np.zeros(0, np.int64))
        if len(c) <= bins[-1]:
            c = np.concatenate([c, np.zeros(int(bins[-1]) + 1 - len(c), np.int64)])
        c[bins] += 1
        self._counts[fp.side_id] = c


def select_frames(
    records: Iterable[FrameRecord],
    camera: CameraModel,
    *,
    min_views: float,
    edge_margin_frac: float,
    projection: ProjectionParams,
) -> Iterator[AdmittedFrame | SkippedFrame | SparedFrame]:
    """Pass on the admitted frames to recognize; spare the others; skipped frames pass through; order kept.

    Parameters
    ----------
    records
        :func:`~retailmap.processing.admission.admit_frames`'s stream.
    camera
        The upload's camera.
    min_views
        Recognized views wanted of every stretch of a side (fractions allowed: 1.5 puts recognized frames
        at most 2 / 3 of a footprint apart); 0 recognizes every admitted frame.
    edge_margin_frac, projection
        As for placing detections: the footprint excludes the image edges whose detections are dropped.

    Notes
    -----
    Each admitted frame A waits for the next one, B. A is recognized when any of three rules says so:

    1. *New side*: no recognized frame has looked at A's side since another side was in view.
    2. *Stride*: with A spared, B's footprint would add more than ``w / min_views`` metres (w: B's footprint
       width) to the last recognized frame's. So recognized frames on a straight drive are at most
       ``w / min_views`` apart and every stretch lies in at least ``floor(min_views)`` of their footprints; a
       product of width d lies whole inside one of them when ``w / min_views <= w - d``.
    3. *Last chance*: the stretch A sees and B no longer does (A's footprint less B's; all of it when B looks
       at another side or A is the last frame) has a :data:`BIN_M` bin no recognized frame has seen yet. This
       closes the ends of the sides, turns and changes of speed.

    Every other admitted frame is spared. A frame whose footprint cannot be computed is always recognized.
    """
    views = _ViewCounts()
    last: list[Footprint] = []  # the last recognized frame's footprint
    pending: tuple[AdmittedFrame, Footprint | None] | None = None
    held: list[SkippedFrame] = []  # skipped frames after the pending one, held to keep frame order

    def decide(nxt: Footprint | None) -> AdmittedFrame | SparedFrame:
        assert pending is not None
        frame, fp = pending
        if fp is None or min_views <= 0:
            return frame
        prev = last[0] if last and last[0].side_id == fp.side_id else None
        keep = prev is None
        if prev is not None and nxt is not None and nxt.side_id == fp.side_id:
            keep = _added(nxt, prev) > (nxt.end_m - nxt.start_m) / min_views + 1e-9
        if not keep:
            bins = views.bins(fp)
            if nxt is not None and nxt.side_id == fp.side_id:
                centres = (bins + 0.5) * BIN_M
                bins = bins[(centres < nxt.start_m) | (centres > nxt.end_m)]
            keep = len(bins) > 0 and int(views.counts(fp.side_id, bins).min()) == 0
        if keep:
            views.add(fp)
            last[:] = [fp]
            return frame
        return SparedFrame(frame.index, frame.pose, frame.view)

    for rec in records:
        if isinstance(rec, SkippedFrame):
            if pending is None:
                yield rec
            else:
                held.append(rec)
            continue
        fp = footprint(camera, rec, edge_margin_frac, projection) if min_views > 0 else None
        if pending is not None:
            yield decide(fp)
            yield from held
            held.clear()
        pending = (rec, fp)
    if pending is not None:
        yield decide(None)
        yield from held
