"""Recognition over the frames of a run, in parallel, with memory flat in the length of the video.

The main process reads frames one at a time and hands each to a pool of worker processes that hold the
template library; at most ``2 x workers`` frames are in flight, and results come back in frame order.
"""

from __future__ import annotations

import logging
from collections import deque
from collections.abc import Iterable, Iterator
from concurrent.futures import Future
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import numpy.typing as npt

from ..errors import WorkerError
from ..recognition.cache import load_library
from ..recognition.detect import recognize_frame
from ..recognition.library import TemplateLibrary
from ..recognition.params import RecognitionParams
from ..recognition.records import Detection, Timings
from ..workers import worker_pool

log = logging.getLogger(__name__)


@dataclass(frozen=True, slots=True)
class FrameResult:
    """The detections of one frame, and the seconds each recognition stage took on it."""

    index: int
    detections: tuple[Detection, ...]
    timings: Timings | None = None


_WORKER: dict[str, Any] = {}


def _init_worker(library_file: str | None, library: TemplateLibrary | None, params: RecognitionParams) -> None:
    # each worker reads the library file the parent built (or gets the library itself when it is not cached):
    # the library, not the recipe to rebuild it, so worker and parent cannot disagree on its settings
    cv2.setNumThreads(1)
    _WORKER["library"] = load_library(Path(library_file)) if library_file else library
    _WORKER["params"] = params


def _work(index: int, image: npt.NDArray[np.uint8]) -> FrameResult:
    return _recognized(index, image, _WORKER["library"], _WORKER["params"])


def _recognized(
    index: int, image: npt.NDArray[np.uint8], library: TemplateLibrary, params: RecognitionParams
) -> FrameResult:
    res = recognize_frame(image, library, params)
    return FrameResult(index, tuple(res.detections), res.timings)


def recognize_frames(
    frames: Iterable[tuple[int, npt.NDArray[np.uint8]]],
    *,
    catalog_root: Path,
    library: TemplateLibrary,
    params: RecognitionParams,
    pixels_per_metre: float | None,
    workers: int = 1,
) -> Iterator[FrameResult]:
    """Recognize ``(index, image)`` frames, yielding results in input order.

    Parameters
    ----------
    frames
        A stream of frames; it is consumed lazily.
    catalog_root, library, params, pixels_per_metre
        The catalog and its library; workers read the library's cache file (or receive the library when it
        has none), and recognise with ``params`` (checked against the library's own settings).
    workers
        Worker processes; 1 runs in this process.
    """
    if workers <= 1:
        for index, image in frames:
            yield _recognized(index, image, library, params)
        return
    # workers ignore Ctrl-C, die with this process and are killed at once if anything here raises (an
    # interruption included), so stopping never waits for the frames in flight (retailmap.workers)
    with worker_pool(
        workers,
        _init_worker,
        (
            str(library.cache_file) if library.cache_file is not None else None,
            None if library.cache_file is not None else library,
            params,
        ),
    ) as pool:
        pending: deque[Future[FrameResult]] = deque()
        for index, image in frames:
            pending.append(pool.submit(_work, index, image))
            while len(pending) >= 2 * workers:
                yield _result(pending.popleft())
        while pending:
            yield _result(pending.popleft())


def _result(future: Future[FrameResult]) -> FrameResult:
    try:
        return future.result()
    except BrokenProcessPool:
        raise WorkerError("a recognition worker process died (killed, or out of memory: try fewer --workers)") from None
