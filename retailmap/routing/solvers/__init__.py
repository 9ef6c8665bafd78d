"""ATSP solvers on the 3-node STSP, one module each, all with the :class:`~.base.Solver` signature."""

from __future__ import annotations

from . import auto, exact, greedy, lkh
from .base import Solver as Solver
from .base import SolveResult as SolveResult
from .base import SolverKind as SolverKind
from .base import SolverParams as SolverParams
from .base import StspProblem as StspProblem

SOLVERS: dict[SolverKind, Solver] = {
    SolverKind.AUTO: auto.solve,
    SolverKind.EXACT: exact.solve,
    SolverKind.LKH: lkh.solve,
    SolverKind.GREEDY: greedy.solve,
}
"""The solver function of each kind."""
