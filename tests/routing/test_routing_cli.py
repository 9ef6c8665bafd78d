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
    assert set(out) == {"name", "n", "cost", "lower_bound", "optimal", "solver", "seconds", "warnings", "tour"}
    assert out["warnings"] == []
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


def test_atsp_with_2_to_62_infinities_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """2^62 'infinity' entries would wrap int64 sums into a negative 'optimal' cost: refused, bound stated."""
    path = tmp_path / "inf.atsp"
    big = 2**62
    path.write_text(f"NAME: inf\nDIMENSION: 3\nEDGE_WEIGHT_SECTION\n0 1 {big}\n{big} 0 1\n1 {big} 0\nEOF\n")
    assert main(["atsp", str(path), "--solver", "exact"]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    err = captured.err.strip()
    assert "\n" not in err and "2^53" in err and str(3 * big) in err


def test_drpp_header_miscount_is_read_and_warned(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A Campos file whose header says one arc fewer than it lists solves as listed, the JSON carrying a warning."""
    path = tmp_path / "miscount.drpp"
    path.write_bytes(b"3\r\n3\r\n2\r\n1\r\n3\r\n1,2,5,1\r\n2,3,4,1\r\n3,1,2,0\r\n")
    assert main(["drpp", str(path), "--solver", "exact"]) == 0
    captured = capsys.readouterr()
    out = json.loads(captured.out)
    assert out["cost"] == 11 and out["optimal"] is True
    assert out["warnings"] == ["miscount.drpp: header says 2 arcs, the file lists 3; read as listed"]
    assert "header says 2 arcs" in captured.err


def test_time_limit_counts_from_the_command_start() -> None:
    """The budget counts from the process start when main() follows loading at once, else from main()."""
    import time

    from retailmap.cli import budget
    from retailmap.routing import SolverParams

    budget.loaded()
    budget.begin()  # a program run: the process start, i.e. everything this pytest process has done so far
    age = time.monotonic() - budget.STARTED
    assert age > 0.5
    assert budget.within(SolverParams(time_limit_s=10_000.0)).time_limit_s <= 10_000.0 - age
    time.sleep(1.1)
    budget.begin()  # long after loading: counts from this call
    time.sleep(0.2)
    left = budget.within(SolverParams(time_limit_s=10_000.0)).time_limit_s
    assert 10_000.0 - 5.0 < left <= 10_000.0 - 0.2
    assert budget.within(SolverParams(time_limit_s=1e-3)).time_limit_s == 0.05
