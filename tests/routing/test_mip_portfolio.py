"""The exact solver's MIP rounds in two configurations and the two-copy portfolio that stops at the first proof."""

from __future__ import annotations

import logging
import multiprocessing
import os
import signal
import time
from concurrent.futures import Future
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from retailmap.errors import ConfigError
from retailmap.routing import SolverParams, read_atsp, solve_atsp
from retailmap.routing.solvers import exact, greedy, lkh
from retailmap.routing.solvers import mip_rounds as mip_rounds_module
from retailmap.routing.solvers.arc_model import ArcModel
from retailmap.routing.solvers.base import make_problem
from retailmap.routing.solvers.mip_portfolio import _merge, _proven_elsewhere, available_cores
from retailmap.routing.solvers.mip_rounds import Best, MipConfig, mip_rounds
from retailmap.routing.transforms import stsp_to_atsp_tour, tour_cost

RY48P_OPTIMUM = 14422  # TSPLIB; its LP bound is below it, so the proof needs the MIP rounds
P43_OPTIMUM = 5620
# stated: the wait for the worker's last bound (0.5 s), killing it, and LKH's child on a loaded machine
PORTFOLIO_OVERSHOOT_S = 2.5


def _after_lp(shared_data: Path) -> tuple[np.ndarray, float, np.ndarray, list[np.ndarray], Best]:
    """ry48p after the exact solver's LP phase and its LKH tour: what the MIP rounds start from."""
    costs = read_atsp(shared_data / "tsplib" / "ry48p.atsp").costs
    best = Best(costs)
    first = greedy.nearest_neighbour_tour(costs)
    best.offer(first)
    model = ArcModel.build(costs, *exact._core(costs, first))
    lp_value = exact._lp_phase(model, best, SolverParams(), time.monotonic() + 60.0, time.monotonic)
    assert lp_value is not None and lp_value < RY48P_OPTIMUM
    seeded = lkh.solve(make_problem(costs), SolverParams(time_limit_s=30.0), rng=np.random.default_rng(0))
    best.offer(stsp_to_atsp_tour(seeded.tour, costs.shape[0]))
    return costs, lp_value, model.reduced_costs(), [c.mask for c in model.cuts], best


@pytest.mark.parametrize("presolve", [False, True], ids=["presolve off", "presolve on"])
def test_each_copy_of_the_rounds_proves_the_optimum(shared_data: Path, presolve: bool) -> None:
    """Both configurations the portfolio runs prove ry48p's published optimum on their own."""
    costs, lp_value, rc, masks, best = _after_lp(shared_data)
    mip_rounds(costs, lp_value, rc, masks, best, time.monotonic() + 120.0, config=MipConfig(presolve=presolve))
    assert best.proven and best.cost == best.bound == RY48P_OPTIMUM
    assert best.tour is not None and tour_cost(costs, best.tour) == RY48P_OPTIMUM


def test_a_proof_elsewhere_stops_the_rounds_here(shared_data: Path) -> None:
    """With ``stop`` true from the start no round runs; the other copy's proof is then merged in."""
    costs, lp_value, rc, masks, best = _after_lp(shared_data)
    bound_before, tour = best.bound, best.tour
    assert tour is not None and not best.proven
    mip_rounds(costs, lp_value, rc, masks, best, time.monotonic() + 120.0, stop=lambda: True)
    assert best.bound == bound_before and not best.proven
    done: Future[tuple[int, np.ndarray | None]] = Future()
    done.set_result((int(tour_cost(costs, tour)), tour))
    assert _proven_elsewhere(done, best)
    _merge(best, done, 0.0)
    assert best.proven and best.bound == tour_cost(costs, tour)


def test_a_broken_worker_leaves_this_process_answer(caplog: pytest.LogCaptureFixture) -> None:
    """A worker that raised neither stops the rounds here nor changes the tour or the bound; it is logged."""
    costs = np.array([[0, 1, 5], [5, 0, 1], [1, 5, 0]], dtype=np.int64)
    best = Best(costs)
    best.offer(np.array([0, 1, 2]))
    best.raise_bound(2.0)
    broken: Future[tuple[int, np.ndarray | None]] = Future()
    broken.set_exception(RuntimeError("worker died"))
    assert not _proven_elsewhere(broken, best)
    with caplog.at_level(logging.WARNING):
        _merge(best, broken, 0.0)
    assert best.cost == 3 and best.bound == 2
    assert "second MIP copy failed" in caplog.text


@pytest.mark.skipif(available_cores() < 2, reason="the portfolio needs two cores")
def test_the_portfolio_proves_the_optimum(shared_data: Path, caplog: pytest.LogCaptureFixture) -> None:
    """Through solve_atsp with the portfolio on (a worker process), ry48p ends proven at its optimum."""
    costs = read_atsp(shared_data / "tsplib" / "ry48p.atsp").costs
    with caplog.at_level(logging.DEBUG, logger="retailmap.routing.solvers.mip_portfolio"):
        result = solve_atsp(costs, solver="exact", params=SolverParams(time_limit_s=120.0, portfolio_min_n=2), rng=0)
    assert "MIP portfolio done" in caplog.text
    assert result.optimal and result.cost == result.lower_bound == RY48P_OPTIMUM
    assert tour_cost(costs, result.tour) == RY48P_OPTIMUM


