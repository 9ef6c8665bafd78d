"""The service's view of the store database: stores it serves, and the store memory it records runs into.

The service registers each store it serves with the map and catalog its runs are processed against
(``service_stores``; ``retailmap store add``). Processed runs go into the store memory
(:mod:`retailmap.memory`), which also answers the change report and the product finder.
"""

from __future__ import annotations

import logging
import sqlite3
import threading
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ..maps import OccupancyGrid, load_map
from ..render.canvas import Canvas
from . import jobs

log = logging.getLogger(__name__)


def prepare(db_path: Path) -> None:
    """Create or migrate the database (raises the memory's one-line :class:`DatabaseError` when it cannot)."""
    from ..memory import db as memdb

    memdb.open_db(db_path).close()


def connect(db_path: Path) -> sqlite3.Connection:
    """A connection to a database :func:`prepare` has checked and migrated (cheap: one per request).

    Autocommit mode like :func:`retailmap.memory.db.open_db`; WAL is a property of the file, set when it was
    prepared; the busy timeout makes concurrent writers wait instead of failing.
    """
    from ..memory import db as memdb

    conn = sqlite3.connect(db_path, timeout=memdb.BUSY_TIMEOUT_S, isolation_level=None, check_same_thread=False)
    conn.row_factory = sqlite3.Row
    conn.execute(f"PRAGMA busy_timeout = {int(memdb.BUSY_TIMEOUT_S * 1000)}")
    conn.execute("PRAGMA foreign_keys = ON")
    return conn


def add_store(conn: sqlite3.Connection, name: str, map_yaml: Path, catalog: Path) -> None:
    """Register (or re-point) a store the service processes runs for."""
    from ..catalog import load_catalog

    load_map(map_yaml)  # refuse a broken map or catalog now, not at the first upload
    load_catalog(catalog, verify_images=True)
    with conn:
        conn.execute(
            "INSERT INTO service_stores (name, map_path, catalog_path, created_at) VALUES (?, ?, ?, ?) "
            "ON CONFLICT (name) DO UPDATE SET map_path = excluded.map_path, catalog_path = excluded.catalog_path",
            (name, str(map_yaml.resolve()), str(catalog.resolve()), jobs.now()),
        )


def stores(conn: sqlite3.Connection) -> list[dict[str, Any]]:
    """Every registered store: ``{"name", "map", "catalog"}``."""
    rows = conn.execute("SELECT name, map_path, catalog_path FROM service_stores ORDER BY name").fetchall()
    return [{"name": str(n), "map": str(m), "catalog": str(c)} for n, m, c in rows]


def store_exists(conn: sqlite3.Connection, store: str) -> bool:
    """Whether ``store`` is registered."""
    return conn.execute("SELECT 1 FROM service_stores WHERE name = ?", (store,)).fetchone() is not None


def store_inputs(conn: sqlite3.Connection, store: str) -> tuple[Path, Path]:
    """``(map_yaml, catalog_folder)`` of a registered store."""
    row = conn.execute("SELECT map_path, catalog_path FROM service_stores WHERE name = ?", (store,)).fetchone()
    if row is None:
        raise InputError(f"store {store!r} is not registered (retailmap store add)")
    return Path(row[0]), Path(row[1])


@lru_cache(maxsize=32)
def _grid(map_yaml: str, mtime: float) -> OccupancyGrid:
    return load_map(map_yaml)


def store_map(conn: sqlite3.Connection, store: str) -> OccupancyGrid:
    """The store's occupancy grid (cached while the file is unchanged)."""
    map_yaml, _ = store_inputs(conn, store)
    return _grid(str(map_yaml), map_yaml.stat().st_mtime)


def map_png(conn: sqlite3.Connection, store: str, scale: int) -> bytes:
    """The store's map as PNG bytes at ``scale`` pixels per cell."""
    import cv2

    image = Canvas(store_map(conn, store), scale).image
    ok, buf = cv2.imencode(".png", image)
    if not ok:
        raise InputError(f"could not draw the map of store {store!r}")
    return np.asarray(buf).tobytes()


def record_run(conn: sqlite3.Connection, store: str, run_dir: Path) -> str:
    """Add a processed RUN_DIR to the store's memory; returns the memory's run id (idempotent).

    A run newly added is then judged in a background thread (:func:`_judge`): its gap verdicts are stored, so
    the change report the store page asks for decodes no video.
    """
    from ..catalog import load_catalog
    from ..memory.history import add_run
    from ..memory.run_docs import read_run

    map_yaml, catalog_dir = store_inputs(conn, store)
    result = add_run(conn, read_run(run_dir), store, load_map(map_yaml), load_catalog(catalog_dir, verify_images=False))
    if result.added:
        db_file = str(conn.execute("PRAGMA database_list").fetchone()[2])
        thread = threading.Thread(target=_judge, args=(db_file, store), name=f"judge-{store}", daemon=True)
        with _JUDGING_LOCK:
            _JUDGING[:] = [t for t in _JUDGING if t.is_alive()]
            _JUDGING.append(thread)
        thread.start()
    return str(result.run_id)


