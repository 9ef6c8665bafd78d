"""Running one job: the worker-side function, and the executors it runs on (process pool or Dask).

:func:`process_job` is a plain top-level function of a picklable :class:`JobSpec`, so the same call runs in a
local :class:`concurrent.futures.ProcessPoolExecutor` or on a Dask ``distributed`` worker: the dispatcher does not
know which (:func:`make_executor`). A fleet scales by adding Dask workers; they must see the service's data
folder at the same path (a shared filesystem), since uploads and RUN_DIRs live there.

Progress goes to ``progress.json`` in the job's folder (written atomically, at most a few times a second), not
to the database, so remote workers never hold database locks. It has a phase: :data:`PHASE_UNPACKING` (a bundle
tar), :data:`PHASE_LOADING` (everything before the first frame: reading the upload, scan matching, the shelves
and, usually the longest, building or loading the template library), then :data:`PHASE_FRAMES` with frames
done / total.
"""

from __future__ import annotations

import contextlib
import ctypes
import json
import logging
import multiprocessing
import os
import signal
import sys
import time
from collections.abc import Callable
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

from ..errors import RetailmapError
from .uploads import safe_extract

log = logging.getLogger(__name__)

#: Most bytes a bundle tar may unpack to (50 GB): a bound against archive bombs.
MAX_UNPACKED_BYTES = 50 * 1024**3

PHASE_UNPACKING = "unpacking upload"
PHASE_LOADING = "loading library"
PHASE_FRAMES = "frames"


@dataclass(frozen=True, slots=True)
class JobSpec:
    """Everything a worker needs for one job (absolute paths; the worker reads nothing else)."""

    job_id: str
    upload: Path
    kind: str
    map_yaml: Path
    catalog: Path
    folder: Path

    @property
    def run_dir(self) -> Path:
        """Where the job's RUN_DIR is written."""
        return self.folder / "run"

    @property
    def progress_file(self) -> Path:
        """Where the worker reports frames done / total."""
        return self.folder / "progress.json"


@dataclass(frozen=True, slots=True)
class JobOutcome:
    """What a worker sends back: ``error`` is ``None`` on success (then ``run_dir`` holds the results)."""

    job_id: str
    run_dir: Path | None
    error: str | None
    frames_used: int = 0
    frames_total: int = 0
    warnings: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class Progress:
    """A job's progress: its phase (``""`` before the worker wrote any) and the frames recognized so far."""

    phase: str
    frames_done: int
    frames_total: int

    @property
    def text(self) -> str:
        """One line for the pages: ``loading library`` before the frames, then ``12 / 300 frames``."""
        if self.phase == PHASE_FRAMES:
            return f"{self.frames_done} / {self.frames_total} frames"
        return self.phase


def write_progress(path: Path, done: int, total: int, phase: str = PHASE_FRAMES) -> None:
    """Atomically replace ``path`` with ``{"phase", "frames_done", "frames_total", "time"}``."""
    tmp = path.with_suffix(".tmp")
    doc = {"phase": phase, "frames_done": done, "frames_total": total, "time": time.time()}
    tmp.write_text(json.dumps(doc), encoding="utf-8")
    os.replace(tmp, path)


def read_progress(path: Path) -> Progress:
    """The progress in ``path``; phase ``""`` and no frames when there is none yet.

    A file without a phase (written by an earlier retailmap) is in the frames phase.
    """
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
        return Progress(str(doc.get("phase", PHASE_FRAMES)), int(doc["frames_done"]), int(doc["frames_total"]))
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        return Progress("", 0, 0)


