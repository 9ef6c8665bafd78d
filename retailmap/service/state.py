"""What the running service holds: its settings, folders, database connections and dispatcher."""

from __future__ import annotations

import re
import sqlite3
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from .dispatcher import Dispatcher
from .settings import ServiceParams

#: Store names, run ids and file names allowed in URLs: plain names, never paths.
STORE_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_-]{0,63}$")
RUN_ID = re.compile(r"^[0-9a-f]{32}$")
FILE_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,127}$")


@dataclass(slots=True)
class ServiceState:
    """The service's shared state (one per server process).

    ``connect`` opens a new database connection; request handlers open one per request (SQLite connections
    are cheap and must not cross threads).
    """

    params: ServiceParams
    data_dir: Path
    connect: Callable[[], sqlite3.Connection]
    dispatcher: Dispatcher | None = None

    def job_folder(self, job_id: str) -> Path:
        """The folder of a job's upload, progress and RUN_DIR (inside the data folder)."""
        return self.data_dir / "jobs" / job_id
