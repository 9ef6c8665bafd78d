"""The two-run story on a small store: simulate, process, history add; simulate --revisit, process, history add;
changes; find; compliance. The fast variant stands perfect perception (runs written from the truth) in for
``process``; the slow one processes the simulated uploads."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from retailmap.cli import main
from retailmap.memory.db import connect, write_transaction

from .synth import detections_only, write_synthetic_run

SMALL = """[store]
floor_width_m = 8.0
floor_depth_m = 7.5
unit_rows = 2
unit_cols = 1
perimeter_walls = ["top"]
perimeter_sections = 4

[revisit]
facings_emptied = 4
product_swaps = 2
"""


def _story(tmp: Path, *, process: bool) -> dict[str, Path]:
    cfg = tmp / "small.toml"
    cfg.write_text(SMALL)
    d1, d2, db = tmp / "day1", tmp / "day2", tmp / "store.db"
    only = [] if process else ["--store-only"]
    assert (
        main(["simulate", "--out", str(d1), "--seed", "5", "--config", str(cfg), "--fps", "2", "--no-bag", *only]) == 0
    )
    assert main(["simulate", "--out", str(d2), "--revisit", str(d1), "--seed", "6", "--config", str(cfg), "--fps",
                 "2", "--no-bag", *only]) == 0  # fmt: skip
    runs = []
    for d in (d1, d2):
        run = tmp / f"{d.name}_run"
        if process:
            assert main(["process", str(d / "upload"), "--map", str(d / "map.yaml"), "--catalog",
                         str(d / "planogram_db"), "--out", str(run), "--section-width", "0.9"]) == 0  # fmt: skip
        else:
            truth = json.loads((d / "truth.json").read_text())
            write_synthetic_run(truth, run, map_path=d / "map.yaml", catalog_path=d / "planogram_db", seed=1)
        assert main(["history", "add", str(run), "--db", str(db), "--store", "small"]) == 0
        runs.append(run)
    out = tmp / "changes"
    # synthetic runs have no frames to show a gap empty: the fast story judges gaps on the detections alone
    verify = [] if process else ["--config", str(detections_only(tmp))]
    assert main(["changes", "--db", str(db), "--store", "small", "--out", str(out), "--truth",
                 str(d2 / "truth.json"), *verify]) == 0  # fmt: skip
    emptied = json.loads((d2 / "truth.json").read_text())["changes"]["emptied"][0]["product_id"]
    assert main(["find", emptied, "--db", str(db), "--store", "small", "--json", str(tmp / "find.json")]) == 0
    comp = tmp / "compliance"
    assert main(["compliance", str(runs[1]), "--planogram", str(d2 / "planogram_db" / "planogram.csv"), "--out",
                 str(comp)]) == 0  # fmt: skip
    return {"changes": out, "compliance": comp, "find": tmp / "find.json", "truth": d2 / "truth.json"}


def _check(paths: dict[str, Path], dept_goal: float, gap_goal: float) -> None:
    m = json.loads((paths["changes"] / "metrics.json").read_text())
    assert m["department_change_precision_pct"] >= dept_goal and m["department_change_recall_pct"] >= dept_goal
    assert m["gap_precision_pct"] >= gap_goal and m["gap_recall_pct"] >= gap_goal
    assert (paths["changes"] / "change_map.png").stat().st_size > 10_000
    comp = json.loads((paths["compliance"] / "compliance.json").read_text())
    truth = json.loads(paths["truth"].read_text())["changes"]
    # the plan is day 1's stocking: the emptied facings are missing, the exchanged ones misplaced
    assert comp["summary"]["missing"] >= len(truth["emptied"])
    assert comp["summary"]["misplaced"] + comp["summary"]["wrong_department"] >= len(truth["products_moved"])
    assert 50 < comp["summary"]["compliance_pct"] < 100
    found = json.loads(paths["find"].read_text())
    assert found["matches"] and found["drive_m"] > 0


def test_story_fast(tmp_path: Path) -> None:
    """Every command of the story runs on a small store; with perfect perception the changes score 100 %."""
    paths = _story(tmp_path, process=False)
    _check(paths, 100.0, 100.0)
    comp = json.loads((paths["compliance"] / "compliance.json").read_text())
    truth = json.loads(paths["truth"].read_text())["changes"]
    missing = [i["position"] for i in comp["issues"] if i["kind"] == "missing"]
    for e in truth["emptied"]:  # every emptied facing is reported missing where it was
        assert min(abs(x - e["position"][0]) + abs(y - e["position"][1]) for x, y in missing) < 0.05


@pytest.mark.slow
def test_story_processed(tmp_path: Path) -> None:
    """The story with the simulated uploads processed (minutes): the issue's goals on one seed. ``history add``
    stored the revisit's gap verdicts; with them deleted, ``changes`` looks at the frames again and writes the
    same report."""
    paths = _story(tmp_path, process=True)
    _check(paths, 95.0, 90.0)
    with connect(tmp_path / "store.db") as conn:
        assert conn.execute("SELECT COUNT(*) FROM run_facing_views").fetchone()[0] > 0
        with write_transaction(conn):
            conn.execute("DELETE FROM run_facing_views")
    again = tmp_path / "changes_from_frames"
    assert main(["changes", "--db", str(tmp_path / "store.db"), "--store", "small", "--out", str(again)]) == 0
    for name in ("changes.json", "changes.csv", "change_map.png"):
        assert (again / name).read_bytes() == (paths["changes"] / name).read_bytes(), name
