import json

import pytest

from retailmap.cli import main


def test_map_info(shared_data, capsys):
    """map-info prints the size of a real map."""
    assert main(["map-info", str(shared_data / "maps/aws_bookstore/map.yaml")]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["width_cells"] == 384 and out["resolution_m"] == 0.05


def test_missing_map_is_one_line_error(tmp_path, capsys):
    """A missing map gives exit code 2 and a one-line message, no traceback."""
    assert main(["map-info", str(tmp_path / "none.yaml")]) == 2
    err = capsys.readouterr().err.strip()
    assert "not found" in err and "\n" not in err


@pytest.mark.slow
def test_demo_writes_everything(tmp_path, capsys):
    """`retailmap demo` runs the whole story and writes the four images and the processed run."""
    assert main(["demo", "--out", str(tmp_path / "demo"), "--workers", "2"]) == 0
    out = capsys.readouterr().out
    assert "classification accuracy" in out
    for name in (
        "route.png",
        "shelves.png",
        "department_map.png",
        "virtual_map.png",
        "run/report.json",
        "store/truth.json",
        "store/upload/video.mp4",
    ):
        assert (tmp_path / "demo" / name).exists(), name
