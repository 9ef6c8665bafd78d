"""``retailmap upload-info``: summarizes good uploads, exits 2 with one line on bad ones."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from upload_fixtures import Run

from retailmap.cli import main
from retailmap.upload.any_upload import upload_kind
from retailmap.upload.bundle_writer import write_bundle
from retailmap.upload.rosbag import write_bag


def test_upload_info_on_bundle_and_bag(run: Run, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Both forms are recognized and summarized with the same counts; --decode counts every frame."""
    write_bundle(tmp_path / "b", run.frames(), run.poses, run.scans, run.camera, fps=4.0)
    write_bag(tmp_path / "g", run.frames(), run.poses, run.scans, run.camera)
    assert upload_kind(tmp_path / "b") == "bundle" and upload_kind(tmp_path / "g") == "bag"
    out = []
    for name in ("b", "g"):
        assert main(["upload-info", str(tmp_path / name), "--decode"]) == 0
        out.append(json.loads(capsys.readouterr().out))
    for o in out:
        assert o["frames"] == o["frames_decoded"] == run.n_frames
        assert o["poses"] == len(run.poses) and o["scans"] == len(run.scans)
        assert o["frames_outside_pose_span"] == 0
    assert out[0]["format"] == "retailmap-bundle" and out[1]["format"] == "rosbag2"


def test_upload_info_bad_input_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A folder that is no upload gives exit code 2 and a one-line message naming it."""
    (tmp_path / "empty").mkdir()
    assert main(["upload-info", str(tmp_path / "empty")]) == 2
    err = capsys.readouterr().err.strip()
    assert "empty: neither a bundle folder" in err and "\n" not in err
