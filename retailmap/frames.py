"""Recognition over the frames of a run, in parallel, with memory flat in the length of the video.

The main process reads frames one at a time and hands each to a pool of worker processes that hold the
template library; at most ``2 x workers`` frames are in flight, and results come back in frame order.
"""

from __future__ import annotations

import logging
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import numpy.typing as npt

from .catalog import load_catalog
from .recognition.detect import recognize
from .recognition.library import TemplateLibrary, build_library
from .recognition.params import RecognitionParams
from .recognition.records import Detection

log = logging.getLogger(__name__)


@dataclass(frozen=True, slots=True)
class FrameResult:
    """What recognising one frame gave: its detections, or why it was skipped (``blurred``)."""

    index: int
    detections: tuple[Detection, ...]
    skipped: str = ""
    sharpness: float = 0.0


def sharpness(image: npt.NDArray[np.uint8]) -> float:
    """Variance of the Laplacian of the grey image at half size: low for blurred frames."""
    grey = image if image.ndim == 2 else cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
    small = cv2.resize(grey, (grey.shape[1] // 2, grey.shape[0] // 2), interpolation=cv2.INTER_AREA)
    return float(cv2.Laplacian(small, cv2.CV_64F).var())


def recognise_one(
    index: int, image: npt.NDArray[np.uint8], library: TemplateLibrary, params: RecognitionParams, min_sharpness: float
) -> FrameResult:
    """Recognise one frame unless it is too blurred to be worth it."""
    sharp = sharpness(image)
    if sharp < min_sharpness:
        return FrameResult(index, (), "blurred", sharp)
    return FrameResult(index, tuple(recognize(image, library, params)), "", sharp)


_WORKER: dict[str, Any] = {}


def _init_worker(catalog_root: str, params: RecognitionParams, ppm: float | None, min_sharpness: float) -> None:
    # each worker loads the library from the cache the parent built, so nothing large is pickled per frame
    cv2.setNumThreads(1)
    _WORKER["library"] = build_library(load_catalog(catalog_root), params, pixels_per_metre=ppm)
    _WORKER["params"] = params
    _WORKER["min_sharpness"] = min_sharpness


def _work(index: int, image: npt.NDArray[np.uint8]) -> FrameResult:
    return recognise_one(index, image, _WORKER["library"], _WORKER["params"], _WORKER["min_sharpness"])


def recognise_frames(
    frames: Iterable[tuple[int, npt.NDArray[np.uint8]]],
    *,
    catalog_root: Path,
    library: TemplateLibrary,
    params: RecognitionParams,
    pixels_per_metre: float | None,
    min_sharpness: float,
    workers: int = 1,
) -> Iterator[FrameResult]:
    """Recognise ``(index, image)`` frames, yielding results in input order.

    Parameters
    ----------
    frames
        A stream of frames; it is consumed lazily.
    catalog_root, library, params, pixels_per_metre
        The catalog and its library (already built and cached, so workers load it instead of rebuilding).
    min_sharpness
        Frames whose :func:`sharpness` is lower are skipped as ``blurred``.
    workers
        Worker processes; 1 runs in this process.
    """
    if workers <= 1:
        for index, image in frames:
            yield recognise_one(index, image, library, params, min_sharpness)
        return
    with ProcessPoolExecutor(
        max_workers=workers,
        initializer=_init_worker,
        initargs=(str(catalog_root), params, pixels_per_metre, min_sharpness),
    ) as pool:
        pending: deque[Future[FrameResult]] = deque()
        for index, image in frames:
            pending.append(pool.submit(_work, index, image))
            while len(pending) >= 2 * workers:
                yield pending.popleft().result()
        while pending:
            yield pending.popleft().result()


ProgressFn = Callable[[int, int], None]
