"""CP-SAT's circuit search, the exact solver's second copy: proofs at the published optima, bounds when stopped."""

from __future__ import annotations

import itertools
import logging
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from retailmap.config import params_from_table
from retailmap.errors import ConfigError
from retailmap.routing import SolverParams, read_atsp, solve_atsp
from retailmap.routing.solvers import circuit_cpsat, exact, greedy, lkh
from retailmap.routing.solvers.arc_model import ArcModel
from retailmap.routing.solvers.base import make_problem
from retailmap.routing.solvers.mip_portfolio import available_cores, describe_second_copy
from retailmap.routing.solvers.mip_rounds import Best
from retailmap.routing.transforms import stsp_to_atsp_tour, tour_cost

pytest.importorskip("ortools.sat.python.cp_model")

RY48P_OPTIMUM = 14422  # TSPLIB; the LP bound is below it
P43_OPTIMUM = 5620
FTV70_OPTIMUM = 1950


def after_lp(costs: np.ndarray, *, with_lkh: bool) -> tuple[float, np.ndarray, np.ndarray, list[np.ndarray]]:
    """The exact solver's state before its integer phase: LP value, reduced costs, incumbent tour, LP cuts."""
    best = Best(costs)
    first = greedy.nearest_neighbour_tour(costs)
    best.offer(first)
    model = ArcModel.build(costs, *exact._core(costs, first))
    lp_value = exact._lp_phase(model, best, SolverParams(), time.monotonic() + 60.0, time.monotonic)
    assert lp_value is not None
    if with_lkh:
        seeded = lkh.solve(make_problem(costs), SolverParams(time_limit_s=30.0), rng=np.random.default_rng(0))
        best.offer(stsp_to_atsp_tour(seeded.tour, costs.shape[0]))
    assert best.tour is not None
    return lp_value, model.reduced_costs(), best.tour, [c.mask for c in model.cuts]


def is_tour(tour: np.ndarray, n: int) -> bool:
    return tour.shape == (n,) and bool(np.all(np.sort(tour) == np.arange(n)))


@pytest.mark.parametrize(("name", "optimum"), [("ry48p", RY48P_OPTIMUM), ("p43", P43_OPTIMUM)])
@pytest.mark.parametrize("with_lkh", [True, False], ids=["LKH incumbent", "nearest-neighbour incumbent"])
def test_circuit_search_proves_the_published_optimum(
    shared_data: Path, name: str, optimum: int, with_lkh: bool
) -> None:
    """From LKH's tour or a poor one (then it must find the optimum itself), the bound meets the optimum."""
    costs = read_atsp(shared_data / "tsplib" / f"{name}.atsp").costs
    lp_value, rc, tour, masks = after_lp(costs, with_lkh=with_lkh)
    assert lp_value < optimum and masks  # the LP alone does not prove it
    bound, found = circuit_cpsat.circuit_search(costs, lp_value, rc, tour, 60.0, cut_masks=masks)
    assert is_tour(found, costs.shape[0])
    assert bound == tour_cost(costs, found) == optimum


def brute_force(costs: np.ndarray) -> int:
    n = costs.shape[0]
    return min(tour_cost(costs, (0, *p)) for p in itertools.permutations(range(1, n)))


@given(st.integers(4, 7), st.integers(0, 2**32 - 1), st.sampled_from([3, 100, 100_000]))
@settings(max_examples=20, deadline=None)
def test_circuit_search_equals_brute_force(n: int, seed: int, top: int) -> None:
    """On small random matrices (ties included) the proven bound is the brute-force optimum."""
    costs = np.random.default_rng(seed).integers(0, top, size=(n, n)).astype(np.int64)
    np.fill_diagonal(costs, 0)
    lp_value, rc, tour, masks = after_lp(costs, with_lkh=False)
    bound, found = circuit_cpsat.circuit_search(costs, lp_value, rc, tour, 30.0, cut_masks=masks)
    assert is_tour(found, n)
    assert bound == tour_cost(costs, found) == brute_force(costs)


def test_circuit_search_stopped_early_returns_a_valid_bound(shared_data: Path) -> None:
    """ftv70 stopped after 0.01 s: a tour no worse than the incumbent and a bound between the LP and the optimum."""
    costs = read_atsp(shared_data / "tsplib" / "ftv70.atsp").costs
    lp_value, rc, tour, _ = after_lp(costs, with_lkh=False)
    start = time.monotonic()
    bound, found = circuit_cpsat.circuit_search(costs, lp_value, rc, tour, 0.01)
    assert time.monotonic() - start < 5.0
    assert is_tour(found, costs.shape[0])
    assert tour_cost(costs, found) <= tour_cost(costs, tour)
    assert np.ceil(lp_value - 1e-6) <= bound <= FTV70_OPTIMUM


