"""The dispatcher: a thread of the server that feeds queued jobs to the executor and records what comes back.

It keeps at most ``slots`` jobs in flight. Claiming (``queued`` -> ``running``) and finishing happen here, in the
server process, through its own database connection; workers only process. A finished job is recorded in the
store's history *before* it is marked done, and recording is idempotent, so a crash between the two repeats the
job (after :func:`~retailmap.service.jobs.recover`) without recording the run twice.
"""

from __future__ import annotations

import functools
import logging
import queue
import sqlite3
import threading
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ..errors import RetailmapError
from . import jobs
from .runner import Executor, JobOutcome, JobSpec, process_job

log = logging.getLogger(__name__)

#: ``record(conn, store, run_dir) -> history run id``: adds a processed run to the store's memory.
Recorder = Callable[[sqlite3.Connection, str, Path], str]
#: ``resolve(conn, store) -> (map_yaml, catalog_folder)``: the inputs a store's runs are processed against.
Resolver = Callable[[sqlite3.Connection, str], tuple[Path, Path]]


class Dispatcher:
    """Claims queued jobs and runs them on ``executor``, at most ``slots`` at a time.

    Parameters
    ----------
    connect
        Opens a database connection (the dispatcher keeps one of its own, used only from its thread).
    data_dir
        The service's data folder (job folders are relative to it).
    executor
        Where jobs run.
    slots
        Jobs in flight at once.
    resolve, record
        Store inputs and history recording (see :data:`Resolver`, :data:`Recorder`).
    """

    def __init__(
        self,
        connect: Callable[[], sqlite3.Connection],
        data_dir: Path,
        executor: Executor,
        slots: int,
        resolve: Resolver,
        record: Recorder,
        *,
        poll_s: float = 0.5,
    ) -> None:
        self._connect, self._data, self._executor = connect, data_dir, executor
        self._slots, self._resolve, self._record, self._poll = slots, resolve, record, poll_s
        self._wake = threading.Event()
        self._stop = threading.Event()
        self._done: queue.Queue[tuple[str, Any]] = queue.Queue()
        self._inflight: set[str] = set()
        self._thread = threading.Thread(target=self._loop, name="retailmap-dispatcher", daemon=True)

    def start(self) -> None:
        """Start the thread."""
        self._thread.start()

    def wake(self) -> None:
        """Look at the queue now (called after an upload is queued)."""
        self._wake.set()

    def stop(self, timeout: float = 10.0) -> None:
        """Stop claiming, let the thread end, and shut the executor down."""
        self._stop.set()
        self._wake.set()
        self._thread.join(timeout)
        self._executor.shutdown()

    @property
    def inflight(self) -> int:
        """Jobs currently handed to the executor."""
        return len(self._inflight)

    def _loop(self) -> None:
        conn = self._connect()
        try:
            while not self._stop.is_set():
                self._drain(conn)
                while len(self._inflight) < self._slots and not self._stop.is_set():
                    job = jobs.claim_next(conn)
                    if job is None:
                        break
                    self._submit(conn, job)
                self._wake.wait(self._poll)
                self._wake.clear()
        except Exception:  # the thread must not die silently: the log says why, jobs stay claimable
            log.exception("dispatcher stopped on an error")
        finally:
            conn.close()

    def _submit(self, conn: sqlite3.Connection, job: jobs.Job) -> None:
        try:
            map_yaml, catalog = self._resolve(conn, job.store)
        except RetailmapError as exc:
            jobs.fail(conn, job.id, str(exc))
            return
        folder = self._data / job.folder
        spec = JobSpec(
            job.id, folder / job.upload, "mcap" if job.upload.endswith(".mcap") else "tar", map_yaml, catalog, folder
        )
        fut = self._executor.submit(process_job, spec)
        self._inflight.add(job.id)
        fut.add_done_callback(functools.partial(self._finished, job.id))
        log.info("job %s of store %s started (attempt %d)", job.id, job.store, job.attempts)

    def _finished(self, job_id: str, fut: Any) -> None:
        # runs in an executor thread: hand over to the dispatcher's thread, which owns the connection
        self._done.put((job_id, fut))
        self._wake.set()

    def _drain(self, conn: sqlite3.Connection) -> None:
        while True:
            try:
                job_id, fut = self._done.get_nowait()
            except queue.Empty:
                return
            self._inflight.discard(job_id)
            try:
                outcome: JobOutcome = fut.result()
            except Exception as exc:  # the worker process died or the cluster lost it
                jobs.fail(conn, job_id, f"worker lost ({type(exc).__name__}: {exc})")
                continue
            job = jobs.get(conn, job_id)
            if job is None:
                continue
            if outcome.error is not None or outcome.run_dir is None:
                jobs.fail(conn, job_id, outcome.error or "no result")
                log.info("job %s failed: %s", job_id, outcome.error)
                continue
            try:
                history_run = self._record(conn, job.store, outcome.run_dir)
            except RetailmapError as exc:
                jobs.fail(conn, job_id, f"processed, but not recorded in the store's history: {exc}")
                continue
            jobs.finish(conn, job_id, history_run)
            log.info("job %s done (%d of %d frames used)", job_id, outcome.frames_used, outcome.frames_total)
