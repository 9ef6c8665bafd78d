"""The JSON API: uploads, run status and files, change reports and the product finder.

Every route needs a token (``Authorization: Bearer <token>``, or the ``retailmap_token`` cookie the login page
sets): missing or unknown 401, a store or role the token does not cover 403. Names in URLs are checked against
:data:`~retailmap.service.state.STORE_NAME` and friends before anything touches the disk, so no request can
reach outside the data folder.
"""

from __future__ import annotations

import shutil
import sqlite3
from collections.abc import AsyncIterator, Iterator
from typing import Annotated, Any

from fastapi import APIRouter, Depends, Header, HTTPException, Request
from fastapi.responses import FileResponse, JSONResponse

from ..errors import InputError, UploadError
from . import bridge, jobs, tokens
from .auth import Principal
from .runner import PHASE_FRAMES, PHASE_LOADING, Progress, read_progress
from .state import FILE_NAME, RUN_ID, STORE_NAME, ServiceState
from .uploads import ChecksumMismatch, UploadTooLarge, check_checksum_header, receive

COOKIE = "retailmap_token"
#: The store map image is drawn at this many pixels per cell (the page's SVG uses the same).
MAP_SCALE = 4

router = APIRouter(prefix="/api")


def state_of(request: Request) -> ServiceState:
    """The service state the app was made with."""
    st: ServiceState = request.app.state.retailmap
    return st


def db(request: Request) -> Iterator[sqlite3.Connection]:
    """A database connection for one request."""
    conn = state_of(request).connect()
    try:
        yield conn
    finally:
        conn.close()


Conn = Annotated[sqlite3.Connection, Depends(db)]
State = Annotated[ServiceState, Depends(state_of)]


def principal_of(request: Request, conn: Conn) -> Principal:
    """The token holder of this request (401 when there is no valid token)."""
    header = request.headers.get("authorization", "")
    token = header[7:].strip() if header.lower().startswith("bearer ") else request.cookies.get(COOKIE, "")
    if not token:
        raise HTTPException(401, "a token is required (Authorization: Bearer ...)")
    who = tokens.lookup(conn, token)
    if who is None:
        raise HTTPException(401, "unknown or revoked token")
    return who


Who = Annotated[Principal, Depends(principal_of)]


def checked_store(store: str, conn: sqlite3.Connection) -> str:
    """``store`` if it is a well-formed name of a known store (404 otherwise)."""
    if not STORE_NAME.match(store) or not bridge.store_exists(conn, store):
        raise HTTPException(404, f"no store {store!r}")
    return store


def readable_job(run_id: str, conn: sqlite3.Connection, who: Principal) -> jobs.Job:
    """The job ``run_id`` if this token may read it (404 / 403 otherwise)."""
    job = jobs.get(conn, run_id) if RUN_ID.match(run_id) else None
    if job is None:
        raise HTTPException(404, f"no run {run_id!r}")
    if not who.may_read(job.store):
        raise HTTPException(403, "this token may not read that store")
    return job


@router.get("/stores")
def list_stores(conn: Conn, who: Who) -> list[dict[str, Any]]:
    """The stores this token may read."""
    return [s for s in bridge.stores(conn) if who.may_read(s["name"])]


@router.post("/stores/{store}/runs", status_code=202)
async def upload_run(
    store: str,
    request: Request,
    st: State,
    conn: Conn,
    who: Who,
    x_checksum_sha256: Annotated[str | None, Header()] = None,
) -> dict[str, str]:
    """Receive an MCAP bag or a bundle ``.tar`` (streamed), verify it, and queue it for processing."""
    checked_store(store, conn)
    if not who.may_upload(store):
        raise HTTPException(403, "this token may not upload to that store")
    try:
        expected = check_checksum_header(x_checksum_sha256)
    except UploadError as exc:
        raise HTTPException(422, str(exc)) from None
    limit = st.params.max_upload_bytes
    declared = request.headers.get("content-length")
    if declared is not None and declared.isdigit() and int(declared) > limit:
        raise HTTPException(413, f"upload larger than the limit of {limit} bytes")
    job_id = jobs.new_job_id()
    folder = st.job_folder(job_id)

    async def body() -> AsyncIterator[bytes]:
        async for chunk in request.stream():
            yield chunk

    try:
        received = await receive(body(), folder, expected, limit)
    except UploadTooLarge as exc:
        shutil.rmtree(folder, ignore_errors=True)
        raise HTTPException(413, str(exc)) from None
    except ChecksumMismatch as exc:
        shutil.rmtree(folder, ignore_errors=True)
        raise HTTPException(422, str(exc)) from None
    except UploadError as exc:
        shutil.rmtree(folder, ignore_errors=True)
        raise HTTPException(422, str(exc)) from None
    except BaseException:  # a client that hangs up mid-body leaves nothing behind
        shutil.rmtree(folder, ignore_errors=True)
        raise
    rel = str(folder.relative_to(st.data_dir))
    jobs.enqueue(conn, job_id, store, rel, received.path.name, received.sha256, received.size)
    if st.dispatcher is not None:
        st.dispatcher.wake()
    return {"run_id": job_id, "status": "queued"}


