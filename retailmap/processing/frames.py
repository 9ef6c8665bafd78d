"""Recognition over the frames of a run, in parallel, with memory flat in the length of the video.

The main process reads frames one at a time and hands each to a pool of workers; at most ``2 x workers``
frames are in flight, and results come back in frame order. Workers are either processes that each load the
template library and its index (``pool="processes"``), or threads of this process that share one copy
(``pool="threads"``): dense SIFT (OpenCV) and the HNSW search (hnswlib) release the GIL, so threads run them
in parallel, and a 1,000-product library and index are held once instead of once per worker (2 workers on the
large store's catalog: 1.26 GB in all against 3.01 GB; ``benchmarks/bench_pool_memory.py``).
"""

from __future__ import annotations

import logging
from collections import deque
from collections.abc import Iterable, Iterator
from concurrent.futures import Future, ThreadPoolExecutor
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
from ..recognition.nbnn import shared_index
from ..recognition.nn import hnsw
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
    hnsw.set_query_threads(1)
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
    pool: str = "processes",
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
        Workers; 1 runs in this process (in its own thread).
    pool
        ``"processes"`` (each worker loads the library) or ``"threads"`` (one library and index, shared).
    """
    if workers <= 1:
        for index, image in frames:
            yield _recognized(index, image, library, params)
        return
    if pool == "threads":
        yield from _threaded(frames, library, params, workers)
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
    ) as procs:
        pending: deque[Future[FrameResult]] = deque()
        for index, image in frames:
            pending.append(procs.submit(_work, index, image))
            while len(pending) >= 2 * workers:
                yield _result(pending.popleft())
        while pending:
            yield _result(pending.popleft())


def _threaded(
    frames: Iterable[tuple[int, npt.NDArray[np.uint8]]],
    library: TemplateLibrary,
    params: RecognitionParams,
    workers: int,
) -> Iterator[FrameResult]:
    """Recognize on ``workers`` threads sharing ``library`` and its index, one core each.

    The index is loaded before the threads start (they would race to load it); OpenCV and hnswlib are held to
    one thread per call for the pool's lifetime, as in the worker processes, so ``workers`` threads use
    ``workers`` cores. On an exception (Ctrl-C included) frames not yet started are cancelled; the ones running
    finish (a fraction of a second each) before the exception goes on.
    """
    shared_index(library, params)
    cv_threads = cv2.getNumThreads()
    cv2.setNumThreads(1)
    hnsw.set_query_threads(1)
    ex = ThreadPoolExecutor(workers, thread_name_prefix="recognition")
    try:
        pending: deque[Future[FrameResult]] = deque()
        for index, image in frames:
            pending.append(ex.submit(_recognized, index, image, library, params))
            while len(pending) >= 2 * workers:
                yield pending.popleft().result()
        while pending:
            yield pending.popleft().result()
    finally:
        ex.shutdown(wait=True, cancel_futures=True)
        cv2.setNumThreads(cv_threads)
        hnsw.set_query_threads(-1)


def _result(future: Future[FrameResult]) -> FrameResult:
    try:
        return future.result()
    except BrokenProcessPool:
        raise WorkerError("a recognition worker process died (killed, or out of memory: try fewer --workers)") from None
