"""Gap verdicts kept in the store database: a report made from them is the report made from the frames, no
video is opened for a facing already judged, other rectangles or parameters are looked at, and a database of
the schema before them upgrades with nothing lost."""

from __future__ import annotations

import sqlite3
from pathlib import Path
from typing import Any

import pytest

from retailmap.catalog import load_catalog
from retailmap.maps import load_map
from retailmap.memory.change_report import judge_new_run, store_changes
from retailmap.memory.changes import ChangeParams
from retailmap.memory.confidence import Slot
from retailmap.memory.db import open_db, schema_version, write_transaction
from retailmap.memory.facing_views import StoredViews
from retailmap.memory.gap_evidence import judge_candidates, judge_facings
from retailmap.memory.history import add_run
from retailmap.memory.migrations import all_migrations
from retailmap.memory.run_docs import read_run
from retailmap.memory.shelf_view import ViewParams
from retailmap.upload.records import PoseTrack, Upload

from .synth import write_synthetic_run
from .test_shelf_view import EMPTY, HIDDEN, SIDE, STOCKED, Z, _upload

LEVELS = [Z, (0.48, 0.73)]


@pytest.fixture(scope="module")
def drive() -> Upload:
    return _upload()


def _db_with_run(path: Path) -> tuple[sqlite3.Connection, int]:
    conn = open_db(path)
    with write_transaction(conn):
        conn.execute(
            "INSERT INTO stores (id, name, map_hash, shelf_hash, map_yaml, map_image, map_image_name, created_at) "
            "VALUES (1, 's', 'm', 'h', '', x'00', 'map.pgm', 't')"
        )
        conn.execute(
            "INSERT INTO runs (id, store_id, seq, content_hash, run_dir, added_at, objects) "
            "VALUES (5, 1, 1, 'c', 'r', 't', 0)"
        )
    return conn, 5


def _cands() -> list[tuple[Slot, str]]:
    slots = [Slot(k, 0, 0, a, b, SIDE.point((a + b) / 2), f"p{k}", 2, 0.9, 1)
             for k, (a, b) in enumerate((STOCKED, EMPTY, HIDDEN))]  # fmt: skip
    return [(s, "confirmed") for s in slots]


def _judge(stored: StoredViews, opener: Any, tol: float = 0.01) -> tuple[list[Any], list[Any]]:
    return judge_facings(_cands(), [SIDE], {0: 0.0}, tol, LEVELS, {}, opener, stored.params, stored)


def test_stored_verdicts_give_the_same_split_without_opening_the_video(drive: Upload, tmp_path: Path) -> None:
    """Judged once from the frames and stored; read back by a new reader, the same gaps and not-seen items
    (views included) come out and the video is never opened, even when the upload is gone."""
    conn, run = _db_with_run(tmp_path / "s.db")
    params = ViewParams()
    first = StoredViews(conn, run, params)
    gaps, unseen = judge_candidates(_cands(), [SIDE], {0: 0.0}, 0.01, LEVELS, {}, (drive, drive.poses), params,
                                    first)  # fmt: skip
    assert first.looked_at == 3
    assert [g.slot.product_id for g in gaps] == ["p1"] and [n.reason for n in unseen] == ["stocked", "hidden"]
    assert conn.execute("SELECT COUNT(*) FROM run_facing_views WHERE run_id = ?", (run,)).fetchone()[0] == 3

    def never() -> tuple[Upload, PoseTrack] | None:
        raise AssertionError("the video was opened")

    again = StoredViews(conn, run, params)
    for opener in (never, lambda: None):  # the upload there but not needed; the upload gone
        gaps2, unseen2 = _judge(again, opener)
        assert [(g.slot, g.basis, g.view) for g in gaps2] == [(g.slot, g.basis, g.view) for g in gaps]
        assert [(n.slot, n.reason, n.view) for n in unseen2] == [(n.slot, n.reason, n.view) for n in unseen]
    assert again.looked_at == 0
    conn.close()


def test_other_rectangles_and_parameters_are_looked_at(drive: Upload, tmp_path: Path) -> None:
    """A facing judged with another tolerance (another rectangle) or other view parameters is not taken
    from the stored verdicts: the frames are opened, it is looked at and stored beside the first."""
    conn, run = _db_with_run(tmp_path / "s.db")
    opened: list[int] = []

    def frames() -> tuple[Upload, PoseTrack] | None:
        opened.append(1)
        return drive, drive.poses

    _judge(StoredViews(conn, run, ViewParams()), frames)
    wider = StoredViews(conn, run, ViewParams())
    _judge(wider, frames, tol=0.02)
    assert wider.looked_at == 3 and len(opened) == 2
    strict = StoredViews(conn, run, ViewParams(max_edge_fraction=0.01))
    _judge(strict, frames)
    assert strict.looked_at == 3 and len(opened) == 3
    assert conn.execute("SELECT COUNT(*) FROM run_facing_views").fetchone()[0] == 9
    assert conn.execute("SELECT COUNT(DISTINCT params) FROM run_facing_views").fetchone()[0] == 2
    conn.close()


def _dump(conn: sqlite3.Connection) -> dict[str, list[tuple[Any, ...]]]:
    names = [r[0] for r in conn.execute("SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name")]
    return {n: [tuple(r) for r in conn.execute(f"SELECT * FROM {n}")] for n in names if n != "schema_migrations"}


def test_schema_2_database_upgrades_with_nothing_lost(store0: dict[str, Any], tmp_path: Path) -> None:
    """A database written before the verdicts table (schema 2, two runs recorded) opens at schema 3: every
    row of every table is still there, the new table is empty, the change report is the same as before the
    upgrade, and a third run is recorded and judged on it."""
    db = tmp_path / "old.db"
    old = open_db(db, migrations=all_migrations()[:2])
    grid, catalog = load_map(store0["map"]), load_catalog(store0["catalog"], verify_images=False)
    kw = {"map_path": store0["map"], "catalog_path": store0["catalog"], "drop": 0.05}
    for i in range(2):
        run = write_synthetic_run(store0["truth"], tmp_path / f"r{i}", seed=i, **kw)  # type: ignore[arg-type]
        add_run(old, read_run(run), "s", grid, catalog)
    assert schema_version(old) == 2
    before = _dump(old)
    params = ChangeParams(views=ViewParams(verify=False))  # schema 2 keeps no verdicts: the rules alone
    report_before = store_changes(old, "s", params)
    old.close()
    conn = open_db(db)
    assert schema_version(conn) == 3
    after = _dump(conn)
    assert after.pop("run_facing_views") == []
    assert after == before
    report_after = store_changes(conn, "s", params)
    assert report_before.gaps and report_after.gaps == report_before.gaps  # drops make gaps
    assert report_after.not_seen == report_before.not_seen
    assert report_after.warnings == report_before.warnings and report_after.departments == report_before.departments
    run = write_synthetic_run(store0["truth"], tmp_path / "r2", seed=2, **kw)  # type: ignore[arg-type]
    assert add_run(conn, read_run(run), "s", grid, catalog).seq == 3
    judged = judge_new_run(conn, "s", ChangeParams())  # synthetic runs have no upload: nothing looked at
    assert judged is not None and judged.run_seq == 3 and judged.facings_looked_at == 0
    conn.close()