def job_document(job: jobs.Job, st: ServiceState) -> dict[str, Any]:
    """The ``GET /api/runs/{id}`` answer."""
    folder = st.job_folder(job.id)
    prog = read_progress(folder / "progress.json")
    if job.status is jobs.JobStatus.RUNNING:
        phase = prog.phase or PHASE_LOADING  # just started: the worker loads before its first frame
    elif job.status is jobs.JobStatus.DONE and prog.phase == PHASE_FRAMES:
        phase = PHASE_FRAMES
    else:  # queued (perhaps again, after a crash) or failed: the status says it
        phase = job.status.value
    doc: dict[str, Any] = {
        "run_id": job.id,
        "store": job.store,
        "status": job.status.value,
        "progress": {
            "phase": phase,
            "frames_done": prog.frames_done,
            "frames_total": prog.frames_total,
            "text": Progress(phase, prog.frames_done, prog.frames_total).text,
        },
        "attempts": job.attempts,
        "error": job.error,
        "created_at": job.created_at,
        "started_at": job.started_at,
        "finished_at": job.finished_at,
        "upload": {"sha256": job.upload_sha256, "bytes": job.upload_bytes},
        "links": {"self": f"/api/runs/{job.id}", "page": f"/runs/{job.id}"},
    }
    run_dir = folder / "run"
    if job.status is jobs.JobStatus.DONE and run_dir.is_dir():
        doc["links"]["files"] = {p.name: f"/api/runs/{job.id}/files/{p.name}" for p in sorted(run_dir.iterdir())}
    return doc


@router.get("/runs/{run_id}")
def run_status(run_id: str, st: State, conn: Conn, who: Who) -> dict[str, Any]:
    """Status, progress, error and result links of one run."""
    return job_document(readable_job(run_id, conn, who), st)


@router.get("/stores/{store}/runs")
def store_runs(store: str, st: State, conn: Conn, who: Who) -> list[dict[str, Any]]:
    """The store's newest runs."""
    checked_store(store, conn)
    if not who.may_read(store):
        raise HTTPException(403, "this token may not read that store")
    return [job_document(j, st) for j in jobs.list_jobs(conn, store)]


@router.get("/runs/{run_id}/files/{name}")
def run_file(run_id: str, name: str, st: State, conn: Conn, who: Who) -> FileResponse:
    """One file of a finished run's RUN_DIR."""
    job = readable_job(run_id, conn, who)
    run_dir = (st.job_folder(job.id) / "run").resolve()
    path = (run_dir / name).resolve()
    if not FILE_NAME.match(name) or path.parent != run_dir or not path.is_file():
        raise HTTPException(404, f"no file {name!r} in run {run_id}")
    return FileResponse(path)


@router.get("/stores/{store}/changes")
def store_changes(store: str, conn: Conn, who: Who) -> JSONResponse:
    """The change report of the store's latest run against its confirmed state."""
    checked_store(store, conn)
    if not who.may_read(store):
        raise HTTPException(403, "this token may not read that store")
    try:
        return JSONResponse(bridge.changes(conn, store))
    except InputError as exc:  # e.g. fewer than two runs recorded: nothing to compare yet
        raise HTTPException(409, str(exc)) from None


@router.get("/stores/{store}/find")
def store_find(store: str, q: str, conn: Conn, who: Who) -> dict[str, Any]:
    """Where product ``q`` (fuzzy: name, brand or id) was last seen in the store, and the drive to it."""
    checked_store(store, conn)
    if not who.may_read(store):
        raise HTTPException(403, "this token may not read that store")
    if not 0 < len(q) <= 200:
        raise HTTPException(422, "q must be 1-200 characters")
    try:
        return bridge.find(conn, store, q, MAP_SCALE)
    except InputError as exc:  # e.g. no run recorded yet
        raise HTTPException(409, str(exc)) from None
