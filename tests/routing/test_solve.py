"""Solvers through solve_atsp: exact equals brute force, heuristics keep their invariants."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from retailmap.errors import ConfigError, CostMatrixError
from retailmap.routing import SolverKind, SolverParams, parse_solver, read_atsp, solve_atsp
from retailmap.routing.solvers.lkh import assignment_bound
from retailmap.routing.transforms import tour_cost

DATA = Path(__file__).resolve().parents[1] / "data" / "routing"
LKH_FACTOR = 1.10  # stated quality of LKH on small instances: within 10 % of the optimum


def brute_force(costs: np.ndarray) -> int:
    n = costs.shape[0]
    return min(tour_cost(costs, (0, *p)) for p in itertools.permutations(range(1, n)))


def is_tour(tour: np.ndarray, n: int) -> bool:
    return tour.shape == (n,) and tour[0] == 0 and bool(np.all(np.sort(tour) == np.arange(n)))


matrices = st.builds(
    lambda n, seed, top: np.random.default_rng(seed).integers(0, top, size=(n, n)),
    st.integers(1, 7),
    st.integers(0, 2**32 - 1),
    st.sampled_from([3, 100, 100_000]),  # degenerate, ordinary, millimetre-like
)


@given(matrices)
@settings(max_examples=25, deadline=None)
def test_exact_equals_brute_force(costs: np.ndarray) -> None:
    """On n <= 7 the exact solver's tour costs the brute-force optimum and is proven optimal."""
    np.fill_diagonal(costs, 0)
    result = solve_atsp(costs, solver="exact", params=SolverParams(time_limit_s=30))
    assert is_tour(result.tour, costs.shape[0])
    assert result.cost == brute_force(costs) == tour_cost(costs, result.tour)
    assert result.optimal and result.lower_bound == result.cost


@given(matrices)
@settings(max_examples=15, deadline=None)
def test_greedy_never_beats_exact_and_lkh_within_factor(costs: np.ndarray) -> None:
    """Greedy >= exact optimum; LKH's tour is valid and within LKH_FACTOR of it; bounds never exceed costs."""
    np.fill_diagonal(costs, 0)
    n = costs.shape[0]
    best = solve_atsp(costs, solver="exact").cost
    greedy = solve_atsp(costs, solver="greedy")
    lkh = solve_atsp(costs, solver="lkh", rng=1)
    assert is_tour(greedy.tour, n) and is_tour(lkh.tour, n)
    assert greedy.cost >= best
    assert best <= lkh.cost <= LKH_FACTOR * best
    assert lkh.lower_bound is not None and lkh.lower_bound <= best


def test_greedy_is_nearest_neighbour_from_depot() -> None:
    """Greedy follows the cheapest unvisited vertex from vertex 0 (not the optimum: 0-1-2-3 costs 1+1+1+50)."""
    costs = np.array([[0, 1, 9, 9], [9, 0, 1, 5], [9, 9, 0, 1], [50, 9, 9, 0]])
    result = solve_atsp(costs, solver="greedy")
    np.testing.assert_array_equal(result.tour, [0, 1, 2, 3])
    assert result.cost == 53 and result.lower_bound is None and not result.optimal
    assert solve_atsp(costs, solver="exact").cost < result.cost


def test_lkh_same_seed_same_tour(shared_data: Path) -> None:
    """LKH with the same seed returns the same tour."""
    costs = read_atsp(shared_data / "tsplib" / "ftv33.atsp").costs
    a = solve_atsp(costs, solver="lkh", rng=7)
    b = solve_atsp(costs, solver="lkh", rng=7)
    np.testing.assert_array_equal(a.tour, b.tour)


def test_assignment_bound_is_a_lower_bound() -> None:
    """The assignment bound of the tiny file is the cheapest cycle cover (here the optimal tour itself)."""
    costs = read_atsp(DATA / "tiny4.atsp.txt").costs
    assert assignment_bound(costs) == 10 == solve_atsp(costs, solver="exact").cost


def test_exact_out_of_time_still_returns_a_valid_tour(shared_data: Path) -> None:
    """With a clock that jumps past the deadline the exact solver stops early with a tour and a valid bound."""
    costs = read_atsp(shared_data / "tsplib" / "ftv70.atsp").costs
    t = [0.0]

    def clock() -> float:
        t[0] += 100.0
        return t[0]

    result = solve_atsp(costs, solver="exact", params=SolverParams(time_limit_s=1.0), rng=0, clock=clock)
    assert is_tour(result.tour, 71)
    assert result.cost == tour_cost(costs, result.tour) >= 1950
    assert result.lower_bound is None or result.lower_bound <= 1950
    assert result.optimal == (result.cost == result.lower_bound)


def test_auto_proves_small_instances() -> None:
    """auto on a small instance finishes exactly and reports the exact solver."""
    costs = read_atsp(DATA / "tiny4.atsp.txt").costs
    result = solve_atsp(costs, solver=SolverKind.AUTO)
    assert result.optimal and result.cost == 10 and result.solver is SolverKind.EXACT


def test_solver_names_and_params_are_validated() -> None:
    """Unknown solver names and nonsense parameters raise ConfigError; bad matrices CostMatrixError."""
    assert parse_solver(" LKH ") is SolverKind.LKH
    with pytest.raises(ConfigError, match="unknown solver"):
        parse_solver("concorde")
    with pytest.raises(ConfigError, match="time_limit_s"):
        SolverParams(time_limit_s=0)
    with pytest.raises(ConfigError, match="lkh_runs"):
        SolverParams(lkh_runs=0)
    with pytest.raises(CostMatrixError):
        solve_atsp(np.array([[0, -3], [1, 0]]))
