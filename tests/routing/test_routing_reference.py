"""Every shared TSPLIB and DRPP instance solved through the transforms to its proven optimum."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import shared_data_dir

from retailmap.routing import SolverParams, read_atsp, read_drpp, solve_atsp, tour_to_arc_order
from retailmap.routing.drpp_walk import campos_to_atsp, expand_walk
from retailmap.routing.transforms import tour_cost

TIME_LIMIT_S = 120.0  # generous: correctness here, speed in benchmarks/bench_solvers.py
# Slow (> 1 s each on a shared 2-core machine) instances run with `-m slow` / `make test-all` and the benchmark.
SLOW_TSPLIB = {"p43", "ry48p", "ftv55", "ftv64", "ftv70"}
SLOW_DRPP = {"P80-10-1.0", "P80-10-1.2_3", "P80-10-3.0", "P80-10-3.1_3", "P80-10-4.2_3"}


def _table(path: Path, sep: str | None) -> list[list[str]]:
    if not path.is_file():
        return []
    return [line.split(sep) for line in path.read_text().splitlines() if line.strip() and not line.startswith("#")]


TSPLIB = [(row[0], int(row[2])) for row in _table(shared_data_dir() / "tsplib" / "OPTIMA.txt", None)]
DRPP = [(row[0], int(row[3])) for row in _table(shared_data_dir() / "drpp" / "OPTIMA.tsv", "\t")]


def _marks(name: str, slow: set[str]) -> list[pytest.MarkDecorator]:
    return [pytest.mark.slow] if name in slow else []


@pytest.mark.parametrize(
    ("name", "optimum"), [pytest.param(n, o, id=n, marks=_marks(n, SLOW_TSPLIB)) for n, o in TSPLIB]
)
def test_tsplib_optimum(shared_data: Path, name: str, optimum: int) -> None:
    """The exact solver, through ATSP -> STSP -> decode, reaches the TSPLIB optimum and proves it."""
    inst = read_atsp(shared_data / "tsplib" / f"{name}.atsp")
    result = solve_atsp(inst.costs, solver="exact", params=SolverParams(time_limit_s=TIME_LIMIT_S), rng=0)
    assert result.cost == optimum == tour_cost(inst.costs, result.tour)
    assert result.optimal and result.lower_bound == optimum


@pytest.mark.parametrize(("name", "optimum"), [pytest.param(n, o, id=n, marks=_marks(n, SLOW_DRPP)) for n, o in DRPP])
def test_drpp_optimum(shared_data: Path, name: str, optimum: int) -> None:
    """DRPP -> ATSP -> STSP -> exact -> decode -> walk: verified closed walk at the OPTIMA.tsv route cost."""
    inst = read_drpp(shared_data / "drpp" / name)
    transform, paths = campos_to_atsp(inst)
    result = solve_atsp(transform.costs, solver="exact", params=SolverParams(time_limit_s=TIME_LIMIT_S), rng=0)
    walk = expand_walk(inst, paths, tour_to_arc_order(transform, result.tour))
    assert walk.cost == transform.route_cost(result.cost) == optimum
    assert result.optimal
    greedy = solve_atsp(transform.costs, solver="greedy")
    assert greedy.cost >= result.cost


def test_reference_tables_found() -> None:
    """The OPTIMA tables were found, so the parametrized tests above are not silently empty."""
    assert len(TSPLIB) == 13 and len(DRPP) == 20
