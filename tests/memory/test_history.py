"""``history add`` / ``history list``: idempotent adds, another store refused, concurrent and interrupted writers."""

from __future__ import annotations

import multiprocessing
import os
import signal
import time
from multiprocessing.connection import Connection
from pathlib import Path
from typing import Any

import pytest

from retailmap.catalog import load_catalog
from retailmap.cli import main
from retailmap.errors import StoreMismatchError
from retailmap.maps import load_map, save_map
from retailmap.memory import history
from retailmap.memory.db import connect
from retailmap.memory.history import add_run, list_runs
from retailmap.memory.run_docs import read_run
from retailmap.sim import generate_store, preset
from retailmap.sim.truth import truth_document

from .synth import write_synthetic_run


def _run(store0: dict[str, Any], tmp: Path, name: str, seed: int, **kw: Any) -> Path:
    return write_synthetic_run(
        store0["truth"], tmp / name, map_path=store0["map"], catalog_path=store0["catalog"], seed=seed, **kw
    )


def _counts(db: Path) -> dict[str, int]:
    tables = ("stores", "runs", "run_objects", "run_departments", "confirmed_stretches", "confirmed_products")
    with connect(db) as conn:
        return {t: int(conn.execute(f"SELECT COUNT(*) FROM {t}").fetchone()[0]) for t in (*tables, "history")}


def test_add_twice_changes_nothing(store0: dict[str, Any], tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The same run added twice is recorded once; the second add leaves every table as it was."""
    db = tmp_path / "store.db"
    run = _run(store0, tmp_path, "r1", 1, drop=0.02)
    assert main(["history", "add", str(run), "--db", str(db), "--store", "s"]) == 0
    first = _counts(db)
    assert first["runs"] == 1 and first["run_objects"] == len(read_run(run).objects) > 400
    assert main(["history", "add", str(run), "--db", str(db), "--store", "s"]) == 0
    assert "nothing changed" in capsys.readouterr().out
    assert _counts(db) == first
    assert _add(_run(store0, tmp_path, "r2", 2, drop=0.02), db) == 0
    assert main(["history", "list", "--db", str(db)]) == 0
    out = capsys.readouterr().out
    assert "| s | 1 |" in out and "| s | 2 |" in out


def test_run_of_another_store_is_refused(
    store0: dict[str, Any], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A run processed on another store's map gets a one-line error (exit 2) and the database is unchanged."""
    db = tmp_path / "store.db"
    assert main(["history", "add", str(_run(store0, tmp_path, "r1", 1)), "--db", str(db), "--store", "s"]) == 0
    before = _counts(db)
    other = generate_store(preset("model", floor_width_m=12.0), 1)
    other_map = save_map(other.grid, tmp_path / "other" / "map.yaml")
    run = write_synthetic_run(
        truth_document(other), tmp_path / "o1", map_path=other_map, catalog_path=store0["catalog"]
    )
    capsys.readouterr()
    assert main(["history", "add", str(run), "--db", str(db), "--store", "s"]) == 2
    err = capsys.readouterr().err.strip()
    assert "another store" in err and "\n" not in err
    assert _counts(db) == before
    docs = read_run(run)
    with connect(db) as conn, pytest.raises(StoreMismatchError, match="shelf layer"):
        # the right map but another shelf layer
        add_run(conn, docs, "s", load_map(store0["map"]), load_catalog(store0["catalog"], verify_images=False))


def test_interrupted_add_leaves_database_as_before(
    store0: dict[str, Any], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """An add interrupted after its inserts (Ctrl-C while saving the state) rolls back completely."""
    db = tmp_path / "store.db"
    assert main(["history", "add", str(_run(store0, tmp_path, "r1", 1)), "--db", str(db), "--store", "s"]) == 0
    before = _counts(db)

    def boom(*args: Any) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(history, "save_state", boom)
    assert _add(_run(store0, tmp_path, "r2", 2, drop=0.1), db) == 130
    monkeypatch.undo()
    assert _counts(db) == before


def _add(run: Path, db: Path) -> int:
    return main(["history", "add", str(run), "--db", str(db), "--store", "s"])


def _killed_writer(run: Path, db: Path, ready: Connection) -> None:
    real = getattr(history, "save_state")  # noqa: B009

    def stall(*args: Any) -> None:
        real(*args)
        ready.send("inside")
        time.sleep(60)

    # a forked child: the parent's module is untouched
    setattr(history, "save_state", stall)  # noqa: B010
    _add(run, db)


def test_killed_writer_and_concurrent_writers(store0: dict[str, Any], tmp_path: Path) -> None:
    """A writer killed mid-transaction loses nothing; two writers at once both land; the same run twice lands once."""
    ctx = multiprocessing.get_context("fork")
    db = tmp_path / "store.db"
    r1, r2, r3 = (_run(store0, tmp_path, f"r{i}", i, drop=0.05) for i in (1, 2, 3))
    assert _add(r1, db) == 0
    before = _counts(db)
    here, there = ctx.Pipe()
    killed = ctx.Process(target=_killed_writer, args=(r2, db, there))
    killed.start()
    assert here.poll(60) and here.recv() == "inside"
    os.kill(killed.pid or 0, signal.SIGKILL)
    killed.join()
    assert _counts(db) == before
    with ctx.Pool(3) as pool:
        codes = pool.starmap(_add, [(r2, db), (r3, db), (r2, db)])
    assert codes == [0, 0, 0]
    with connect(db) as conn:
        rows = list_runs(conn, "s")
        ok = conn.execute("PRAGMA integrity_check").fetchone()[0]
    assert ok == "ok"
    assert [r.seq for r in rows] == [1, 2, 3]
    assert {Path(r.run_dir).name for r in rows} == {"r1", "r2", "r3"}