@pytest.mark.skipif(available_cores() < 2, reason="the portfolio needs two cores")
@pytest.mark.parametrize("second", ["cpsat", "highs"])
def test_the_portfolio_proves_with_either_second_copy(
    shared_data: Path, caplog: pytest.LogCaptureFixture, second: str
) -> None:
    """p43 through solve_atsp with the worker running CP-SAT or HiGHS: proven at the optimum, the copy logged."""
    costs = read_atsp(shared_data / "tsplib" / "p43.atsp").costs
    params = SolverParams(time_limit_s=120.0, portfolio_min_n=2, portfolio_second=second)
    with caplog.at_level(logging.DEBUG, logger="retailmap.routing.solvers.mip_portfolio"):
        result = solve_atsp(costs, solver="exact", params=params, rng=0)
    assert ("second copy CP-SAT" if second == "cpsat" else "second copy HiGHS presolve on") in caplog.text
    assert result.optimal and result.cost == result.lower_bound == P43_OPTIMUM


@pytest.mark.skipif(available_cores() < 2, reason="the portfolio needs two cores")
def test_without_ortools_the_second_copy_is_highs(
    shared_data: Path, caplog: pytest.LogCaptureFixture, monkeypatch: pytest.MonkeyPatch
) -> None:
    """OR-Tools missing (the optional extra not installed): the worker runs the HiGHS copy and the proof holds."""
    monkeypatch.setattr(circuit_cpsat, "available", lambda: False)
    costs = read_atsp(shared_data / "tsplib" / "ry48p.atsp").costs
    with caplog.at_level(logging.DEBUG, logger="retailmap.routing.solvers.mip_portfolio"):
        result = solve_atsp(costs, solver="exact", params=SolverParams(time_limit_s=120.0, portfolio_min_n=2), rng=0)
    assert "OR-Tools not installed" in caplog.text and "second copy HiGHS presolve on" in caplog.text
    assert result.optimal and result.cost == RY48P_OPTIMUM


def test_portfolio_second_is_validated() -> None:
    """An unknown second copy is refused with the choices named."""
    with pytest.raises(ConfigError, match="portfolio_second 'gurobi' must be one of cpsat, highs"):
        SolverParams(portfolio_second="gurobi")


def test_the_second_copy_is_highs_from_cpsat_below_n_vertices_on() -> None:
    """CP-SAT below ``cpsat_below_n`` vertices, the HiGHS copy from it on; ``0`` keeps CP-SAT; negatives refused."""
    params = SolverParams(cpsat_below_n=320)
    assert params.second_copy(319) == "cpsat" and params.second_copy(320) == "highs"
    assert SolverParams(cpsat_below_n=0).second_copy(10_000) == "cpsat"
    assert SolverParams(portfolio_second="highs").second_copy(10) == "highs"
    with pytest.raises(ConfigError, match="cpsat_below_n -1 must be >= 0"):
        SolverParams(cpsat_below_n=-1)


@pytest.mark.skipif(available_cores() < 2, reason="the portfolio needs two cores")
def test_a_store_above_cpsat_below_n_runs_the_highs_copy(shared_data: Path, caplog: pytest.LogCaptureFixture) -> None:
    """p43 (43 vertices) with ``cpsat_below_n`` 40: the worker runs the HiGHS copy, and the proof holds."""
    costs = read_atsp(shared_data / "tsplib" / "p43.atsp").costs
    params = SolverParams(time_limit_s=120.0, portfolio_min_n=2, cpsat_below_n=40)
    with caplog.at_level(logging.DEBUG, logger="retailmap.routing.solvers.mip_portfolio"):
        result = solve_atsp(costs, solver="exact", params=params, rng=0)
    assert "second copy HiGHS presolve on" in caplog.text
    assert result.optimal and result.cost == P43_OPTIMUM


def test_reports_name_the_second_copy(monkeypatch: pytest.MonkeyPatch) -> None:
    """Benchmarks state which copy ran: CP-SAT with OR-Tools' version, else HiGHS with the reason."""
    assert describe_second_copy().startswith("CP-SAT circuit search (OR-Tools ")
    assert describe_second_copy().endswith(" below 320 ATSP vertices, HiGHS MIP rounds with presolve on from 320 on")
    assert describe_second_copy(below_n=0).endswith(")")
    assert describe_second_copy("highs") == "HiGHS MIP rounds with presolve on"
    monkeypatch.setattr(circuit_cpsat, "available", lambda: False)
    assert describe_second_copy() == "HiGHS MIP rounds with presolve on (OR-Tools not installed)"


def test_portfolio_second_is_read_from_the_routing_table() -> None:
    """``[routing] portfolio_second`` sets the second copy like every other solver key; a number is refused."""
    assert params_from_table(SolverParams, {"portfolio_second": "highs"}).portfolio_second == "highs"
    assert SolverParams().portfolio_second == "cpsat"
    with pytest.raises(ConfigError, match="portfolio_second"):
        params_from_table(SolverParams, {"portfolio_second": 2})
