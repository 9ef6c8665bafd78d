"""The service's bridge to the store memory: a change report is made once per recorded run, not per request."""

from __future__ import annotations

import threading
from pathlib import Path
from typing import Any

import pytest

from retailmap.memory import change_files, history, state
from retailmap.memory import change_report as memchanges
from retailmap.memory.db import open_db
from retailmap.service import bridge


def test_change_report_is_made_once_per_run(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    made: list[str] = []
    runs = [1, 2]
    monkeypatch.setattr(history, "store_id", lambda conn, store: 7)
    monkeypatch.setattr(state, "run_ids", lambda conn, sid: list(runs))
    monkeypatch.setattr(memchanges, "store_changes", lambda conn, store: made.append(store) or store)
    monkeypatch.setattr(change_files, "changes_document", lambda report, d, p: {"store": report, "runs": len(runs)})
    monkeypatch.setattr(bridge, "_CHANGES", {})
    conn = open_db(tmp_path / "store.db")
    try:
        first: dict[str, Any] = bridge.changes(conn, "s1")
        assert bridge.changes(conn, "s1") == first == {"store": "s1", "runs": 2}
        assert made == ["s1"]  # the second request was served from the cache
        runs.append(3)  # a run recorded: a new report
        assert bridge.changes(conn, "s1")["runs"] == 3
        assert bridge.changes(conn, "s2")["store"] == "s2"
        assert made == ["s1", "s1", "s2"]
    finally:
        conn.close()


def test_recorded_run_is_judged_in_the_background(
    store0: dict[str, Any], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Each run newly recorded is judged once, in another thread with its own connection (the dispatcher
    goes on meanwhile); a run recorded again is not judged again."""
    from retailmap.memory import change_report
    from tests.memory.synth import write_synthetic_run

    calls: list[tuple[str, str, int]] = []
    real = change_report.judge_new_run

    def spy(conn: Any, store: str, *args: Any) -> Any:
        got = real(conn, store, *args)
        calls.append((threading.current_thread().name, store, 0 if got is None else got.run_seq))
        return got

    monkeypatch.setattr(change_report, "judge_new_run", spy)
    conn = open_db(tmp_path / "store.db")
    try:
        conn.execute(
            "INSERT INTO service_stores (name, map_path, catalog_path, created_at) VALUES ('s', ?, ?, 't')",
            (str(store0["map"]), str(store0["catalog"])),
        )
        kw: dict[str, Any] = {"map_path": store0["map"], "catalog_path": store0["catalog"], "drop": 0.05}
        runs = [write_synthetic_run(store0["truth"], tmp_path / f"r{i}", seed=i, **kw) for i in range(2)]
        for run in [*runs, runs[1]]:
            bridge.record_run(conn, "s", run)
            bridge.wait_judging(60)
    finally:
        conn.close()
    assert calls == [("judge-s", "s", 0), ("judge-s", "s", 2)]
