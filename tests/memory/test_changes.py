"""Change rules: a revisit's seeded changes are found from perfect-perception runs; tolerances, moves, new products."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import cv2
import pytest

from retailmap.cli import main
from retailmap.config import params_from_config
from retailmap.documents.truth import dumps_truth
from retailmap.errors import ConfigError
from retailmap.memory.changes import ChangeParams, compare
from retailmap.memory.confidence import ConfidenceParams, StoreState, fold_run
from retailmap.memory.diff import department_changes
from retailmap.memory.gaps import GapParams
from retailmap.memory.run_docs import read_run
from retailmap.sim.revisit import RevisitParams, revisit_store
from retailmap.sim.truth import truth_document

from .synth import detections_only, write_synthetic_run


def _truth(store: Any, changes: dict[str, Any] | None = None) -> dict[str, Any]:
    doc: dict[str, Any] = json.loads(dumps_truth(truth_document(store)))
    if changes is not None:
        doc["changes"] = changes
    return doc


def _two_runs(store0: dict[str, Any], tmp: Path, seed: int, params: RevisitParams | None = None) -> tuple[Path, Path]:
    changed, changes = revisit_store(store0["store"], params, seed)
    truth2 = _truth(changed, changes)
    (tmp / "truth2.json").write_text(json.dumps(truth2))
    kw = {"map_path": store0["map"], "catalog_path": store0["catalog"]}
    r1 = write_synthetic_run(store0["truth"], tmp / "r1", seed=1, **kw)
    r2 = write_synthetic_run(truth2, tmp / "r2", seed=2, **kw)
    return r1, r2


def test_diff_kinds() -> None:
    """Hand-checked labellings give each kind once, with the metres gained and lost."""
    before = {0: [("a", 0.0, 1.8), ("b", 1.8, 3.6)], 1: [("c", 0.0, 0.9), ("d", 0.9, 2.7)]}
    after = {0: [("a", 0.0, 2.7), ("b", 2.7, 3.6)], 1: [("d", 0.0, 1.8), ("e", 1.8, 2.7)]}
    got = {(c.side_id, c.department_id): (c.kind, round(c.gained_m, 2), round(c.lost_m, 2))
           for c in department_changes(before, after, 0.45)}  # fmt: skip
    assert got == {
        (0, "a"): ("grown", 0.9, 0.0),
        (0, "b"): ("shrunk", 0.0, 0.9),
        (1, "c"): ("removed", 0.0, 0.9),
        (1, "d"): ("moved", 0.9, 0.9),
        (1, "e"): ("added", 0.9, 0.0),
    }
    jitter = {0: [("a", 0.0, 1.95), ("b", 1.95, 3.6)]}
    assert department_changes(before, jitter, 0.45) == []


@pytest.mark.parametrize("seed", [3, 4])
def test_revisit_changes_found(store0: dict[str, Any], tmp_path: Path, seed: int) -> None:
    """With perfect perception every seeded department change, moved product and emptied facing is reported."""
    r1, r2 = _two_runs(store0, tmp_path, seed)
    db, out = tmp_path / "s.db", tmp_path / "changes"
    for r in (r1, r2):
        assert main(["history", "add", str(r), "--db", str(db), "--store", "s"]) == 0
    assert main(["changes", "--db", str(db), "--store", "s", "--out", str(out), "--truth",
                 str(tmp_path / "truth2.json"), "--config", str(detections_only(tmp_path))]) == 0  # fmt: skip
    m = json.loads((out / "metrics.json").read_text())
    assert m["department_changes_true"] >= 4
    assert m["department_change_precision_pct"] == 100.0 and m["department_change_recall_pct"] == 100.0
    assert m["gaps_true"] == 4 and m["gap_precision_pct"] == 100.0 and m["gap_recall_pct"] == 100.0
    assert m["product_move_precision_pct"] == 100.0 and m["product_move_recall_pct"] == 100.0
    doc = json.loads((out / "changes.json").read_text())
    assert {mv["evidence"] for mv in doc["products_moved"]} == {"exchange"} and doc["possible_moves"] == []
    assert doc["version"] == 1 and doc["compared_with_runs"] == [1] and doc["run"]["seq"] == 2
    rows = (out / "changes.csv").read_text().splitlines()
    assert len(rows) == 1 + sum(doc["summary"].values())
    img = cv2.imread(str(out / "change_map.png"))
    assert img is not None and img.shape[1] > 1000


def _compare(base: Path, latest: Path) -> tuple[list[Any], Any]:
    """Fold ``base`` into an empty state and compare ``latest`` with it (the library path of ``changes``)."""
    r0, r1 = read_run(base), read_run(latest)
    state, _ = fold_run(StoreState(), 1, r0.sides, r0.spans, r0.objects)
    _d, _m, gaps, _n, tol, _w, _u, _f = compare(
        state, r0.sides, r1.spans, r1.objects, ChangeParams(), ConfidenceParams()
    )
    return gaps, tol


@pytest.mark.parametrize("noise", [0.003, 0.008])
def test_gap_tolerance_follows_measured_noise(store0: dict[str, Any], tmp_path: Path, noise: float) -> None:
    """Object ends jittered by Gaussian noise (each side also shifted by up to 8 cm): the measured noise follows
    the true residual spread within 25 %, an unchanged store gets no gap, one hidden facing is the only gap."""
    truth = store0["truth"]
    kw = {"map_path": store0["map"], "catalog_path": store0["catalog"], "jitter_m": 0.08, "edge_noise_m": noise}
    q = truth["products"][10]
    c = (q["start_m"] + q["end_m"]) / 2
    r0 = write_synthetic_run(truth, tmp_path / "r0", seed=10, **kw)
    r1 = write_synthetic_run(truth, tmp_path / "r1", seed=11, **kw)
    hide = (q["side_id"], q["level"], c - 0.01, c + 0.01)
    r2 = write_synthetic_run(truth, tmp_path / "r2", seed=12, occlude=hide, **kw)
    gaps, tol = _compare(r0, r1)
    # residual of one end: both runs' end noise plus both runs' 5 mm uniform per-object shift (sd 0.01 / sqrt 12)
    expected = math.sqrt(2 * noise**2 + 2 * 0.01**2 / 12)
    assert tol.noise_m is not None and abs(tol.noise_m - expected) < 0.25 * expected
    assert tol.tolerance_m == pytest.approx(3 * tol.noise_m)
    assert gaps == []
    gaps, _ = _compare(r0, r2)
    assert [(g.slot.side_id, g.slot.level, g.slot.product_id) for g in gaps] == [
        (q["side_id"], q["level"], q["product_id"])
    ]


def test_gap_rules_are_one_sub_table_of_changes(tmp_path: Path) -> None:
    """[changes.gaps] sets the gap rules held by ChangeParams (one loader, one copy of the fields); a gap key left in
    [changes] is refused with the table it belongs in, a bad value in the sub-table is refused by name."""
    cfg = tmp_path / "c.toml"
    cfg.write_text("[changes]\nmin_move_m = 0.5\n\n[changes.gaps]\nnoise_sigmas = 4.0\nmax_missing_facings = 3\n")
    p = params_from_config(ChangeParams, cfg, "changes")
    assert p.min_move_m == 0.5
    assert p.gaps == GapParams(noise_sigmas=4.0, max_missing_facings=3)
    assert params_from_config(ChangeParams, None, "changes").gaps == GapParams()
    cfg.write_text("[changes]\nnoise_sigmas = 4.0\n")
    with pytest.raises(ConfigError, match="'noise_sigmas' belongs in its sub-table 'gaps'"):
        params_from_config(ChangeParams, cfg, "changes")
    cfg.write_text("[changes.gaps]\nmax_missing_facings = 0\n")
    with pytest.raises(ConfigError, match=r"\[changes\].*max_missing_facings must be >= 1"):
        params_from_config(ChangeParams, cfg, "changes")
    cfg.write_text("[changes]\ngaps = 3\n")
    with pytest.raises(ConfigError, match="'gaps' must be a sub-table"):
        params_from_config(ChangeParams, cfg, "changes")


def test_uncorroborated_move_is_only_possible(store0: dict[str, Any], tmp_path: Path) -> None:
    """One facing read (p = 0.9) as a product X seen at all its other places but one on a side the run did not
    film is a possible move (evidence ``none``), not a move; reading the replaced product at that place of X as
    well (an exchange) makes both confirmed moves."""
    truth = store0["truth"]
    kw = {"map_path": store0["map"], "catalog_path": store0["catalog"]}
    j = 0
    skipped, x = truth["products"][j]["side_id"], truth["products"][j]["product_id"]
    i = next(i for i, q in enumerate(truth["products"]) if q["side_id"] != skipped and q["product_id"] != x)
    y = truth["products"][i]["product_id"]
    misread = json.loads(json.dumps(truth))
    misread["products"][i]["product_id"] = x
    swapped = json.loads(json.dumps(misread))
    swapped["products"][j]["product_id"] = y
    for name, latest, skip in (("misread", misread, (skipped,)), ("swapped", swapped, ())):
        db, out = tmp_path / f"{name}.db", tmp_path / name
        for k, (doc_in, sk) in enumerate([(truth, ()), (latest, skip)]):
            run = write_synthetic_run(doc_in, tmp_path / f"{name}{k}", seed=k, skip_sides=sk, **kw)  # type: ignore[arg-type]
            assert main(["history", "add", str(run), "--db", str(db), "--store", "s"]) == 0
        assert main(["changes", "--db", str(db), "--store", "s", "--out", str(out)]) == 0
        doc = json.loads((out / "changes.json").read_text())
        moved = [(m["product_id"], m["replaced_product_id"], m["evidence"]) for m in doc["products_moved"]]
        possible = [(m["product_id"], m["replaced_product_id"], m["evidence"]) for m in doc["possible_moves"]]
        if name == "misread":
            assert moved == [] and possible == [(x, y, "none")]
            assert doc["summary"]["products_moved"] == 0 and doc["summary"]["possible_moves"] == 1
            assert doc["possible_moves"][0]["from"]["side_id"] == skipped
        else:
            assert sorted(moved) == sorted([(x, y, "exchange"), (y, x, "exchange")]) and possible == []
        csv_kinds = [r.split(",")[1] for r in (out / "changes.csv").read_text().splitlines()[1:]]
        assert csv_kinds.count("possibly_moved") == len(possible) and csv_kinds.count("moved") == len(moved)


def test_new_product_only_where_earlier_runs_saw_the_shelf(store0: dict[str, Any], tmp_path: Path) -> None:
    """A product the store never held is new to the store where the earlier run saw the shelf (mid-side, on its
    level); where that run's film of the side started later (its first facings) nothing is compared: first seen."""
    truth = store0["truth"]
    kw = {"map_path": store0["map"], "catalog_path": store0["catalog"]}
    side = truth["products"][0]["side_id"]
    row = sorted((q for q in truth["products"] if q["side_id"] == side and q["level"] == 0), key=lambda q: q["start_m"])
    first, mid = row[0], row[len(row) // 2]
    pid = first["product_id"]
    latest = json.loads(json.dumps(truth))
    for q in latest["products"]:
        if (q["side_id"], q["level"], q["start_m"]) == (side, 0, mid["start_m"]):
            q["product_id"] = pid
    base = json.loads(json.dumps(truth))
    base["products"] = [
        q for q in base["products"]
        if q["product_id"] != pid
        and not (q["side_id"] == side and q["start_m"] < first["end_m"])
        and not (q["side_id"] == side and q["level"] == 0 and q["start_m"] == mid["start_m"])
    ]  # fmt: skip
    cover: dict[tuple[int, int], tuple[float, float]] = {}  # per side and level, what the base run confirmed
    for q in base["products"]:
        a, b = cover.get((q["side_id"], q["level"]), (math.inf, -math.inf))
        cover[(q["side_id"], q["level"])] = (min(a, q["start_m"]), max(b, q["end_m"]))
    held = {q["product_id"] for q in base["products"]}
    unheld = [q for q in latest["products"] if q["product_id"] not in held]

    def inside(q: dict[str, Any]) -> bool:
        lo, hi = cover.get((q["side_id"], q["level"]), (math.inf, -math.inf))
        return bool(lo <= (q["start_m"] + q["end_m"]) / 2 <= hi)

    expected = {(q["side_id"], q["level"], round(q["start_m"], 4)) for q in unheld if inside(q)}
    first_seen = {(q["side_id"], q["level"], round(q["start_m"], 4)) for q in unheld if not inside(q)}
    assert (side, 0, round(mid["start_m"], 4)) in expected and (side, 0, round(first["start_m"], 4)) not in expected
    db, out = tmp_path / "s.db", tmp_path / "changes"
    for k, doc_in in enumerate([base, latest]):
        run = write_synthetic_run(doc_in, tmp_path / f"r{k}", seed=k, **kw)  # type: ignore[arg-type]
        assert main(["history", "add", str(run), "--db", str(db), "--store", "s"]) == 0
    assert main(["changes", "--db", str(db), "--store", "s", "--out", str(out)]) == 0
    doc = json.loads((out / "changes.json").read_text())
    assert {n["reason"] for n in doc["new_products"]} <= {"new_to_store"}
    assert {(n["side_id"], n["level"], round(n["start_m"], 4)) for n in doc["new_products"]} == expected
    # the product at the place the base run never saw is listed as first seen, not as new
    assert (side, 0, round(first["start_m"], 4)) in first_seen
    got = {(f["side_id"], f["level"], round(f["start_m"], 4)) for f in doc["first_seen"] if f["kind"] == "product"}
    assert got == first_seen
