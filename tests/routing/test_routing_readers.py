"""TSPLIB and Campos readers on tiny hand-made files and on the shared reference instances."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from retailmap.errors import InstanceFormatError
from retailmap.routing import read_atsp, read_drpp

DATA = Path(__file__).resolve().parents[1] / "data" / "routing"


def test_read_atsp_wrapped_rows_and_diagonal() -> None:
    """Numbers wrapping across lines are read row-major; the 9999 diagonal placeholders become 0."""
    inst = read_atsp(DATA / "tiny4.atsp.txt")
    assert inst.name == "tiny4"
    expected = np.array([[0, 1, 9, 9], [9, 0, 2, 9], [9, 9, 0, 3], [4, 9, 9, 0]])
    np.testing.assert_array_equal(inst.costs, expected)
    assert inst.costs.dtype == np.int64
    assert not inst.costs.flags.writeable


@pytest.mark.parametrize(
    ("name", "problem"),
    [
        ("bad_nodim.atsp.txt", "DIMENSION"),
        ("bad_count.atsp.txt", "needs 9"),
        ("bad_float.atsp.txt", "not an integer"),
        ("bad_format.atsp.txt", "FULL_MATRIX"),
        ("missing.atsp.txt", "cannot read"),
    ],
)
def test_read_atsp_rejects_bad_files(name: str, problem: str) -> None:
    """Malformed TSPLIB files raise InstanceFormatError naming the file and the problem."""
    with pytest.raises(InstanceFormatError, match=problem) as info:
        read_atsp(DATA / name)
    assert name in str(info.value)


def test_read_drpp_crlf_wrapped_components_parallel_arcs() -> None:
    """CRLF, padded fields, a wrapped component list, a trailing 0x1A and a parallel copy all parse."""
    inst = read_drpp(DATA / "tiny.drpp")
    assert inst.n_vertices == 4 and inst.n_arcs == 7
    assert inst.component_sizes == (2, 2)
    np.testing.assert_array_equal(inst.tails, [0, 0, 1, 2, 3, 1, 2])
    np.testing.assert_array_equal(inst.heads, [1, 1, 2, 3, 0, 0, 0])
    np.testing.assert_array_equal(inst.costs, [5, 1, 4, 3, 2, 10, 7])
    np.testing.assert_array_equal(inst.required_arcs, [0, 3])
    assert inst.required_cost == 8


@pytest.mark.parametrize(
    ("name", "problem"),
    [
        ("bad_token.drpp", "line 7: 'x' is not an integer"),
        ("bad_count.drpp", "not a multiple of 4"),
        ("bad_vertex.drpp", "line 6: vertex out of range"),
        ("bad_status.drpp", "status 2"),
        ("missing.drpp", "cannot read"),
    ],
)
def test_read_drpp_rejects_bad_files(name: str, problem: str) -> None:
    """Malformed Campos files raise InstanceFormatError naming the file and the problem."""
    with pytest.raises(InstanceFormatError, match=problem) as info:
        read_drpp(DATA / name)
    assert name in str(info.value)


def _campos(tmp_path: Path, header_arcs: int, arcs: list[str], name: str = "x.drpp") -> Path:
    path = tmp_path / name
    path.write_bytes(("\r\n".join(["3", "3", str(header_arcs), "1", "3", *arcs]) + "\r\n").encode())
    return path


def test_read_drpp_header_miscount_reads_the_body_with_a_warning(
    tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    """A header that says 2 arcs over a body of 3 (as in a published 511/512 file) reads all 3 and says so."""
    path = _campos(tmp_path, 2, ["1,2,5,1", "2,3,4,1", "3,1,2,0"])
    with caplog.at_level("INFO"):
        inst = read_drpp(path)
    assert inst.n_arcs == 3 and inst.required_cost == 9
    np.testing.assert_array_equal(inst.heads, [1, 2, 0])
    assert inst.warnings == ("x.drpp: header says 2 arcs, the file lists 3; read as listed",)
    assert "header says 2 arcs" in caplog.text
    assert read_drpp(_campos(tmp_path, 3, ["1,2,5,1", "2,3,4,1", "3,1,2,0"], "ok.drpp")).warnings == ()


def test_read_drpp_rejects_costs_that_could_overflow(tmp_path: Path) -> None:
    """An arc of cost 2^62 is refused with the bound stated, not summed into a wrapped negative route cost."""
    path = _campos(tmp_path, 3, ["1,2,5,1", f"2,3,{2**62},1", "3,1,2,0"])
    with pytest.raises(InstanceFormatError, match=r"less than 2\^52 / \|V\|\^2") as info:
        read_drpp(path)
    assert "x.drpp" in str(info.value) and "\n" not in str(info.value)
    with pytest.raises(InstanceFormatError, match="64-bit"):
        read_drpp(_campos(tmp_path, 3, ["1,2,5,1", f"2,3,{2**64},1", "3,1,2,0"]))


def test_read_atsp_too_large_numbers_are_refused(tmp_path: Path) -> None:
    """A TSPLIB number beyond int64 is a one-line format error."""
    path = tmp_path / "huge.atsp"
    path.write_text(f"NAME: huge\nDIMENSION: 2\nEDGE_WEIGHT_SECTION\n0 {2**64}\n1 0\nEOF\n")
    with pytest.raises(InstanceFormatError, match="64-bit"):
        read_atsp(path)


def test_shared_instances_match_their_optima_tables(shared_data: Path) -> None:
    """Every shared file parses, with the dimension and the required arcs/costs its OPTIMA table states."""
    for line in (shared_data / "tsplib" / "OPTIMA.txt").read_text().splitlines():
        if line.startswith("#") or not line.strip():
            continue
        name, n, _ = line.split()
        assert read_atsp(shared_data / "tsplib" / f"{name}.atsp").n == int(n)
    for line in (shared_data / "drpp" / "OPTIMA.tsv").read_text().splitlines():
        if line.startswith("#") or not line.strip():
            continue
        name, n_req, req_cost, _ = line.split("\t")
        inst = read_drpp(shared_data / "drpp" / name)
        assert inst.required_arcs.shape[0] == int(n_req)
        assert inst.required_cost == int(req_cost)
