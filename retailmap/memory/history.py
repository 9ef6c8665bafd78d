"""Record processed runs in the store database (``retailmap history add`` / ``history list``).

:func:`add_run` does everything in one ``BEGIN IMMEDIATE`` transaction: register the store on its first run
(map, shelf layer, departments, products), refuse a run of another store, skip a run already recorded (same
content hash), store the run's objects and department spans, and fold it into the confirmed state
(:mod:`retailmap.memory.confidence`), writing every label change to ``history``. Two writers at once are
serialized by the database lock; an interrupted add rolls back and leaves the database as before.
"""

from __future__ import annotations

import logging
import sqlite3
import tempfile
from dataclasses import dataclass
from pathlib import Path

from ..catalog import Catalog
from ..errors import StoreMismatchError
from ..maps import OccupancyGrid, load_map, save_map
from .confidence import ConfidenceParams, StateEvent, fold_run
from .db import utc_now, write_transaction
from .run_docs import RunDocs, map_hash, shelf_hash
from .state import load_state, save_state

log = logging.getLogger(__name__)


@dataclass(frozen=True, slots=True)
class AddResult:
    """Outcome of :func:`add_run`: the run's id and number in its store; ``added`` False if already there."""

    store: str
    run_id: int
    seq: int
    added: bool
    events: int


@dataclass(frozen=True, slots=True)
class RunRow:
    """One recorded run, as ``history list`` shows it."""

    store: str
    seq: int
    run_id: int
    added_at: str
    objects: int
    frames_used: int | None
    content_hash: str
    run_dir: str
    changes: int


def _map_blob(grid: OccupancyGrid) -> tuple[str, bytes, str]:
    with tempfile.TemporaryDirectory() as tmp:
        yaml_path = save_map(grid, Path(tmp) / "map.yaml")
        image = yaml_path.with_suffix(".pgm")
        return yaml_path.read_text(encoding="utf-8"), image.read_bytes(), image.name


def store_map(conn: sqlite3.Connection, store_id: int) -> OccupancyGrid:
    """The map a store was registered with."""
    row = conn.execute("SELECT map_yaml, map_image, map_image_name FROM stores WHERE id = ?", (store_id,)).fetchone()
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / row["map_image_name"]).write_bytes(row["map_image"])
        (Path(tmp) / "map.yaml").write_text(row["map_yaml"], encoding="utf-8")
        return load_map(Path(tmp) / "map.yaml")


def _register(conn: sqlite3.Connection, name: str, docs: RunDocs, grid: OccupancyGrid, catalog: Catalog) -> int:
    yaml_text, image, image_name = _map_blob(grid)
    row = conn.execute(
        "INSERT INTO stores (name, map_hash, shelf_hash, map_yaml, map_image, map_image_name, created_at) "
        "VALUES (?, ?, ?, ?, ?, ?, ?) RETURNING id",
        (name, map_hash(grid), shelf_hash(docs.sides), yaml_text, image, image_name, utc_now()),
    ).fetchone()
    sid = int(row[0])
    conn.executemany(
        "INSERT INTO shelf_sides (store_id, side_id, shelf_id, start_x, start_y, end_x, end_y, length_m) "
        "VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
        [(sid, s.side_id, s.shelf_id, *s.start, *s.end, s.length_m) for s in docs.sides],
    )
    conn.executemany(
        "INSERT INTO departments (store_id, department_id, name, colour) VALUES (?, ?, ?, ?)",
        [(sid, d.id, d.name, d.colour) for d in catalog.departments],
    )
    conn.executemany(
        "INSERT INTO products (store_id, product_id, name, brand, width_m, departments) VALUES (?, ?, ?, ?, ?, ?)",
        [(sid, p.id, p.name, p.brand, p.width_m, ";".join(p.departments)) for p in catalog.products],
    )
    log.info("store %s registered (%d sides, %d products)", name, len(docs.sides), len(catalog.products))
    return sid


def store_id(conn: sqlite3.Connection, name: str) -> int | None:
    """The id of store ``name``, or None."""
    row = conn.execute("SELECT id FROM stores WHERE name = ?", (name,)).fetchone()
    return None if row is None else int(row[0])


