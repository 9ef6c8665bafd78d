"""The store database: one SQLite file (standard library ``sqlite3``), WAL mode, versioned schema.

:func:`open_db` opens (or creates) the file, checks it, and brings its schema up to date by applying the
migrations of :mod:`retailmap.memory.migrations` that it lacks. :func:`write_transaction` wraps every change in
one ``BEGIN IMMEDIATE`` transaction: the write lock is taken before anything is read, so two writers (two
``retailmap history add`` at once) queue behind each other (``busy_timeout``) instead of deciding on stale
reads, and an interrupted writer leaves the database as it was (SQLite rolls back an unfinished transaction).

Notes
-----
The SQL is plain (tables, primary / foreign keys, indexes, ``?`` parameters); SQLite-only things stay here:
the ``journal_mode``, ``busy_timeout`` and ``foreign_keys`` pragmas and the integrity check. Adding a table
is one new migration module (see :mod:`retailmap.memory.migrations`).
"""

from __future__ import annotations

import logging
import sqlite3
from collections.abc import Iterator
from contextlib import contextmanager
from datetime import UTC, datetime
from pathlib import Path

from ..errors import DatabaseError
from .migrations import Migration, all_migrations

log = logging.getLogger(__name__)

#: Seconds a writer waits for another writer's lock before giving up.
BUSY_TIMEOUT_S = 60.0

_BOOTSTRAP = """CREATE TABLE IF NOT EXISTS schema_migrations (
    version INTEGER PRIMARY KEY,
    name TEXT NOT NULL,
    applied_at TEXT NOT NULL
)"""


def utc_now() -> str:
    """The current time as ISO 8601 UTC text (seconds)."""
    return datetime.now(UTC).replace(microsecond=0).isoformat()


def schema_version(conn: sqlite3.Connection) -> int:
    """The highest migration applied to the database (0 for a new file)."""
    row = conn.execute(
        "SELECT COUNT(*) FROM sqlite_master WHERE type = 'table' AND name = 'schema_migrations'"
    ).fetchone()
    if not row[0]:
        return 0
    got = conn.execute("SELECT MAX(version) FROM schema_migrations").fetchone()[0]
    return int(got or 0)


@contextmanager
def write_transaction(conn: sqlite3.Connection) -> Iterator[sqlite3.Connection]:
    """One ``BEGIN IMMEDIATE`` ... ``COMMIT`` transaction; rolled back on any exception (or interruption)."""
    conn.execute("BEGIN IMMEDIATE")
    try:
        yield conn
    except BaseException:
        conn.execute("ROLLBACK")
        raise
    conn.execute("COMMIT")


def _migrate(conn: sqlite3.Connection, path: Path, migrations: tuple[Migration, ...]) -> None:
    latest = migrations[-1].version if migrations else 0
    with write_transaction(conn):  # the version is read under the write lock: two openers never race
        conn.execute(_BOOTSTRAP)
        current = schema_version(conn)
        if current > latest:
            raise DatabaseError(
                f"{path}: database schema version {current} is newer than this retailmap knows ({latest}); "
                "upgrade retailmap"
            )
        for m in migrations:
            if m.version <= current:
                continue
            for statement in m.statements:
                conn.execute(statement)
            conn.execute(
                "INSERT INTO schema_migrations (version, name, applied_at) VALUES (?, ?, ?)",
                (m.version, m.name, utc_now()),
            )
            log.info("%s: applied migration %s", path, m.name)


def open_db(path: str | Path, *, migrations: tuple[Migration, ...] | None = None) -> sqlite3.Connection:
    """Open the store database at ``path`` (created if missing) with its schema up to date.

    Parameters
    ----------
    path
        The SQLite file.
    migrations
        The schema steps to apply (default: every module of :mod:`retailmap.memory.migrations`).

    Returns
    -------
    sqlite3.Connection
        In autocommit mode (``isolation_level=None``): group writes with :func:`write_transaction`. Rows are
        :class:`sqlite3.Row`. Close it when done.

    Raises
    ------
    DatabaseError
        If the file is not a database, is corrupt, cannot be opened, or has a newer schema. The file is left
        untouched.
    """
    p = Path(path)
    if p.is_dir():
        raise DatabaseError(f"{p}: is a folder, not a database file")
    if not p.parent.is_dir():
        raise DatabaseError(f"{p}: folder {p.parent} does not exist")
    steps = all_migrations() if migrations is None else migrations
    try:
        conn = sqlite3.connect(p, timeout=BUSY_TIMEOUT_S, isolation_level=None)
    except sqlite3.Error as exc:
        raise DatabaseError(f"{p}: cannot open database ({exc})") from None
    try:
        conn.row_factory = sqlite3.Row
        conn.execute(f"PRAGMA busy_timeout = {int(BUSY_TIMEOUT_S * 1000)}")
        check = conn.execute("PRAGMA quick_check").fetchone()[0]
        if check != "ok":
            raise DatabaseError(f"{p}: database is corrupt ({check}); the file was not changed")
        conn.execute("PRAGMA journal_mode = WAL")
        conn.execute("PRAGMA foreign_keys = ON")
        _migrate(conn, p, steps)
    except DatabaseError:
        conn.close()
        raise
    except sqlite3.DatabaseError as exc:
        conn.close()
        raise DatabaseError(f"{p}: not a usable store database ({exc}); the file was not changed") from None
    return conn


@contextmanager
def connect(path: str | Path) -> Iterator[sqlite3.Connection]:
    """:func:`open_db` as a context manager that closes the connection."""
    conn = open_db(path)
    try:
        yield conn
    finally:
        conn.close()
