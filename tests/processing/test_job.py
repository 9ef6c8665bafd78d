"""End-to-end: a simulated model-store run processed into a department map, scored against its truth."""

import csv
import json
import shutil

import pytest

from retailmap.cli import main
from retailmap.processing.job import process_run
from retailmap.processing.params import ProcessParams, StageParams


@pytest.fixture(scope="module")
def processed(model_run, tmp_path_factory):
    out = tmp_path_factory.mktemp("processed") / "run"
    res = process_run(
        model_run["bundle"],
        model_run["map"],
        model_run["catalog"],
        out,
        params=StageParams(process=ProcessParams(workers=2)),
        truth_path=model_run["truth"],
    )
    return res, out


def test_run_dir_files(processed):
    """RUN_DIR holds every promised file; the CSV rows are the JSON spans; the report counts every frame."""
    _, out = processed
    for name in (
        "virtual_map.json",
        "departments.json",
        "departments.csv",
        "report.json",
        "department_map.png",
        "virtual_map.png",
        "poses.csv",
    ):
        assert (out / name).stat().st_size > 100, name
    dep = json.loads((out / "departments.json").read_text())
    rows = list(csv.DictReader((out / "departments.csv").read_text().splitlines()))
    spans = sum(len(s["departments"]) for s in dep["sides"])
    gaps = sum(len(s["not_filmed"]) for s in dep["sides"])
    assert len(rows) == spans + gaps and spans > 10
    assert sum(r["department_id"] == "not_filmed" for r in rows) == gaps
    rep = json.loads((out / "report.json").read_text())
    cov = rep["coverage"]
    assert cov["sides_total"] == len(dep["sides"]) == len(cov["per_side"])
    assert cov["sides_filmed"] == sum(p["filmed_fraction"] >= 0.9 for p in cov["per_side"])
    assert len([w for w in rep["warnings"] if w.startswith("side ")]) == cov["sides_total"] - cov["sides_filmed"]
    loc = rep["localization"]
    assert loc["scan_matching"] and loc["scans_matched"] > 0.9 * (
        loc["scans_matched"] + sum(loc["scans_rejected"].values())
    )
    fr = rep["frames"]
    assert fr["used"] + sum(fr["skipped"].values()) == fr["total"]
    assert 0 < fr["rescaled"] < fr["used"]  # the robot swerves round the box and turns at end-stands
    assert rep["seconds"] > 0 and rep["version"] == 3
    st = rep["stages_s"]  # every stage ran and was timed; the main-process stages fit in the wall time
    assert all(st[k] > 0 for k in ("decode", "admission", "sift", "search", "voting", "placement", "rendering"))
    main_process = sum(v for k, v in st.items() if k not in ("sift", "search", "voting", "verification", "wall"))
    assert main_process <= st["wall"] + 1e-3


def test_model_store_accuracy(processed):
    """The model store's departments come out within the paper's numbers (targets are in the benchmarks)."""
    m = processed[0].report.metrics
    assert m["department_length_error_pct"] < 12.25  # paper Table II
    assert max(m["shelf_labelling_error_pct"].values()) < 35.0  # paper Table III's worst department
    assert m["classification_accuracy_pct"] > 86.84  # paper
    assert m["recognized_objects_ratio"] > 0.8
    assert m["localization_error_m"] < 0.1


def test_evaluate_cli_reproduces_report(processed, model_run, tmp_path, capsys):
    """`retailmap evaluate` on RUN_DIR gives the same metrics as the report and prints the table."""
    res, out = processed
    assert main(["evaluate", str(out), "--truth", str(model_run["truth"]), "--json", str(tmp_path / "m.json")]) == 0
    text = capsys.readouterr().out
    assert "| department |" in text and "Cereal" in text
    m = json.loads((tmp_path / "m.json").read_text())
    for key in (
        "department_length_error_pct",
        "department_length_error_cm",
        "shelf_labelling_error_pct",
        "classification_accuracy_pct",
        "recognized_objects_ratio",
        "localization_error_m",
    ):
        assert m[key] == res.report.metrics[key], key


