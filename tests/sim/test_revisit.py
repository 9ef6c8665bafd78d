"""``simulate --revisit``: seeded changes (same seed, same changes) that keep the layout and catalog."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from retailmap.cli import main
from retailmap.documents.truth import write_truth
from retailmap.errors import ConfigError, TruthError
from retailmap.memory.db import open_db, write_transaction
from retailmap.sim import preset
from retailmap.sim.revisit import RevisitParams, revisit_store
from retailmap.sim.revisit_files import load_base_store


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


def test_revisit_refuses_other_parameters(store0: dict[str, Any], tmp_path: Path) -> None:
    """A base store regenerated with other store parameters than it was made with is refused with one line."""
    write_truth(store0["truth"], tmp_path / "truth.json")
    store, _ = load_base_store(tmp_path)
    assert len(store.placements) == len(store0["truth"]["products"])
    with pytest.raises(TruthError, match="regenerated store differs in 'glass'") as err:
        load_base_store(tmp_path, preset("model", glass_sections=0))
    assert "\n" not in str(err.value)
