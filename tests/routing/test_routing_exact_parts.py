"""The exact solver's parts: pricing from HiGHS's duals, patching cycle covers, true bounds, hard time limits."""

from __future__ import annotations

import time
from pathlib import Path

import highspy
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from retailmap.errors import TourError
from retailmap.routing import SolverKind, SolverParams, read_atsp, solve_atsp
from retailmap.routing.solvers import SOLVERS, SolveResult
from retailmap.routing.solvers.arc_model import ArcModel
from retailmap.routing.solvers.highs_model import new_highs, run
from retailmap.routing.solvers.successors import cycles_of, patch
from retailmap.routing.transforms import atsp_tour_to_stsp, tour_cost

LKH_OVERSHOOT_S = 2.5  # stated: child start-up and kill, plus building the problem text, on a loaded machine


def test_reduced_costs_match_highs_column_duals() -> None:
    """The matrix-product reduced costs equal HiGHS's own column duals on every model column, cuts included."""
    rng = np.random.default_rng(3)
    costs = rng.integers(1, 100, size=(12, 12))
    np.fill_diagonal(costs, 0)
    tails, heads = np.nonzero(~np.eye(12, dtype=bool))
    keep = rng.random(tails.shape[0]) < 0.6
    ring = np.arange(12)
    tails = np.concatenate([tails[keep], ring])
    heads = np.concatenate([heads[keep], np.roll(ring, -1)])
    uniq = np.unique(tails * 12 + heads)
    model = ArcModel.build(costs.astype(np.int64), uniq // 12, uniq % 12)
    inside = np.zeros(12, dtype=bool)
    inside[:3] = True  # small set: inside form
    leaving = np.zeros(12, dtype=bool)
    leaving[:7] = True  # large set: leaving form
    model.add_cuts([inside, leaving])
    assert {c.inside for c in model.cuts} == {True, False}
    finished, _ = run(model.highs, 10.0)
    assert finished
    rc = model.reduced_costs()
    col_dual = np.asarray(model.highs.getSolution().col_dual)
    np.testing.assert_allclose(rc[model.tails, model.heads], col_dual, atol=1e-7)
    # A column added afterwards gets its cut coefficients: its HiGHS dual matches the priced value too.
    missing = np.flatnonzero(~np.isin(np.arange(144), uniq) & (np.arange(144) % 13 != 0))[:5]
    model.add_arcs(missing // 12, missing % 12)
    finished, _ = run(model.highs, 10.0)
    rc = model.reduced_costs()
    np.testing.assert_allclose(rc[model.tails, model.heads], np.asarray(model.highs.getSolution().col_dual), atol=1e-7)


@given(st.integers(4, 30), st.integers(0, 2**32 - 1))
@settings(max_examples=30, deadline=None)
def test_patch_merges_cycles_into_one_tour(n: int, seed: int) -> None:
    """Any cycle cover patches into one tour from vertex 0 that visits every vertex once."""
    rng = np.random.default_rng(seed)
    costs = rng.integers(0, 50, size=(n, n)).astype(np.int64)
    np.fill_diagonal(costs, 0)
    perm = rng.permutation(n)
    cuts = sorted(rng.choice(np.arange(2, n - 1), size=min(3, n - 3), replace=False).tolist()) if n > 4 else [2]
    pieces = np.split(perm, cuts)
    succ = np.empty(n, dtype=np.int64)
    for p in pieces:
        succ[p] = np.roll(p, -1)
    cycles = cycles_of(succ)
    assert sorted(np.concatenate(cycles).tolist()) == list(range(n))
    tour = patch(costs, cycles)
    assert tour[0] == 0 and sorted(tour.tolist()) == list(range(n))


def test_a_bound_above_the_cost_is_caught(monkeypatch: pytest.MonkeyPatch) -> None:
    """Bounds are reported as the solver proved them (never clamped), so a wrong one cannot pass as optimal."""
    costs = np.array([[0, 1, 9, 9], [9, 0, 1, 5], [9, 9, 0, 1], [50, 9, 9, 0]])

    def lying(problem, params, *, rng, clock=time.monotonic, incumbent=None):  # type: ignore[no-untyped-def]
        tour = atsp_tour_to_stsp(np.arange(4), 4)
        cost = tour_cost(problem.dense, tour)
        return SolveResult(tour, cost, cost + 1, True, SolverKind.EXACT, 0.0)

    monkeypatch.setitem(SOLVERS, SolverKind.EXACT, lying)
    with pytest.raises(TourError, match="lower bound"):
        solve_atsp(costs, solver="exact")


def test_lkh_setup_respects_the_time_limit(shared_data: Path) -> None:
    """LKH's setup on rbg323 takes seconds; killed at the limit, the answer is the greedy tour, with a warning."""
    costs = read_atsp(shared_data / "tsplib" / "rbg323.atsp").costs
    start = time.monotonic()
    result = solve_atsp(costs, solver="lkh", params=SolverParams(time_limit_s=0.3), rng=0)
    wall = time.monotonic() - start
    assert wall < 0.3 + LKH_OVERSHOOT_S
    assert sorted(result.tour.tolist()) == list(range(323)) and result.cost == tour_cost(costs, result.tour)
    assert result.warnings and "did not finish" in result.warnings[0]
    assert result.lower_bound is not None and result.lower_bound <= 1326 <= result.cost


def test_auto_unproven_returns_its_bound_and_labels_lkh(shared_data: Path) -> None:
    """Out of time, auto returns the exact solver's best tour and bound (valid, below the optimum) as lkh."""
    costs = read_atsp(shared_data / "tsplib" / "ftv70.atsp").costs
    t = [0.0]

    def clock() -> float:
        t[0] += 0.4
        return t[0]

    result = solve_atsp(costs, solver="auto", params=SolverParams(time_limit_s=3.0), rng=0, clock=clock)
    assert result.solver is SolverKind.LKH and not result.optimal
    assert result.lower_bound is not None and result.lower_bound <= 1950 <= result.cost


def _hard_mip(seed: int) -> highspy.Highs:
    """A random multi-constraint 0/1 knapsack (200 items, 50 rows) that HiGHS cannot finish in seconds."""
    rng = np.random.default_rng(seed)
    n, m = 200, 50
    weights = rng.integers(1, 100, size=(m, n)).astype(np.float64)
    h = new_highs()
    h.setOptionValue("threads", 1)
    lp = highspy.HighsLp()
    lp.num_col_, lp.num_row_ = n, m
    lp.col_cost_ = -rng.integers(1, 100, size=n).astype(np.float64)
    lp.col_lower_, lp.col_upper_ = np.zeros(n), np.ones(n)
    lp.row_lower_, lp.row_upper_ = np.full(m, -highspy.kHighsInf), weights.sum(axis=1) / 2
    lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    lp.a_matrix_.start_ = np.arange(0, m * n + 1, m, dtype=np.int32)
    lp.a_matrix_.index_ = np.tile(np.arange(m, dtype=np.int32), n)
    lp.a_matrix_.value_ = weights.T.reshape(-1)
    lp.integrality_ = [highspy.HighsVarType.kInteger] * n
    h.passModel(lp)
    return h


def test_a_later_mip_round_keeps_its_own_time_budget() -> None:
    """A MIP re-solve stops at its own ``seconds``, not at ``seconds`` plus the time of the rounds before it.

    HiGHS times a MIP solve from its own start (unlike an LP re-solve); counting the earlier rounds in let
    the exact solver's k-th MIP round overrun the plan's time limit (76 s for a 60 s limit on the large
    preset). The first round takes 1.5 s, the second is given 0.2 s: the bug would let it run 1.7 s.
    """
    h = _hard_mip(0)
    finished, _ = run(h, 1.5, mip=True)
    if finished:  # pragma: no cover - a machine fast enough to finish it proves nothing here
        pytest.skip("the MIP finished within its first budget")
    t = time.monotonic()
    run(h, 0.2, mip=True)
    assert time.monotonic() - t < 1.0
    assert h.getModelStatus() == highspy.HighsModelStatus.kTimeLimit
