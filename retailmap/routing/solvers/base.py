"""What every solver shares: the problem it is given, its parameters, the result record, the interface.

A solver is a function ``solve(problem, params, *, rng, clock, incumbent=None) -> SolveResult`` (see
:class:`Solver`). It solves the STSP of the 3-node transform (:mod:`retailmap.routing.transforms`) and returns
an STSP tour; :func:`retailmap.routing.solve.solve_atsp` decodes and verifies it.
"""

from __future__ import annotations

import enum
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from ...config import check
from ..transforms import StspEdges, atsp_to_stsp, big_m, check_costs, stsp_edges

__all__ = ["Clock", "SolveResult", "Solver", "SolverKind", "SolverParams", "StspProblem", "make_problem"]

_SECOND_COPIES = ("cpsat", "highs")

Clock = Callable[[], float]
"""A monotonic clock in seconds (``time.monotonic``; tests inject a fake one)."""


class SolverKind(enum.Enum):
    """The solvers behind :func:`retailmap.routing.solve.solve_atsp`."""

    AUTO = "auto"
    EXACT = "exact"
    LKH = "lkh"
    GREEDY = "greedy"


@dataclass(frozen=True, slots=True)
class SolverParams:
    """Solver settings (TOML table ``[routing]``).

    Attributes
    ----------
    time_limit_s
        Wall-time budget of one solve in seconds, everything included (the transform, LKH's setup); the
        exact solver returns its best tour and bound when it runs out.
    lkh_runs
        LKH ``RUNS`` (independent restarts; LKH-3 default 10, one is usually optimal on these sizes).
    lkh_max_trials
        LKH ``MAX_TRIALS`` per run; ``None`` = LKH's default (the number of nodes).
    seed_exact_with_lkh
        Give the exact solver an LKH tour as its first upper bound (it then often only has to prove it).
    max_cut_rounds
        Most LP cut rounds before the exact solver switches to the MIP phase.
    portfolio_min_n
        From this many ATSP vertices on, on a machine with two or more cores, the exact solver's MIP phase runs
        a second copy in a worker process and stops at the first proof; ``0`` = never.
    portfolio_second
        That second copy: ``"cpsat"`` (OR-Tools CP-SAT on a circuit model, when the optional ``cpsat`` extra is
        installed, else the HiGHS copy) or ``"highs"`` (the HiGHS MIP rounds with presolve on).
    cpsat_below_n
        CP-SAT is the second copy only below this many ATSP vertices; from it on, the HiGHS copy runs instead,
        whose bound rises faster on stores of 330-500 sides (docs/design.md section 4); ``0`` = CP-SAT at every
        size.
    """

    time_limit_s: float = 60.0
    lkh_runs: int = 1
    lkh_max_trials: int | None = None
    seed_exact_with_lkh: bool = True
    max_cut_rounds: int = 200
    portfolio_min_n: int = 40
    portfolio_second: str = "cpsat"
    cpsat_below_n: int = 320

    def __post_init__(self) -> None:
        check(self.time_limit_s > 0, f"time_limit_s {self.time_limit_s} must be > 0")
        check(self.lkh_runs >= 1, f"lkh_runs {self.lkh_runs} must be >= 1")
        check(self.lkh_max_trials is None or self.lkh_max_trials >= 1, "lkh_max_trials must be >= 1 or None")
        check(self.max_cut_rounds >= 0, f"max_cut_rounds {self.max_cut_rounds} must be >= 0")
        check(self.portfolio_min_n >= 0, f"portfolio_min_n {self.portfolio_min_n} must be >= 0")
        check(self.cpsat_below_n >= 0, f"cpsat_below_n {self.cpsat_below_n} must be >= 0")
        check(
            self.portfolio_second in _SECOND_COPIES,
            f"portfolio_second {self.portfolio_second!r} must be one of {', '.join(_SECOND_COPIES)}",
        )

    def second_copy(self, n: int) -> str:
        """The portfolio's second copy for an ATSP of ``n`` vertices: ``"cpsat"`` or ``"highs"``."""
        if self.portfolio_second == "cpsat" and 0 < self.cpsat_below_n <= n:
            return "highs"
        return self.portfolio_second


@dataclass(frozen=True, slots=True, eq=False)
class StspProblem:
    """An ATSP and its 3-node STSP, as handed to a solver.

    Attributes
    ----------
    atsp
        ``(n, n) int64`` ATSP costs, zero diagonal.
    dense
        ``(3n, 3n) int64`` symmetric STSP costs (:func:`~retailmap.routing.transforms.atsp_to_stsp`).
    edges
        Its finite edges only (:func:`~retailmap.routing.transforms.stsp_edges`).
    big_m
        The cost of the forbidden pairs in ``dense``.
    """

    atsp: NDArray[np.int64]
    dense: NDArray[np.int64]
    edges: StspEdges
    big_m: int

    @property
    def n(self) -> int:
        """Number of ATSP vertices."""
        return int(self.atsp.shape[0])


def make_problem(costs: NDArray[np.int64]) -> StspProblem:
    """Build the :class:`StspProblem` of an ATSP cost matrix (validated by ``check_costs``)."""
    s = check_costs(costs)
    return StspProblem(atsp=s, dense=atsp_to_stsp(s), edges=stsp_edges(s), big_m=big_m(s))


@dataclass(frozen=True, slots=True, eq=False)
class SolveResult:
    """A solver's answer.

    Attributes
    ----------
    tour
        ``(m,) int64`` the tour of the instance the solver was given: an STSP tour of ``3n`` nodes from a
        solver, an ATSP tour of ``n`` vertices starting at vertex 0 from ``solve_atsp``.
    cost
        Its cost (integer units of the cost matrix).
    lower_bound
        A proven lower bound on the optimum, or ``None`` if the solver has none.
    optimal
        ``True`` only if ``cost`` is proven optimal (then ``lower_bound == cost``).
    solver
        Which solver produced it.
    seconds
        Wall time spent.
    warnings
        What degraded the result (e.g. LKH stopped at the time limit without a tour), one line each.
    """

    tour: NDArray[np.int64]
    cost: int
    lower_bound: int | None
    optimal: bool
    solver: SolverKind
    seconds: float
    warnings: tuple[str, ...] = ()

    @property
    def gap(self) -> float | None:
        """Relative optimality gap ``(cost - lower_bound) / cost`` (0 when ``cost == 0``), or ``None``."""
        if self.lower_bound is None:
            return None
        return 0.0 if self.cost == 0 else (self.cost - self.lower_bound) / self.cost


class Solver(Protocol):
    """The interface of every solver module's ``solve`` function."""

    def __call__(
        self,
        problem: StspProblem,
        params: SolverParams,
        *,
        rng: np.random.Generator,
        clock: Clock = time.monotonic,
        incumbent: SolveResult | None = None,
    ) -> SolveResult:
        """Solve ``problem`` within ``params.time_limit_s``; ``incumbent`` is a known STSP tour to improve on."""
        ...
