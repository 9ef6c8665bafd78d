"""Recognition over the frames of a run, in parallel, with memory flat in the length of the video.

The main process reads frames one at a time and hands each to a pool of worker processes that hold the
template library; at most ``2 x workers`` frames are in flight, and results come back in frame order.
"""

from __future__ import annotations

import logging
import multiprocessing
from collections import deque
from collections.abc import Iterable, Iterator
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import numpy.typing as npt

from .recognition.cache import load_library
from .recognition.detect import recognize
from .recognition.library import TemplateLibrary
from .recognition.params import RecognitionParams
from .recognition.records import Detection

log = logging.getLogger(__name__)


@dataclass(frozen=True, slots=True)
class FrameResult:
    """The detections of one frame."""

    index: int
    detections: tuple[Detection, ...]


_WORKER: dict[str, Any] = {}


def _init_worker(library_file: str | None, library: TemplateLibrary | None, params: RecognitionParams) -> None:
    # each worker reads the library file the parent built (or gets the library itself when it is not cached):
    # the library, not the recipe to rebuild it, so worker and parent cannot disagree on its settings
    cv2.setNumThreads(1)
    _WORKER["library"] = load_library(Path(library_file)) if library_file else library
    _WORKER["params"] = params


def _work(index: int, image: npt.NDArray[np.uint8]) -> FrameResult:
    return FrameResult(index, tuple(recognize(image, _WORKER["library"], _WORKER["params"])))


def recognise_frames(
    frames: Iterable[tuple[int, npt.NDArray[np.uint8]]],
    *,
    catalog_root: Path,
    library: TemplateLibrary,
    params: RecognitionParams,
    pixels_per_metre: float | None,
    workers: int = 1,
) -> Iterator[FrameResult]:
    """Recognise ``(index, image)`` frames, yielding results in input order.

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
            yield FrameResult(index, tuple(recognize(image, library, params)))
        return
    # spawn, not fork: the parent holds OpenMP / OpenCV thread pools (faiss, SIFT) that a forked child inherits
    # locked, which deadlocks the worker's first library call
    with ProcessPoolExecutor(
        max_workers=workers,
        mp_context=multiprocessing.get_context("spawn"),
        initializer=_init_worker,
        initargs=(
            str(library.cache_file) if library.cache_file is not None else None,
            None if library.cache_file is not None else library,
            params,
        ),
    ) as pool:
        pending: deque[Future[FrameResult]] = deque()
        for index, image in frames:
            pending.append(pool.submit(_work, index, image))
            while len(pending) >= 2 * workers:
                yield pending.popleft().result()
        while pending:
            yield pending.popleft().result()
