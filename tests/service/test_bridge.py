"""The service's bridge to the store memory: a change report is made once per recorded run, not per request."""

from __future__ import annotations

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
