"""Every case of the hostile-input catalogue (``tests/hostile.py``) through ``retailmap.cli.main``, in-process.

Each keeps the README's promise: the documented exit code, exactly one error line that names the file or key,
no traceback, no OpenCV / FFmpeg chatter, and the guarded inputs (an upload, an earlier RUN_DIR, a user's
file) byte-for-byte unchanged. ``benchmarks/bench_hostile.py`` runs the same catalogue in subprocesses under a
memory limit.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from hostile import CASES, DATA_LOSS, Case, World, judge, snapshot

from retailmap.cli import main


@pytest.fixture(scope="module")
def world(model_run: dict[str, Path], tmp_path_factory: pytest.TempPathFactory) -> World:
    """The model run's inputs and a small stand-in RUN_DIR (what an earlier `process` left)."""
    run = tmp_path_factory.mktemp("earlier") / "run"
    run.mkdir()
    (run / "departments.json").write_text('{"sides": [], "totals": {}}\n', encoding="utf-8")
    (run / "virtual_map.json").write_text('{"products": [], "objects": []}\n', encoding="utf-8")
    (run / "report.json").write_text(json.dumps({"frames": {"used": 10}}) + "\n", encoding="utf-8")
    return World(model_run["map"], model_run["catalog"], model_run["bundle"], model_run["bag"], model_run["truth"], run)


def _run(case: Case, world: World, scratch: Path, capfd: pytest.CaptureFixture[str]) -> tuple[int, str, str | None]:
    argv = case.build(world, scratch)
    capfd.readouterr()
    before = snapshot(case, scratch)
    code = main(argv)
    err = capfd.readouterr().err
    return code, err, judge(case, code, err, before, snapshot(case, scratch))


FAST = [c for c in CASES if not c.needs_run]


@pytest.mark.parametrize("case", FAST, ids=[c.name for c in FAST])
def test_hostile_case(case, world, tmp_path, capfd, monkeypatch):
    """Each hostile input is refused (or handled) as promised: exit code, one line naming it, nothing lost."""
    monkeypatch.chdir(tmp_path)  # `--out .` and friends must never reach the checkout
    code, err, failure = _run(case, world, tmp_path, capfd)
    assert failure is None, f"{case.name}: {failure} (exit {code}): {err[-800:]}"


NEEDS_RUN = [c for c in CASES if c.needs_run]


@pytest.mark.parametrize("case", NEEDS_RUN, ids=[c.name for c in NEEDS_RUN])
def test_job_with_nothing_usable_keeps_previous_run(case, world, tmp_path, capfd, monkeypatch):
    """An upload that yields no usable frame exits 1 and leaves the earlier RUN_DIR exactly as it was."""
    assert case.klass == DATA_LOSS
    monkeypatch.chdir(tmp_path)
    code, err, failure = _run(case, world, tmp_path, capfd)
    assert failure is None, f"{case.name}: {failure} (exit {code}): {err[-800:]}"
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".run.")]  # no staging folder left


def test_every_class_is_covered():
    """The catalogue has cases of every class of issue 14 (interruption is in test_hostile_signals.py)."""
    from hostile import CLASSES, INTERRUPTION

    assert {c.klass for c in CASES} == set(CLASSES) - {INTERRUPTION}
    assert len({c.name for c in CASES}) == len(CASES)


def test_catalogue_cases_are_fresh_per_scratch(world, tmp_path):
    """A case builds everything it corrupts inside its scratch folder: the world's files are not touched."""
    from hostile import tree_digest

    digests = [tree_digest(p) for p in (world.bundle, world.catalog, world.map, world.truth)]
    for case in FAST[:12]:
        scratch = tmp_path / case.name.replace(" ", "_").replace("/", "_")
        scratch.mkdir()
        case.build(world, scratch)
        shutil.rmtree(scratch)
    assert [tree_digest(p) for p in (world.bundle, world.catalog, world.map, world.truth)] == digests


def test_real_documents_fit_their_schemas(world):
    """The shape checks accept what the simulator and `process` really write (no false refusals)."""
    from retailmap.documents.schema import TRUTH, check_doc

    check_doc(json.loads(world.truth.read_text(encoding="utf-8")), TRUTH, world.truth)
