"""The report.json document: round trip, the version 1 spelling still read, bad files refused."""

import json

import pytest

from retailmap.documents.report import (
    FrameCounts,
    ReportInputs,
    RunReport,
    StageTimings,
    read_report,
    write_report,
)
from retailmap.errors import InputError

REPORT = RunReport(
    inputs=ReportInputs("up", "map.yaml", "cat", None),
    frames=FrameCounts(total=10, used=7, skipped={"no_side": 2, "blurred": 1}, rescaled=3),
    detections=40,
    objects=12,
    sides_with_departments=5,
    sides_total=8,
    timings_s={"library": 1.5, "frames": 2.0},
    frames_per_second=3.5,
    workers=2,
    warnings=("w",),
    metrics={"recognized_objects_ratio": 0.9, "localization_error_m": 0.02},
    seconds=4.0,
    stages_s=StageTimings(decode=0.25, sift=1.5, search=0.5, rendering=0.125, wall=4.0),
)


def test_round_trip(tmp_path):
    """Written and read back, a report is the same record; skip reasons are written sorted."""
    path = write_report(REPORT, tmp_path / "report.json")
    doc = json.loads(path.read_text())
    assert doc["version"] == 3 and list(doc["frames"]["skipped"]) == ["blurred", "no_side"]
    assert doc["stages_s"]["sift"] == 1.5 and doc["stages_s"]["wall"] == 4.0 and doc["stages_s"]["voting"] == 0.0
    assert read_report(path) == REPORT


def test_version_2_is_read(tmp_path):
    """A version 2 report (no per-stage seconds) reads back with ``stages_s`` None, everything else kept."""
    doc = REPORT.to_json()
    doc["version"] = 2
    del doc["stages_s"]
    (tmp_path / "r.json").write_text(json.dumps(doc))
    back = read_report(tmp_path / "r.json")
    assert back.stages_s is None and back.frames == REPORT.frames and back.timings_s == REPORT.timings_s


def test_version_1_keys_are_read(tmp_path):
    """An unversioned (version 1) report's -ise metrics keys come back under the current names."""
    doc = REPORT.to_json()
    del doc["version"]
    doc["metrics"] = {"recognised_objects_ratio": 0.9, "localisation_error_m": 0.02}
    (tmp_path / "r.json").write_text(json.dumps(doc))
    assert read_report(tmp_path / "r.json").metrics == REPORT.metrics


def test_bad_reports(tmp_path):
    """Missing, non-JSON, future-version and incomplete files raise InputError naming the file."""
    with pytest.raises(InputError, match="not found"):
        read_report(tmp_path / "none.json")
    (tmp_path / "bad.json").write_text("{")
    with pytest.raises(InputError, match=r"bad\.json"):
        read_report(tmp_path / "bad.json")
    (tmp_path / "v9.json").write_text('{"version": 9}')
    with pytest.raises(InputError, match="version"):
        read_report(tmp_path / "v9.json")
    (tmp_path / "part.json").write_text('{"version": 2, "frames": {}}')
    with pytest.raises(InputError, match="malformed"):
        read_report(tmp_path / "part.json")
    doc = REPORT.to_json()
    doc["stages_s"]["warp"] = 1.0  # a stage this version does not know
    (tmp_path / "part.json").write_text(json.dumps(doc))
    with pytest.raises(InputError, match="malformed"):
        read_report(tmp_path / "part.json")