def test_bad_upload_leaves_run_dir_untouched(processed, model_run, tmp_path, capsys):
    """A broken upload (poses going backwards) fails with one line, exit 2, and the old RUN_DIR intact."""
    _, out = processed
    before = sorted(p.name for p in out.iterdir())
    bad = tmp_path / "bad"
    shutil.copytree(model_run["bundle"], bad)
    lines = (bad / "poses.csv").read_text().splitlines()
    lines[5], lines[6] = lines[6], lines[5]
    (bad / "poses.csv").write_text("\n".join(lines) + "\n")
    code = main(
        [
            "process",
            str(bad),
            "--map",
            str(model_run["map"]),
            "--catalog",
            str(model_run["catalog"]),
            "--out",
            str(out),
            "--workers",
            "1",
        ]
    )
    err = capsys.readouterr().err.strip()
    assert code == 2 and "poses.csv" in err and "\n" not in err
    assert sorted(p.name for p in out.iterdir()) == before


def test_truth_catalog_mismatch(model_run, tmp_path, capsys):
    """A truth file whose departments are not in the catalog is refused before any work."""
    truth = json.loads(model_run["truth"].read_text())
    truth["sides"][0]["departments"][0]["department_id"] = "garden"
    (tmp_path / "t.json").write_text(json.dumps(truth))
    code = main(
        [
            "process",
            str(model_run["bundle"]),
            "--map",
            str(model_run["map"]),
            "--catalog",
            str(model_run["catalog"]),
            "--out",
            str(tmp_path / "r"),
            "--truth",
            str(tmp_path / "t.json"),
        ]
    )
    assert code == 2 and "garden" in capsys.readouterr().err
    assert not (tmp_path / "r").exists()


@pytest.mark.parametrize(
    ("ratio", "factor"), [(1.0, 1.0), (1.08, 1.0), (0.93, 1.0), (1.5, 1.5), (0.6, 0.6), (2.4, None), (0.3, None)]
)
def test_frames_brought_to_library_scale(ratio, factor):
    """Near the shelf offset a frame is used as it is; off it, resized by depth / offset; too far off, skipped."""
    from retailmap.processing.admission import scale_factor

    p = ProcessParams()
    assert scale_factor(ratio, p.rescale_tolerance, p.max_rescale) == factor
    with pytest.raises(ValueError, match="max_rescale"):
        ProcessParams(max_rescale=0.5)


def test_truncated_upload_warns_and_marks_sides_not_filmed(model_run, tmp_path, capsys):
    """An upload cut after a third of its poses: the sides driven later warn (stderr, report) and are 'not filmed'."""
    cut = tmp_path / "cut"
    shutil.copytree(model_run["bundle"], cut)
    lines = (cut / "poses.csv").read_text().splitlines()
    (cut / "poses.csv").write_text("\n".join(lines[: 1 + (len(lines) - 1) // 3]) + "\n")
    out = tmp_path / "run"
    args = ["process", str(cut), "--map", str(model_run["map"]), "--catalog", str(model_run["catalog"])]
    assert main([*args, "--out", str(out), "--workers", "2"]) == 0
    err = capsys.readouterr().err
    rep = json.loads((out / "report.json").read_text())
    cov = rep["coverage"]
    unfilmed = [p["side_id"] for p in cov["per_side"] if p["filmed_fraction"] < 0.9]
    assert cov["sides_filmed"] <= cov["sides_total"] - 4 and len(unfilmed) >= 4
    for side_id in unfilmed:
        assert f"side {side_id} filmed" in err
        assert any(w.startswith(f"side {side_id} filmed") for w in rep["warnings"])
    dep = json.loads((out / "departments.json").read_text())
    never = [s for s in dep["sides"] if s["filmed_fraction"] == 0.0]
    assert never and all(not s["departments"] for s in never)
    assert all(sum(g["length_m"] for g in s["not_filmed"]) == pytest.approx(s["length_m"], abs=1e-3) for s in never)
    rows = list(csv.DictReader((out / "departments.csv").read_text().splitlines()))
    assert {int(r["side_id"]) for r in rows if r["department_name"] == "not filmed"} >= {s["side_id"] for s in never}
    assert dep["not_filmed_m"] > sum(s["length_m"] for s in never) - 1e-3
