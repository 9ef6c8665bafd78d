"""Processing jobs as rows of the store database: queued, claimed, finished, and recovered after a crash.

A job is one uploaded run of one store. Its life: ``queued`` (the upload is on disk) -> ``running`` (claimed by
the dispatcher, which hands it to a worker) -> ``done`` (RUN_DIR written and recorded in the store's history) or
``failed`` (with a one-line error). Every transition is a single ``UPDATE ... WHERE status = <expected>``, so two
dispatchers can never both claim a job, and a transition that finds the row in another state changes nothing.

After a crash, jobs left ``running`` are put back to ``queued`` by :func:`recover` when the service starts: the
worker that had them is gone, and processing is safe to repeat (RUN_DIR is replaced atomically and recording a
run is idempotent), so no run is lost and none is recorded twice.

Times are ISO 8601 UTC strings; SQL is plain (portable to PostgreSQL).
"""

from __future__ import annotations

import sqlite3
import uuid
from dataclasses import dataclass
from datetime import UTC, datetime
from enum import Enum

from ..errors import RetailmapError


class JobStatus(Enum):
    """Where a job is in its life."""

    QUEUED = "queued"
    RUNNING = "running"
    DONE = "done"
    FAILED = "failed"


@dataclass(frozen=True, slots=True)
class Job:
    """One row of the ``jobs`` table.

    ``folder`` is relative to the service's data folder; ``upload`` is the received file inside it.
    """

    id: str
    store: str
    status: JobStatus
    folder: str
    upload: str
    upload_sha256: str
    upload_bytes: int
    attempts: int
    error: str | None
    created_at: str
    started_at: str | None
    finished_at: str | None
    history_run: str | None


_COLUMNS = (
    "id, store, status, folder, upload, upload_sha256, upload_bytes, attempts, error, created_at, started_at, "
    "finished_at, history_run"
)


def now() -> str:
    """The current UTC time as ISO 8601 with seconds."""
    return datetime.now(UTC).isoformat(timespec="seconds")


def _job(row: tuple[object, ...]) -> Job:
    (jid, store, status, folder, upload, sha, nbytes, attempts, error, created, started, finished, hist) = row
    return Job(
        str(jid),
        str(store),
        JobStatus(status),
        str(folder),
        str(upload),
        str(sha),
        int(nbytes),  # type: ignore[call-overload]
        int(attempts),  # type: ignore[call-overload]
        None if error is None else str(error),
        str(created),
        None if started is None else str(started),
        None if finished is None else str(finished),
        None if hist is None else str(hist),
    )


def new_job_id() -> str:
    """A fresh run id (32 hex digits; also a safe folder name)."""
    return uuid.uuid4().hex


def enqueue(conn: sqlite3.Connection, job_id: str, store: str, folder: str, upload: str, sha256: str, size: int) -> Job:
    """Insert a queued job (its upload already on disk) and return it."""
    with conn:
        conn.execute(
            f"INSERT INTO jobs ({_COLUMNS}) VALUES (?, ?, 'queued', ?, ?, ?, ?, 0, NULL, ?, NULL, NULL, NULL)",
            (job_id, store, folder, upload, sha256, size, now()),
        )
    job = get(conn, job_id)
    if job is None:
        raise RetailmapError(f"job {job_id} vanished right after it was queued")
    return job


def get(conn: sqlite3.Connection, job_id: str) -> Job | None:
    """The job with this id, or ``None``."""
    row = conn.execute(f"SELECT {_COLUMNS} FROM jobs WHERE id = ?", (job_id,)).fetchone()
    return None if row is None else _job(row)


def list_jobs(conn: sqlite3.Connection, store: str | None = None, limit: int = 50) -> list[Job]:
    """The newest jobs first (of one store, or all)."""
    if store is None:
        rows = conn.execute(f"SELECT {_COLUMNS} FROM jobs ORDER BY created_at DESC, id LIMIT ?", (limit,))
    else:
        rows = conn.execute(
            f"SELECT {_COLUMNS} FROM jobs WHERE store = ? ORDER BY created_at DESC, id LIMIT ?", (store, limit)
        )
    return [_job(r) for r in rows.fetchall()]


def claim_next(conn: sqlite3.Connection) -> Job | None:
    """Claim the oldest queued job (``queued`` -> ``running``), or ``None`` when the queue is empty."""
    while True:
        row = conn.execute(
            "SELECT id FROM jobs WHERE status = 'queued' ORDER BY created_at, id LIMIT 1",
        ).fetchone()
        if row is None:
            return None
        with conn:
            cur = conn.execute(
                "UPDATE jobs SET status = 'running', attempts = attempts + 1, started_at = ?, error = NULL "
                "WHERE id = ? AND status = 'queued'",
                (now(), row[0]),
            )
        if cur.rowcount == 1:
            return get(conn, str(row[0]))
        # another dispatcher claimed it between the SELECT and the UPDATE: try the next one


def finish(conn: sqlite3.Connection, job_id: str, history_run: str | None) -> bool:
    """``running`` -> ``done``; returns whether the row was running."""
    with conn:
        cur = conn.execute(
            "UPDATE jobs SET status = 'done', finished_at = ?, history_run = ? WHERE id = ? AND status = 'running'",
            (now(), history_run, job_id),
        )
    return cur.rowcount == 1


def fail(conn: sqlite3.Connection, job_id: str, error: str) -> bool:
    """``running`` -> ``failed`` with a one-line error; returns whether the row was running."""
    line = " ".join(error.split())[:500] or "failed"
    with conn:
        cur = conn.execute(
            "UPDATE jobs SET status = 'failed', finished_at = ?, error = ? WHERE id = ? AND status = 'running'",
            (now(), line, job_id),
        )
    return cur.rowcount == 1


def recover(conn: sqlite3.Connection) -> int:
    """Put jobs left ``running`` by a crashed service back to ``queued``; returns how many."""
    with conn:
        cur = conn.execute("UPDATE jobs SET status = 'queued', started_at = NULL WHERE status = 'running'")
    return int(cur.rowcount)


def counts(conn: sqlite3.Connection) -> dict[str, int]:
    """Number of jobs per status (every status present, zero when none)."""
    out = {s.value: 0 for s in JobStatus}
    for status, n in conn.execute("SELECT status, COUNT(*) FROM jobs GROUP BY status"):
        out[str(status)] = int(n)
    return out
