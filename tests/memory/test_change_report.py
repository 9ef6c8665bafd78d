"""The change report of a recorded store (``changes`` on the database): what was not compared or not verified
is said (stretches not filmed, rows hidden by the box, facings without frames), never reported as a change."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from retailmap.cli import main

from .synth import detections_only, write_synthetic_run


def test_unchanged_store_reports_nothing(store0: dict[str, Any], tmp_path: Path) -> None:
    """Runs of an unchanged store, each side shifted by up to 8 cm (about a facing), one with a stretch hidden
    by the box and one side not filmed: no change is reported; the hidden stretch and the unfilmed side are
    warnings. With the frames to look at (here: none, the runs are synthetic) the hidden row's facings are
    judged one by one: each listed as not seen, none a gap."""
    kw = {"map_path": store0["map"], "catalog_path": store0["catalog"], "jitter_m": 0.08}
    db, out = tmp_path / "s.db", tmp_path / "changes"
    for i, extra in enumerate([{}, {}, {"occlude": (0, 0, 1.0, 1.8), "skip_sides": (5,)}]):
        run = write_synthetic_run(store0["truth"], tmp_path / f"r{i}", seed=i, **kw, **extra)  # type: ignore[arg-type]
        assert main(["history", "add", str(run), "--db", str(db), "--store", "s"]) == 0
    assert main(["changes", "--db", str(db), "--store", "s", "--out", str(out), "--config",
                 str(detections_only(tmp_path))]) == 0  # fmt: skip
    doc = json.loads((out / "changes.json").read_text())
    assert doc["summary"] == {
        "department_changes": 0, "products_moved": 0, "gaps": 0, "new_products": 0, "possible_moves": 0,
        "not_seen_facings": 0, "first_seen": 0,
    }  # fmt: skip
    assert any("side 0 level 0" in w for w in doc["warnings"])
    assert [(u["side_id"], u["level"]) for u in doc["not_seen"]] == [(0, 0)]
    assert doc["not_seen"][0]["start_m"] >= 1.0 - 0.2 and doc["not_seen"][0]["end_m"] <= 1.8 + 0.2
    assert any("not segmented" in w and "5" in w for w in doc["warnings"])
    assert [(nf["side_id"], nf["start_m"]) for nf in doc["not_filmed"]] == [(5, 0.0)]
    assert doc["gap_tolerance"]["tolerance_m"] >= 0.01
    assert main(["changes", "--db", str(db), "--store", "s", "--out", str(tmp_path / "looked")]) == 0
    looked = json.loads((tmp_path / "looked" / "changes.json").read_text())
    assert looked["gaps"] == [] and looked["summary"]["gaps"] == 0
    facings = [u for u in looked["not_seen"] if "reason" in u]
    assert len(facings) == doc["not_seen"][0]["facings"] == looked["summary"]["not_seen_facings"]
    assert {(u["side_id"], u["level"], u["reason"]) for u in facings} == {(0, 0, "no_frames")}


def test_single_missed_facing_without_frames_is_listed_not_a_gap(store0: dict[str, Any], tmp_path: Path) -> None:
    """One confirmed facing unseen among seen neighbours is a gap candidate; the run has no upload to show it
    empty, so it is listed in ``not_seen`` (reason ``no_frames``) at its side, level and place, with a warning,
    and no gap is reported."""
    kw = {"map_path": store0["map"], "catalog_path": store0["catalog"]}
    db, out = tmp_path / "s.db", tmp_path / "changes"
    q = store0["truth"]["products"][10]
    c = (q["start_m"] + q["end_m"]) / 2
    for i, extra in enumerate([{}, {"occlude": (q["side_id"], q["level"], c - 0.01, c + 0.01)}]):
        run = write_synthetic_run(store0["truth"], tmp_path / f"r{i}", seed=i, **kw, **extra)  # type: ignore[arg-type]
        assert main(["history", "add", str(run), "--db", str(db), "--store", "s"]) == 0
    assert main(["changes", "--db", str(db), "--store", "s", "--out", str(out)]) == 0
    doc = json.loads((out / "changes.json").read_text())
    assert doc["gaps"] == []
    facings = [u for u in doc["not_seen"] if "reason" in u]
    assert [(u["side_id"], u["level"], u["expected_product_id"], u["reason"]) for u in facings] == [
        (q["side_id"], q["level"], q["product_id"], "no_frames")
    ]
    assert abs(facings[0]["position"][0] - q["position"][0]) + abs(facings[0]["position"][1] - q["position"][1]) < 1e-3
    assert any("not verified in the run's frames" in w for w in doc["warnings"])
    assert "not_seen,no_frames" in (out / "changes.csv").read_text()