#: Threads judging newly recorded runs' gap candidates in their frames (:func:`_judge`).
_JUDGING: list[threading.Thread] = []
_JUDGING_LOCK = threading.Lock()


def _judge(db_file: str, store: str) -> None:
    """Make the store's latest change report once so the run's gap verdicts are stored (tens of seconds).

    In its own thread and connection, so the dispatcher goes on recording and starting jobs meanwhile; a
    store page asked for before it ends makes the report itself (the verdicts are stored once either way).
    """
    from ..memory.change_report import judge_new_run

    try:
        conn = connect(Path(db_file))
        try:
            judge_new_run(conn, store)
        finally:
            conn.close()
    except Exception as exc:  # a head start only: the store page judges the run itself if this failed
        log.warning("store %s: gap verdicts of the new run not stored (%s: %s)", store, type(exc).__name__, exc)


def wait_judging(timeout_s: float | None = None) -> None:
    """Wait for the runs being judged (:func:`_judge`) to be done (tests)."""
    with _JUDGING_LOCK:
        threads = list(_JUDGING)
    for t in threads:
        t.join(timeout_s)


#: Change reports already made, by (database file, store, the store's run ids): a report looks at the latest
#: run's frames (tens of seconds), and it only changes when a run is recorded, which changes the key.
_CHANGES: dict[tuple[str, str, tuple[int, ...]], dict[str, Any]] = {}
_CHANGES_LOCK = threading.Lock()
_CHANGES_KEPT = 16


def changes(conn: sqlite3.Connection, store: str) -> dict[str, Any]:
    """The change report of the store's latest run (the ``changes.json`` document), made once per run."""
    from ..memory.change_files import changes_document
    from ..memory.change_report import store_changes
    from ..memory.history import store_id
    from ..memory.state import run_ids

    sid = store_id(conn, store)
    db_file = str(conn.execute("PRAGMA database_list").fetchone()[2])
    key = (db_file, store, tuple(run_ids(conn, sid)) if sid is not None else ())
    with _CHANGES_LOCK:
        if key in _CHANGES:
            return _CHANGES[key]
    report = store_changes(conn, store)
    departments = {
        str(r[0]): str(r[1])
        for r in conn.execute("SELECT department_id, name FROM departments WHERE store_id = ?", (sid,))
    }
    products = {
        str(r[0]): str(r[1]) for r in conn.execute("SELECT product_id, name FROM products WHERE store_id = ?", (sid,))
    }
    doc = dict(changes_document(report, departments, products))
    with _CHANGES_LOCK:
        while len(_CHANGES) >= _CHANGES_KEPT:
            del _CHANGES[next(iter(_CHANGES))]  # the oldest made
        _CHANGES[key] = doc
    return doc


def find(conn: sqlite3.Connection, store: str, query: str, scale: int) -> dict[str, Any]:
    """Where a product was last seen: matches, confirmed places (surest first) and the drive from the dock.

    Each place carries ``pixel``, its position on the store's map image drawn at ``scale`` pixels per cell
    (``/stores/{store}/map.png``), so the page can mark it.
    """
    from ..memory.find import find_product

    res = find_product(conn, store, query)
    names = {m.product_id: m.name for m in res.matches}
    places = []
    for p in res.places:
        pixel = res.grid.frame.world_to_pixel(np.asarray([p.position], dtype=np.float64), scale)[0]
        places.append({
            "product_id": p.product_id, "name": names.get(p.product_id, p.product_id), "side_id": p.side_id,
            "level": p.level, "start_m": round(p.start_m, 3), "end_m": round(p.end_m, 3),
            "position": [round(float(v), 3) for v in p.position], "pixel": [round(float(v), 1) for v in pixel],
            "confidence": p.confidence, "max_confidence": p.max_confidence, "probability": round(p.probability, 3),
            "last_seen_run": p.last_seen_run, "last_seen_at": p.last_seen_at,
            "summary": f"{names.get(p.product_id, p.product_id)}: side {p.side_id}, level {p.level}, "
            f"{p.start_m:.2f}-{p.end_m:.2f} m (seen {p.last_seen_at}, confidence {p.confidence}/{p.max_confidence})",
        })  # fmt: skip
    return {
        "query": res.query,
        "matches": [{"product_id": m.product_id, "name": m.name, "brand": m.brand, "score": round(m.score, 3)}
                    for m in res.matches],
        "places": places,
        "dock": [round(float(v), 3) for v in res.dock],
        "drive_m": res.drive_m,
    }  # fmt: skip
