"""``simulate --revisit``: seeded changes (same seed, same changes) that keep the layout and catalog."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from retailmap.cli import main
from retailmap.errors import ConfigError
from retailmap.memory.db import open_db, write_transaction
from retailmap.sim.revisit import RevisitParams, revisit_store


def test_same_seed_same_changes_other_seed_others(store0: dict[str, Any]) -> None:
    """The change document is a function of the seed; counts follow the parameters; the layout is kept."""
    store = store0["store"]
    a, doc_a = revisit_store(store, None, 7)
    _, doc_b = revisit_store(store, None, 7)
    _, doc_c = revisit_store(store, None, 8)
    assert doc_a == doc_b and doc_a != doc_c
    assert len(doc_a["emptied"]) == 4 and len(doc_a["products_moved"]) == 4
    assert [o["op"] for o in doc_a["operations"]] == ["swap", "resize"]
    assert [u.polygon.tolist() for u in a.units] == [u.polygon.tolist() for u in store.units]
    _, none = revisit_store(store, RevisitParams(0, 0, 1, 0, 0, False), 7)
    assert none["departments"] == [] and none["emptied"] == [] and none["products_moved"] == []
    with pytest.raises(ConfigError):
        RevisitParams(facings_emptied=-1)


def test_one_line_errors_for_bad_databases(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """`history list` on a corrupt file or a newer schema exits 2 with one line; the file is unchanged."""
    bad = tmp_path / "bad.db"
    bad.write_bytes(b"garbage " * 100)
    assert main(["history", "list", "--db", str(bad)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "not a usable store database" in err
    assert bad.read_bytes() == b"garbage " * 100
    newer = tmp_path / "newer.db"
    conn = open_db(newer)
    with write_transaction(conn):
        conn.execute("INSERT INTO schema_migrations (version, name, applied_at) VALUES (42, 'v0042_x', 'now')")
    conn.close()
    assert main(["history", "list", "--db", str(newer)]) == 2
    assert "newer than this retailmap" in capsys.readouterr().err


def test_revisit_refuses_other_parameters(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A revisit regenerated with other store parameters than DIR1's is refused with one line."""
    d1 = tmp_path / "d1"
    assert main(["simulate", "--out", str(d1), "--seed", "2", "--store-only"]) == 0
    cfg = tmp_path / "c.toml"
    cfg.write_text("[store]\nglass_sections = 0\n")
    capsys.readouterr()
    assert main(["simulate", "--out", str(tmp_path / "d2"), "--revisit", str(d1), "--seed", "3", "--config",
                 str(cfg), "--store-only"]) == 2  # fmt: skip
    assert "regenerated store differs" in capsys.readouterr().err
    assert main(["simulate", "--out", str(tmp_path / "d3"), "--revisit", str(d1), "--seed", "3", "--store-only"]) == 0
    truth = json.loads((tmp_path / "d3" / "truth.json").read_text())
    assert truth["changes"]["seed"] == 3 and (tmp_path / "d3" / "planogram_db" / "planogram.csv").exists()
