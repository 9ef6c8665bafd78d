"""Frame admission and rescaling: which frames of a run are recognized, at what scale, and why the others are not.

Two stages of the processing job, each a generator over typed records in frame order:

1. :func:`admit_frames` streams every frame of the upload as an :class:`AdmittedFrame` (its pose at the frame's
   time, the shelf side it looks at, the factor that brings its products to the library's scale) or a
   :class:`SkippedFrame` with the reason (:data:`SKIP_REASONS`); between 1 and 2,
   :func:`~retailmap.processing.selection.select_frames` may turn admitted frames whose shelf stretch enough
   others see into :class:`SparedFrame` (used, not recognized).
2. :func:`rescale_frames` turns each admitted frame into a :class:`ScaledFrame`: the image recognition sees and
   the window that maps its detections back to frame pixels.
3. :func:`recognize_in_order` sends the scaled images through a recognizer (e.g.
   :func:`~retailmap.processing.frames.recognize_frames`, parallel) and yields each frame's
   :class:`RecognizedFrame` (or the skipped / spared record), still in frame order.

Nothing is counted here; the job counts the records it receives.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ..errors import RetailmapError
from ..geometry import Pose2D, transform_points
from ..mapping.projection import FrameView, ProjectionParams, view_depth, view_of_frame
from ..recognition.records import Detection, Timings
from ..recognition.rescale import ScaleWindow, to_library_scale
from ..shelves.records import ShelfSide
from ..upload.ingest import IngestParams, iter_frames
from ..upload.records import Upload
from .frames import FrameResult

Image = npt.NDArray[np.uint8]

#: Every reason a frame is skipped, in the order they are checked. From the upload (:mod:`~retailmap.upload.ingest`):
#: ``outside_pose_span``, ``pose_gap``, ``no_range``, ``blurred``; from the view
#: (:func:`~retailmap.mapping.projection.view_of_frame`): ``no_side``, ``no_range``, ``occluded``; from the scale:
#: ``off_scale`` (the face too far or too near for the library's scale).
SKIP_REASONS = ("outside_pose_span", "pose_gap", "no_range", "blurred", "no_side", "occluded", "off_scale")


@dataclass(frozen=True, slots=True, eq=False)
class AdmittedFrame:
    """A frame to recognize: the image as filmed, where the robot was, what it looked at.

    Attributes
    ----------
    index
        Frame index in the upload.
    image
        ``(H, W, 3)`` uint8 frame as filmed.
    pose
        Robot pose at the frame's time (map frame).
    view
        The shelf side in view and its face plane.
    scale
        Resize factor that brings the products to the library's scale (depth / shelf offset; 1 = as filmed).
    """

    index: int
    image: Image
    pose: Pose2D
    view: FrameView
    scale: float


@dataclass(frozen=True, slots=True)
class SkippedFrame:
    """A frame that is not recognized, and why (one of :data:`SKIP_REASONS`)."""

    index: int
    reason: str


@dataclass(frozen=True, slots=True, eq=False)
class SparedFrame:
    """A usable frame that is not recognized: enough recognized frames see its stretch of shelf.

    Made by :func:`~retailmap.processing.selection.select_frames`; it still counts as used, for coverage too.
    """

    index: int
    pose: Pose2D
    view: FrameView


@dataclass(frozen=True, slots=True, eq=False)
class ScaledFrame:
    """An admitted frame brought to the library's scale: what recognition sees.

    Attributes
    ----------
    index, pose, view
        As in :class:`AdmittedFrame`.
    image
        The image to recognize (resized, or a central window enlarged).
    window
        Maps the image's detections back to frame pixels (:meth:`ScaleWindow.unscale`).
    """

    index: int
    pose: Pose2D
    view: FrameView
    image: Image
    window: ScaleWindow


@dataclass(frozen=True, slots=True, eq=False)
class RecognizedFrame:
    """A scaled frame and its detections (in the pixels of ``frame.image``, see ``frame.window``)."""

    frame: ScaledFrame
    detections: tuple[Detection, ...]
    timings: Timings | None = None
    """Seconds per recognition stage on this frame, when the recognizer measured them."""


FrameRecord = AdmittedFrame | SkippedFrame
"""What :func:`admit_frames` yields."""

#: ``recognizer(frames)`` recognizes a stream of ``(index, image)`` and yields results in input order, each with
#: ``.index`` and ``.detections`` (:func:`~retailmap.processing.frames.recognize_frames` with its settings bound).
Recognizer = Callable[[Iterable[tuple[int, Image]]], Iterable[FrameResult]]


def scale_factor(ratio: float, rescale_tolerance: float, max_rescale: float) -> float | None:
    """Resize factor for a frame whose face lies at ``ratio`` x the shelf offset.

    Parameters
    ----------
    ratio
        Face depth along the optical axis / the shelf offset the library was built for.
    rescale_tolerance
        Ratios within this fraction of 1 are used as filmed (factor 1).
    max_rescale
        Larger ratios (or smaller than its inverse) are off scale.

    Returns
    -------
    float or None
        The factor, or ``None`` when the frame is off scale (and skipped).
    """
    if not math.isfinite(ratio) or ratio > max_rescale or ratio < 1.0 / max_rescale:
        return None
    return 1.0 if abs(ratio - 1.0) <= rescale_tolerance else ratio


def admit_frames(
    upload: Upload,
    sides: Sequence[ShelfSide],
    offset_m: float,
    *,
    ingest: IngestParams,
    projection: ProjectionParams,
    rescale_tolerance: float,
    max_rescale: float,
) -> Iterator[FrameRecord]:
    """Stream every frame of ``upload`` as admitted or skipped, in frame order.

    Parameters
    ----------
    upload
        The run.
    sides
        The store's shelf sides (map metres).
    offset_m
        The shelf offset the template library's scale was chosen for.
    ingest, projection
        Pose / range / blur checks and the view's tolerances.
    rescale_tolerance, max_rescale
        See :func:`scale_factor`.

    Yields
    ------
    AdmittedFrame or SkippedFrame
        One record per frame of the upload.
    """
    camera = upload.camera
    laser_on_base = np.array([upload.scans.mount.x, upload.scans.mount.y])
    for item in iter_frames(upload, params=ingest):
        index = item.frame.index
        if item.skip is not None or item.pose is None:
            yield SkippedFrame(index, item.skip.value if item.skip is not None else "outside_pose_span")
            continue
        laser_xy = transform_points(item.pose, laser_on_base)
        view, why = view_of_frame(camera, item.pose, sides, item.range_m, laser_xy, projection)
        if view is None:
            yield SkippedFrame(index, why)
            continue
        factor = scale_factor(view_depth(camera, item.pose, view) / offset_m, rescale_tolerance, max_rescale)
        if factor is None:
            yield SkippedFrame(index, "off_scale")
            continue
        yield AdmittedFrame(index, item.frame.image, item.pose, view, factor)


def rescale_frames(
    records: Iterable[FrameRecord | SparedFrame],
) -> Iterator[ScaledFrame | SkippedFrame | SparedFrame]:
    """Bring every admitted frame to the library's scale (:func:`~retailmap.recognition.rescale.to_library_scale`).

    Skipped and spared frames pass through unchanged, so the stream stays in frame order.
    """
    for rec in records:
        if isinstance(rec, SkippedFrame | SparedFrame):
            yield rec
            continue
        image, window = to_library_scale(rec.image, rec.scale)
        yield ScaledFrame(rec.index, rec.pose, rec.view, image, window)


def recognize_in_order(
    records: Iterable[ScaledFrame | SkippedFrame | SparedFrame], recognizer: Recognizer
) -> Iterator[RecognizedFrame | SkippedFrame | SparedFrame]:
    """Recognize the scaled frames of a stream, passing skipped and spared frames through, all in frame order.

    The stream is consumed lazily: the recognizer holds only the frames it has in flight.
    """
    waiting: deque[ScaledFrame | SkippedFrame | SparedFrame] = deque()

    def images() -> Iterator[tuple[int, Image]]:
        for rec in records:
            waiting.append(rec)
            if isinstance(rec, ScaledFrame):
                yield rec.index, rec.image

    for result in recognizer(images()):
        rec = waiting.popleft()
        while not isinstance(rec, ScaledFrame):
            yield rec
            rec = waiting.popleft()
        if rec.index != result.index:
            raise RetailmapError(f"recognizer returned frame {result.index} where frame {rec.index} was due")
        yield RecognizedFrame(rec, result.detections, result.timings)
    for rec in waiting:  # skipped and spared frames after the last recognized one
        if isinstance(rec, ScaledFrame):
            raise RetailmapError(f"recognizer returned no result for frame {rec.index}")
        yield rec
