"""Outputs that cannot lose data: output-path checks, staging-folder clean-up after a kill, permissions, workers cap."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from retailmap.errors import InputError
from retailmap.out_paths import check_output_dir, check_output_file
from retailmap.processing.staging import StagedDir, clean_stale


def test_output_dir_refusals(tmp_path, monkeypatch):
    """`.`, `..`, the working folder's parents, a file, a symlink, an input's folder, a foreign folder: refused."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "upload").mkdir()
    (tmp_path / "file.txt").write_text("x")
    (tmp_path / "foreign").mkdir()
    (tmp_path / "foreign" / "a.txt").write_text("x")
    (tmp_path / "link").symlink_to(tmp_path / "upload")
    inputs = [tmp_path / "upload" / "poses.csv", tmp_path / "map.yaml"]
    for bad in (".", "..", "", "upload", "file.txt", "link", "foreign", str(tmp_path), "sub/..", "/"):
        with pytest.raises(InputError):
            check_output_dir(bad, inputs, marker="report.json")
    (tmp_path / "earlier").mkdir()
    (tmp_path / "earlier" / "report.json").write_text("{}")
    (tmp_path / "empty").mkdir()
    for good in ("earlier", "empty", "new", "upload/run"):  # writing inside an input folder replaces nothing
        assert check_output_dir(good, inputs, marker="report.json") == Path(good)


def test_output_file_refusals(tmp_path):
    """A file output naming a folder, or under a file, is refused with the option named."""
    (tmp_path / "d").mkdir()
    (tmp_path / "f").write_text("x")
    for bad in (tmp_path / "d", tmp_path / "f" / "x.json", ""):
        with pytest.raises(InputError, match="--json"):
            check_output_file(bad, option="--json")
    assert check_output_file(tmp_path / "d" / "m.json") == tmp_path / "d" / "m.json"


def test_stale_staging_removed_live_one_kept(tmp_path):
    """A staging folder of a dead writer goes, one of a live writer (this process) stays, the result is swapped in."""
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    dead_pid = int(dead.stdout)
    stale = tmp_path / f".run.staging-{dead_pid}-abc"
    stale.mkdir()
    (stale / "report.json").write_text("half")
    live = tmp_path / f".run.staging-{os.getpid()}-xyz"
    live.mkdir()
    with StagedDir(tmp_path / "run") as stage:
        (stage / "report.json").write_text("{}")
    assert not stale.exists() and live.exists()
    assert (tmp_path / "run" / "report.json").read_text() == "{}"


def test_interrupted_swap_restores_earlier_result(tmp_path):
    """Killed between the swap's two renames (`.run.old` left, no `run`): the next run restores it first."""
    old = tmp_path / ".run.old"
    old.mkdir()
    (old / "report.json").write_text("earlier")
    clean_stale(tmp_path / "run")
    assert (tmp_path / "run" / "report.json").read_text() == "earlier" and not old.exists()


def test_failed_job_leaves_target_and_no_staging(tmp_path):
    """An exception inside the block leaves the earlier RUN_DIR byte-identical and removes the staging folder."""
    (tmp_path / "run").mkdir()
    (tmp_path / "run" / "report.json").write_text("earlier")
    with pytest.raises(RuntimeError), StagedDir(tmp_path / "run") as stage:
        (stage / "report.json").write_text("new")
        raise RuntimeError("boom")
    assert (tmp_path / "run" / "report.json").read_text() == "earlier"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


def test_replaced_run_dir_has_umask_permissions(tmp_path):
    """The RUN_DIR that replaces an earlier one is 0777 & ~umask, not the 0700 of a temporary folder."""
    mask = os.umask(0o022)
    try:
        with StagedDir(tmp_path / "run") as stage:
            (stage / "a").write_text("x")
    finally:
        os.umask(mask)
    assert (tmp_path / "run").stat().st_mode & 0o777 == 0o755


def test_staged_dir_refuses_a_file_target(tmp_path):
    """The library refuses to replace a file, even when a caller skipped the CLI's checks."""
    (tmp_path / "notes").write_text("keep")
    with pytest.raises(InputError), StagedDir(tmp_path / "notes"):
        pass
    assert (tmp_path / "notes").read_text() == "keep"


def test_workers_validated_and_capped(capsys):
    """`--workers 0` is a usage error; a count above the cores is capped, saying so on stderr."""
    from retailmap.cli import main
    from retailmap.cli.process_cmd import cap_workers, cpu_count
    from retailmap.processing.params import ProcessParams

    assert main(["process", "u", "--map", "m", "--catalog", "c", "--out", "o", "--workers", "0"]) == 2
    assert "--workers" in capsys.readouterr().err
    assert cap_workers(ProcessParams(workers=1000)).workers == cpu_count()
    assert "capped" in capsys.readouterr().err
    assert cap_workers(ProcessParams(workers=1)).workers == 1


def test_one_loader_for_every_command(tmp_path):
    """catalog, atsp/drpp, shelves, plan, process and simulate all read their tables through params_from_config."""
    import argparse

    from retailmap.cli.atsp_cmd import solver_params
    from retailmap.cli.catalog_cmd import params_from_args
    from retailmap.cli.process_cmd import stage_params
    from retailmap.cli.simulate_cmd import store_params
    from retailmap.errors import ConfigError

    cfg = tmp_path / "c.toml"
    cfg.write_text(
        "[routing]\ntime_limit_s = 7\n[recognition]\nk = 3\n[store]\nunit_rows = 1\n[process]\nworkers = 1\n"
    )
    assert solver_params(argparse.Namespace(config=cfg, time_limit=None)).time_limit_s == 7.0
    assert solver_params(argparse.Namespace(config=cfg, time_limit=9.0)).time_limit_s == 9.0  # the command line wins
    rec = params_from_args(argparse.Namespace(config=cfg, pixels_per_metre=None))
    from retailmap.recognition.photo_preset import PHOTO_PRESET

    assert rec.k == 3 and rec.scales == tuple(PHOTO_PRESET["scales"])  # the unknown-scale preset, then the file
    assert store_params(argparse.Namespace(config=cfg, preset="model")).unit_rows == 1
    assert stage_params(cfg, None).process.workers == 1
    cfg.write_text("[routng]\ntime_limit_s = 7\n")
    with pytest.raises(ConfigError, match="routng"):
        solver_params(argparse.Namespace(config=cfg, time_limit=None))
