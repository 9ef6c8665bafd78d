"""Placing the detections of a run's recognized frames on their sides, and counting its frames."""

from __future__ import annotations

import dataclasses
from collections import Counter
from collections.abc import Callable, Iterable

from ..catalog import Catalog
from ..documents.report import FrameCounts
from ..mapping.placement import place_detections
from ..mapping.virtual_map import PlacedDetection
from ..upload.records import Upload
from .admission import RecognizedFrame, SkippedFrame, SparedFrame
from .params import StageParams
from .stage_clock import StageClock

#: Called as ``progress(frames_done, frames_total)``.
FrameProgress = Callable[[int, int], None]

#: The :class:`~retailmap.recognition.records.Timings` fields, as named in ``report.json``'s ``stages_s``.
_RECOGNITION_STAGES = ("sift", "search", "voting", "verification")


def place_frames(
    records: Iterable[RecognizedFrame | SkippedFrame | SparedFrame],
    upload: Upload,
    catalog: Catalog,
    p: StageParams,
    progress: FrameProgress,
    clock: StageClock,
) -> tuple[list[PlacedDetection], FrameCounts, list[tuple[tuple[float, float, float], int]]]:
    """Place the detections of every recognized frame on its side; count the frames used, skipped, rescaled.

    Also returns each used frame's pose ``(x, y, yaw)`` and the id of the side it looked at (for coverage).
    The recognition stages' seconds of every frame and the placement's own go to ``clock``.
    """
    index = {prod.id: i for i, prod in enumerate(catalog.products)}
    placed: list[PlacedDetection] = []
    used_views: list[tuple[tuple[float, float, float], int]] = []
    skipped: Counter[str] = Counter()
    used = rescaled = recognized = 0
    for rec in records:
        if isinstance(rec, SkippedFrame):
            skipped[rec.reason] += 1
            progress(rec.index + 1, upload.frame_count)
            continue
        used += 1
        if isinstance(rec, SparedFrame):
            used_views.append(((rec.pose.x, rec.pose.y, rec.pose.yaw), rec.view.side.id))
            progress(rec.index + 1, upload.frame_count)
            continue
        f = rec.frame
        recognized += 1
        used_views.append(((f.pose.x, f.pose.y, f.pose.yaw), f.view.side.id))
        rescaled += f.window.factor != 1.0
        if rec.timings is not None:
            for stage, seconds in zip(_RECOGNITION_STAGES, dataclasses.astuple(rec.timings), strict=True):
                clock.add(stage, seconds)
        with clock.stage("placement"):
            dets = f.window.unscale(rec.detections, p.process.edge_margin_frac)
            placed.extend(place_detections(dets, upload.camera, f.pose, f.view, f.index, index, p.projection))
        progress(f.index + 1, upload.frame_count)
    counts = FrameCounts(upload.frame_count, used, dict(sorted(skipped.items())), rescaled, recognized)
    return placed, counts, used_views
