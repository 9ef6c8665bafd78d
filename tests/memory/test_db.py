"""The store database file: schema versions, migrations, bad files refused without touching them."""

from __future__ import annotations

import sqlite3
from pathlib import Path

import pytest

from retailmap.errors import DatabaseError
from retailmap.memory.db import open_db, schema_version, write_transaction
from retailmap.memory.migrations import Migration, all_migrations


def test_new_database_gets_every_migration_and_wal(tmp_path: Path) -> None:
    """A new file is created at the latest schema version, in WAL mode, and reopening applies nothing."""
    db = tmp_path / "store.db"
    conn = open_db(db)
    latest = all_migrations()[-1].version
    assert schema_version(conn) == latest
    assert conn.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
    tables = {r[0] for r in conn.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
    assert {"stores", "runs", "run_objects", "run_departments", "confirmed_stretches", "history"} <= tables
    conn.close()
    conn = open_db(db)
    assert conn.execute("SELECT COUNT(*) FROM schema_migrations").fetchone()[0] == latest
    conn.close()


def test_a_new_migration_is_applied_once(tmp_path: Path) -> None:
    """A later migration (as the upload service adds its tables) runs on an existing database, once."""
    db = tmp_path / "store.db"
    open_db(db).close()
    extra = Migration(len(all_migrations()) + 1, "v9999_extra", ("CREATE TABLE extra_things (id INTEGER PRIMARY KEY)",))
    steps = (*all_migrations(), extra)
    for _ in range(2):
        conn = open_db(db, migrations=steps)
        assert schema_version(conn) == extra.version
        conn.execute("SELECT COUNT(*) FROM extra_things").fetchone()
        conn.close()


def test_newer_schema_is_refused_and_file_unchanged(tmp_path: Path) -> None:
    """A database written by a newer retailmap gives one line naming the versions; the bytes stay the same."""
    db = tmp_path / "store.db"
    conn = open_db(db)
    with write_transaction(conn):
        conn.execute("INSERT INTO schema_migrations (version, name, applied_at) VALUES (99, 'v0099_future', 'x')")
    conn.close()
    before = db.read_bytes()
    with pytest.raises(DatabaseError, match=r"schema version 99 is newer") as err:
        open_db(db)
    assert "\n" not in str(err.value)
    assert db.read_bytes() == before


@pytest.mark.parametrize("content", [b"not a database at all " * 300, b"SQLite format 3\x00" + b"\xff" * 5000])
def test_corrupt_file_is_refused_and_unchanged(tmp_path: Path, content: bytes) -> None:
    """Garbage, or a file with a SQLite header and garbage after it, gives a one-line error; nothing written."""
    db = tmp_path / "store.db"
    db.write_bytes(content)
    with pytest.raises(DatabaseError) as err:
        open_db(db)
    assert "\n" not in str(err.value)
    assert db.read_bytes() == content
    assert not (tmp_path / "store.db-wal").exists() or (tmp_path / "store.db-wal").stat().st_size == 0


def test_truncated_database_is_refused(tmp_path: Path) -> None:
    """A real database cut short (a half-copied file) is reported corrupt, not silently half-read."""
    db = tmp_path / "store.db"
    conn = open_db(db)
    with write_transaction(conn):
        conn.execute("CREATE TABLE filler (v TEXT)")
        conn.executemany("INSERT INTO filler (v) VALUES (?)", [(f"row {i} " * 8,) for i in range(5000)])
    conn.execute("PRAGMA wal_checkpoint(TRUNCATE)")
    conn.close()
    data = db.read_bytes()
    db.write_bytes(data[: len(data) // 2])
    with pytest.raises(DatabaseError):
        open_db(db)


def test_interrupted_transaction_rolls_back(tmp_path: Path) -> None:
    """An exception inside a write transaction leaves the database as before."""
    conn = open_db(tmp_path / "store.db")
    with pytest.raises(KeyboardInterrupt), write_transaction(conn):
        conn.execute("CREATE TABLE filler (v TEXT)")
        conn.execute("INSERT INTO filler (v) VALUES ('x')")
        raise KeyboardInterrupt
    assert conn.execute("SELECT COUNT(*) FROM sqlite_master WHERE name = 'filler'").fetchone()[0] == 0
    assert isinstance(conn, sqlite3.Connection)
    conn.close()
