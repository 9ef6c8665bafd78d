"""Start the service: open the database, build the executor and dispatcher, and run uvicorn.

``retailmap serve`` calls :func:`serve`. The process handles SIGINT / SIGTERM through uvicorn's graceful
shutdown: the dispatcher stops claiming, the pool is shut down, and jobs still running are picked up again at the
next start (:func:`~retailmap.service.jobs.recover`).
"""

from __future__ import annotations

import logging
import sqlite3
from collections.abc import Callable
from pathlib import Path

from . import bridge
from .app import create_app
from .dispatcher import Dispatcher
from .runner import make_executor
from .settings import ServiceParams, is_loopback
from .state import ServiceState

log = logging.getLogger(__name__)


def build_state(
    db_path: Path, data_dir: Path, params: ServiceParams, dask_scheduler: str | None = None
) -> ServiceState:
    """The service state with a dispatcher over a pool of ``params.workers`` (or the Dask cluster)."""
    data_dir.mkdir(parents=True, exist_ok=True)
    bridge.prepare(db_path)  # creates or migrates the store database (one-line error when it cannot)

    def connect() -> sqlite3.Connection:
        return bridge.connect(db_path)

    executor = make_executor(params.workers, dask_scheduler)
    slots = params.workers if dask_scheduler is None else max(params.workers, 1)
    dispatcher = Dispatcher(connect, data_dir, executor, slots, bridge.store_inputs, bridge.record_run)
    return ServiceState(params, data_dir.resolve(), connect, dispatcher)


def serve(
    db_path: Path,
    data_dir: Path,
    params: ServiceParams,
    dask_scheduler: str | None = None,
    on_ready: Callable[[str], None] | None = None,
) -> None:
    """Run the service until interrupted."""
    import uvicorn

    if not is_loopback(params.host):
        log.warning(
            "listening on %s: reachable from other machines; keep tokens secret and use TLS in front", params.host
        )
    state = build_state(db_path, data_dir, params, dask_scheduler)
    url = f"http://{params.host}:{params.port}/"
    app = create_app(state, None if on_ready is None else lambda: on_ready(url))
    uvicorn.run(app, host=params.host, port=params.port, log_level="warning", access_log=False)
