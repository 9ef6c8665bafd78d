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


def test_process_section_width_option(tmp_path, capsys):
    """--section-width turns on snapping to the store's sections; a nonsense width is a one-line error, exit 2."""
    from retailmap.cli.process_cmd import stage_params

    assert stage_params(None, 1).segmentation.section_width_m is None
    assert stage_params(None, 1, 1.22).segmentation.section_width_m == 1.22
    cfg = tmp_path / "p.toml"
    cfg.write_text("[segmentation]\nsection_width_m = 0.9\n")
    assert stage_params(cfg, 1).segmentation.section_width_m == 0.9
    assert stage_params(cfg, 1, 1.5).segmentation.section_width_m == 1.5  # the command line wins
    code = main(["process", str(tmp_path), "--map", "m.yaml", "--catalog", "c", "--out", "o", "--section-width", "-1"])
    err = capsys.readouterr().err.strip()
    assert code == 2 and "--section-width" in err and len(err.splitlines()) == 1


def test_process_summary_prints_the_stages(tmp_path, capsys):
    """After `process`, one line gives the job's seconds and each stage's, recognition summed over the workers."""
    from retailmap.cli.process_cmd import print_summary
    from retailmap.documents.report import FrameCounts, ReportInputs, RunReport, StageTimings

    rep = RunReport(
        inputs=ReportInputs("u", "m.yaml", "c"),
        frames=FrameCounts(10, 8, {"no_side": 2}, 0, 3),
        detections=5,
        objects=4,
        sides_with_departments=2,
        sides_total=2,
        timings_s={},
        frames_per_second=2.0,
        workers=2,
        stages_s=StageTimings(decode=1.25, sift=12.0, wall=20.0),
    )
    print_summary(rep, tmp_path)
    out = capsys.readouterr().out
    assert "frames recognized: 3 of 8" in out
    line = next(ln for ln in out.splitlines() if ln.startswith("seconds:"))
    assert "20.0 in all" in line and "decode 1.2" in line and "sift 12.0" in line and "2 workers" in line


def test_a_named_command_imports_only_its_own_module():
    """`retailmap NAME ...` registers NAME alone (its module's imports only); the bare command lists them all."""
    import retailmap.cli as cli

    one = cli.build_parser(["-v", "map-info", "x.yaml"])
    choices = next(a for a in one._actions if a.dest == "command").choices
    assert list(choices) == ["map-info"]
    every = cli.build_parser(["--help"])
    choices = next(a for a in every._actions if a.dest == "command").choices
    assert list(choices) == list(cli._COMMANDS)  # every module registers the name the table gives it


def test_a_misspelt_command_is_a_one_line_error_listing_the_commands(capsys):
    """An unknown command still gets argparse's choices (every command registered), on one line, exit 2."""
    assert main(["plann", "map.yaml"]) == 2
    err = capsys.readouterr().err.strip()
    assert "invalid choice: 'plann'" in err and "'plan'" in err and "\n" not in err


def test_an_unproven_route_says_how_far_from_optimal_it_can_be():
    """The plan's summary gives the proof, or the most the route can be longer than the shortest one."""
    from retailmap.cli.plan_cmd import _proof_text

    assert _proof_text(True, 100.0, 100.0, "exact") == "proven optimal, solver exact"
    text = _proof_text(False, 200.0, 199.5, "lkh")
    assert "not proven" in text and "at most 0.250 % longer" in text and "lower bound 199.50 m" in text
    assert "no lower bound" in _proof_text(False, 200.0, None, "lkh")