def process_job(spec: JobSpec) -> JobOutcome:
    """Process one uploaded run into ``spec.run_dir``; never raises for a bad upload (the outcome says why)."""
    from ..processing.job import process_run  # heavy imports stay in the worker
    from ..processing.params import ProcessParams, StageParams

    last = [0.0]

    def progress(done: int, total: int) -> None:
        t = time.monotonic()
        if t - last[0] >= 0.5 or done >= total:
            last[0] = t
            write_progress(spec.progress_file, done, total)

    try:
        upload = spec.upload
        if spec.kind == "tar":
            write_progress(spec.progress_file, 0, 0, PHASE_UNPACKING)
            upload = safe_extract(spec.upload, spec.folder / "bundle", MAX_UNPACKED_BYTES)
        write_progress(spec.progress_file, 0, 0, PHASE_LOADING)  # until the first frame: not "0 / 0 frames"
        res = process_run(
            upload,
            spec.map_yaml,
            spec.catalog,
            spec.run_dir,
            params=StageParams(process=ProcessParams(workers=1)),
            progress=progress,
        )
    except RetailmapError as exc:
        return JobOutcome(spec.job_id, None, str(exc))
    except Exception as exc:  # a bug must fail the job, not kill the worker; the log keeps the traceback
        log.exception("job %s failed", spec.job_id)
        return JobOutcome(spec.job_id, None, f"internal error ({type(exc).__name__}); see the service log")
    frames = res.report.frames
    return JobOutcome(spec.job_id, res.out, None, frames.used, frames.total, res.report.warnings)


class JobFuture(Protocol):
    """What both executors' futures offer."""

    def result(self, timeout: float | None = None) -> Any:
        """The outcome (blocks)."""

    def add_done_callback(self, fn: Callable[[Any], object]) -> None:
        """Call ``fn(future)`` when done."""


class Executor(Protocol):
    """Submit jobs; the process pool and the Dask client both fit."""

    def submit(self, fn: Callable[[JobSpec], JobOutcome], spec: JobSpec) -> JobFuture:
        """Start ``fn(spec)`` somewhere."""

    def shutdown(self) -> None:
        """Stop accepting work and let go of the workers."""


def _die_with_parent() -> None:
    """Pool-worker initializer: on Linux, ask the kernel to kill this worker when the service dies."""
    if sys.platform.startswith("linux"):
        with contextlib.suppress(OSError):
            ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL)  # 1 = PR_SET_PDEATHSIG
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the service's to handle


class PoolExecutor:
    """A local process pool of ``workers`` spawned processes."""

    def __init__(self, workers: int) -> None:
        self._pool = ProcessPoolExecutor(
            max_workers=workers, mp_context=multiprocessing.get_context("spawn"), initializer=_die_with_parent
        )

    def submit(self, fn: Callable[[JobSpec], JobOutcome], spec: JobSpec) -> Future[JobOutcome]:
        """Run ``fn(spec)`` in a pool process."""
        return self._pool.submit(fn, spec)

    def shutdown(self) -> None:
        """Cancel queued work and stop the pool."""
        self._pool.shutdown(wait=False, cancel_futures=True)


class DaskExecutor:
    """Jobs on a Dask ``distributed`` cluster at ``address`` (``tcp://host:port``)."""

    def __init__(self, address: str) -> None:
        from distributed import Client

        self._client: Any = Client(address, timeout=30)  # type: ignore[no-untyped-call]

    def submit(self, fn: Callable[[JobSpec], JobOutcome], spec: JobSpec) -> JobFuture:
        """Run ``fn(spec)`` on a worker (``pure=False``: a re-submitted job really runs again)."""
        fut: JobFuture = self._client.submit(fn, spec, pure=False, key=f"retailmap-job-{spec.job_id}-{time.time()}")
        return fut

    def shutdown(self) -> None:
        """Disconnect from the scheduler (the cluster keeps running)."""
        self._client.close()


def make_executor(workers: int, dask_scheduler: str | None) -> PoolExecutor | DaskExecutor:
    """The Dask executor when a scheduler address is given, else a local pool of ``workers`` processes."""
    return DaskExecutor(dask_scheduler) if dask_scheduler else PoolExecutor(workers)