def _insert_run(conn: sqlite3.Connection, sid: int, docs: RunDocs) -> tuple[int, int]:
    seq = int(conn.execute("SELECT COALESCE(MAX(seq), 0) FROM runs WHERE store_id = ?", (sid,)).fetchone()[0]) + 1
    run_id = int(
        conn.execute(
            "INSERT INTO runs (store_id, seq, content_hash, run_dir, added_at, frames_used, objects) "
            "VALUES (?, ?, ?, ?, ?, ?, ?) RETURNING id",
            (sid, seq, docs.content_hash, str(docs.run_dir), utc_now(), docs.frames_used, len(docs.objects)),
        ).fetchone()[0]
    )
    conn.executemany(
        "INSERT INTO run_objects (run_id, object_id, side_id, level, start_m, end_m, x, y, product_id, "
        "probability, observations) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
        [
            (run_id, o.object_id, o.side_id, o.level, o.start_m, o.end_m, *o.position, o.product_id,
             o.probability, o.observations)
            for o in docs.objects
        ],
    )  # fmt: skip
    conn.executemany(
        "INSERT INTO run_object_probs (run_id, object_id, product_id, probability) VALUES (?, ?, ?, ?)",
        [(run_id, o.object_id, pid, pr) for o in docs.objects for pid, pr in o.probs],
    )
    conn.executemany(
        "INSERT INTO run_departments (run_id, side_id, start_m, end_m, department_id) VALUES (?, ?, ?, ?, ?)",
        [(run_id, s.side_id, s.start_m, s.end_m, s.department_id) for s in docs.spans],
    )
    return run_id, seq


def _write_events(conn: sqlite3.Connection, sid: int, run_id: int, events: list[StateEvent]) -> None:
    conn.executemany(
        "INSERT INTO history (store_id, run_id, kind, side_id, level, start_m, end_m, old_value, new_value, "
        "confidence) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
        [(sid, run_id, e.kind, e.side_id, e.level, e.start_m, e.end_m, e.old, e.new, e.confidence) for e in events],
    )


def add_run(
    conn: sqlite3.Connection,
    docs: RunDocs,
    store: str,
    grid: OccupancyGrid,
    catalog: Catalog,
    params: ConfidenceParams | None = None,
) -> AddResult:
    """Record a processed run of ``store`` and fold it into the store's confirmed state.

    Parameters
    ----------
    conn
        An open store database (:func:`retailmap.memory.db.open_db`).
    docs
        The run (:func:`retailmap.memory.run_docs.read_run`).
    store
        The store's name; registered with this run's map, shelf layer and catalog if new.
    grid, catalog
        The map and catalog the run was processed with.
    params
        Confidence counters.

    Raises
    ------
    StoreMismatchError
        If the store exists with another map or shelf layer (the run is of another store).
    """
    with write_transaction(conn):
        sid = store_id(conn, store)
        if sid is None:
            sid = _register(conn, store, docs, grid, catalog)
        else:
            row = conn.execute("SELECT map_hash, shelf_hash FROM stores WHERE id = ?", (sid,)).fetchone()
            if row["map_hash"] != map_hash(grid):
                raise StoreMismatchError(f"{docs.run_dir}: run is of another store (its map differs from {store}'s)")
            if row["shelf_hash"] != shelf_hash(docs.sides):
                raise StoreMismatchError(
                    f"{docs.run_dir}: run is of another store (its shelf layer differs from {store}'s)"
                )
        dup = conn.execute(
            "SELECT id, seq FROM runs WHERE store_id = ? AND content_hash = ?", (sid, docs.content_hash)
        ).fetchone()
        if dup is not None:
            return AddResult(store, int(dup["id"]), int(dup["seq"]), False, 0)
        run_id, seq = _insert_run(conn, sid, docs)
        state = load_state(conn, sid)
        new_state, events = fold_run(state, run_id, docs.sides, docs.spans, docs.objects, params)
        save_state(conn, sid, new_state)
        _write_events(conn, sid, run_id, events)
    log.info("store %s: run %d added (%d state changes)", store, seq, len(events))
    return AddResult(store, run_id, seq, True, len(events))


def list_runs(conn: sqlite3.Connection, store: str | None = None) -> list[RunRow]:
    """The recorded runs, by store and number."""
    sql = (
        "SELECT s.name, r.seq, r.id, r.added_at, r.objects, r.frames_used, r.content_hash, r.run_dir, "
        "(SELECT COUNT(*) FROM history h WHERE h.run_id = r.id) AS changes "
        "FROM runs r JOIN stores s ON s.id = r.store_id"
    )
    args: tuple[str, ...] = ()
    if store is not None:
        sql += " WHERE s.name = ?"
        args = (store,)
    rows = conn.execute(sql + " ORDER BY s.name, r.seq", args).fetchall()
    return [RunRow(r[0], int(r[1]), int(r[2]), r[3], int(r[4]), r[5], r[6], r[7], int(r[8])) for r in rows]