@pytest.mark.skipif(available_cores() < 2, reason="the portfolio needs two cores")
def test_the_portfolio_keeps_the_time_limit_and_leaves_no_worker(
    shared_data: Path, caplog: pytest.LogCaptureFixture
) -> None:
    """Stopped by the limit in its MIP phase (p43 needs 3-7 CPU s): ends in time, bound valid, no worker left."""
    costs = read_atsp(shared_data / "tsplib" / "p43.atsp").costs
    start = time.monotonic()
    with caplog.at_level(logging.DEBUG, logger="retailmap.routing.solvers.mip_portfolio"):
        result = solve_atsp(costs, solver="exact", params=SolverParams(time_limit_s=1.5, portfolio_min_n=2), rng=0)
    assert time.monotonic() - start < 1.5 + PORTFOLIO_OVERSHOOT_S
    assert "MIP portfolio done" in caplog.text
    assert result.lower_bound is not None and result.lower_bound <= P43_OPTIMUM <= result.cost
    assert _children_left() == []


def _children_left() -> list[int]:
    """Pids of this process's children that still exist (running or unreaped), by the kernel's process table.

    ``multiprocessing.active_children()`` alone is not the truth here: when another waiter reaps a killed worker
    first, the worker's ``Process`` object never learns its exit code and stays listed as alive.
    """
    left = []
    for pid in (c.pid for c in multiprocessing.active_children() if c.pid is not None):
        try:
            os.kill(pid, 0)  # signal 0: only asks whether the pid exists (a zombie still does)
        except ProcessLookupError:
            continue
        left.append(pid)
    return left


def test_portfolio_min_n_is_validated() -> None:
    """A negative threshold is refused like every other solver parameter."""
    with pytest.raises(ConfigError, match="portfolio_min_n"):
        SolverParams(portfolio_min_n=-1)


def test_ctrl_c_during_a_mip_round_is_raised_not_swallowed(shared_data: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """SIGINT arriving while HiGHS runs a callback ends the solve with KeyboardInterrupt (HiGHS would swallow it).

    The signal is sent from inside the first integer-solution callback, the moment that lost it before. The
    time limit is far beyond what p43 needs (3-7 CPU s), and promptness is timed from the signal: on a loaded
    machine a 60 s limit could run out in the LP phase, before any MIP round, and the solve then returned
    normally ("DID NOT RAISE") without the signal ever being sent.
    """
    costs = read_atsp(shared_data / "tsplib" / "p43.atsp").costs
    original = mip_rounds_module._Harvest.on_solution
    sent: list[float] = []

    def on_solution(self: Any, event: Any) -> None:
        if not sent:
            sent.append(time.monotonic())
            os.kill(os.getpid(), signal.SIGINT)
        original(self, event)

    monkeypatch.setattr(mip_rounds_module._Harvest, "on_solution", on_solution)
    # a test run started in the background (`pytest &`, `nohup`, some CI runners) inherits SIGINT ignored, and
    # Python then installs no KeyboardInterrupt handler: give this test the handler an interactive run has
    outer = signal.signal(signal.SIGINT, signal.default_int_handler)
    raised = False
    try:
        solve_atsp(costs, solver="exact", params=SolverParams(time_limit_s=3600.0, portfolio_min_n=0), rng=0)
    except KeyboardInterrupt:
        raised = True
    finally:
        restored = signal.signal(signal.SIGINT, outer)
    assert sent, "no MIP round found an integer solution, so no signal was sent"
    assert raised, "the SIGINT sent inside the MIP round was swallowed"
    assert time.monotonic() - sent[0] < 30.0  # raised when the round stopped, not after the solve ran on
    assert restored is signal.default_int_handler  # the solve put back the handler it found


def test_each_copy_gets_its_heuristic_and_branching_settings() -> None:
    """A copy's heuristic effort and strong-branching reliability reach its HiGHS instance (defaults: both cut)."""
    costs = np.array([[0, 1, 5], [5, 0, 1], [1, 5, 0]], dtype=np.int64)
    keep = ~np.eye(3, dtype=bool)

    def option(config: MipConfig, name: str) -> Any:
        return mip_rounds_module._build_mip(costs, keep, [], config).highs.getOptionValue(name)[1]

    assert option(MipConfig(), "mip_heuristic_effort") == 0.0
    assert option(MipConfig(), "mip_pscost_minreliable") == 0
    tuned = MipConfig(presolve=True, heuristic_effort=0.3, pscost_min_reliable=5)
    assert option(tuned, "mip_heuristic_effort") == 0.3
    assert option(tuned, "mip_pscost_minreliable") == 5
    assert option(tuned, "presolve") == "on"
