"""``retailmap atsp`` and ``retailmap drpp``: one JSON object on stdout, one-line errors."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from retailmap.cli import main

DATA = Path(__file__).resolve().parents[1] / "data" / "routing"


def test_atsp_prints_one_json_object(capsys: pytest.CaptureFixture[str]) -> None:
    """The atsp command prints exactly the documented keys with the proven optimum of the tiny file."""
    assert main(["atsp", str(DATA / "tiny4.atsp.txt"), "--solver", "exact"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"name", "n", "cost", "lower_bound", "optimal", "solver", "seconds", "tour"}
    assert out["name"] == "tiny4" and out["n"] == 4 and out["cost"] == 10 and out["optimal"] is True
    assert out["tour"] == [0, 1, 2, 3]


def test_drpp_prints_total_route_cost(shared_data: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The drpp command's cost is the full closed-route cost, required arcs included (OPTIMA.tsv value)."""
    assert main(["drpp", str(shared_data / "drpp" / "P80-10-2.1"), "--time-limit", "60"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["cost"] == 7915 and out["optimal"] is True and out["required_cost"] == 2436
    assert len(out["tour"]) == 30


@pytest.mark.parametrize("argv", [["atsp", str(DATA / "bad_count.atsp.txt")], ["drpp", str(DATA / "bad_token.drpp")]])
def test_bad_files_exit_2_with_one_line(argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    """A malformed instance gives exit code 2 and a one-line message naming the file."""
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and Path(argv[1]).name in err
