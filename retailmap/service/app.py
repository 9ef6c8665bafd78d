"""The FastAPI application: the JSON API, the web pages, and error answers without stack traces.

:func:`create_app` wires a :class:`~retailmap.service.state.ServiceState` into the routes. Its lifespan puts
jobs a crashed server left ``running`` back in the queue and starts the dispatcher; on shutdown the dispatcher
stops. Any exception a route does not turn into an HTTP error answers ``500 {"detail": "internal error"}`` and
is logged with its traceback on the server side only.
"""

from __future__ import annotations

import logging
from collections.abc import AsyncIterator, Callable
from contextlib import asynccontextmanager

from fastapi import FastAPI, Request
from fastapi.responses import JSONResponse

from .. import __version__
from . import jobs
from .api import router as api_router
from .state import ServiceState
from .web import router as web_router
from .web import static_files

log = logging.getLogger(__name__)


def create_app(state: ServiceState, on_ready: Callable[[], None] | None = None) -> FastAPI:
    """The service's ASGI application over ``state`` (its dispatcher, if any, is started by the lifespan).

    ``on_ready`` is called once the jobs are recovered and the dispatcher runs.
    """

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        conn = state.connect()
        try:
            n = jobs.recover(conn)
        finally:
            conn.close()
        if n:
            log.warning("%d job(s) cut off by the last shutdown are queued again", n)
        if state.dispatcher is not None:
            state.dispatcher.start()
        if on_ready is not None:
            on_ready()
        yield
        if state.dispatcher is not None:
            state.dispatcher.stop()

    app = FastAPI(
        title="retailmap",
        version=__version__,
        description="Robots upload their runs; the service processes them into department maps and change "
        "reports and shows each store in the browser.",
        lifespan=lifespan,
    )
    app.state.retailmap = state
    app.include_router(api_router)
    app.include_router(web_router)
    app.mount("/static", static_files(), name="static")

    @app.exception_handler(Exception)
    async def internal_error(request: Request, exc: Exception) -> JSONResponse:
        log.exception("%s %s failed", request.method, request.url.path)
        return JSONResponse({"detail": "internal error"}, status_code=500)

    return app
