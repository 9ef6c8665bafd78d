"""The paper's baseline: from the depot, always drive to the nearest unvisited required arc.

Works on the ATSP directly (vertex 0 is the depot; nearest = cheapest ``s_ij`` from the current vertex, ties
to the lowest index) and returns the tour encoded on the STSP like every other solver. It proves nothing.
"""

from __future__ import annotations

import time

import numpy as np
from numpy.typing import NDArray

from ..transforms import atsp_tour_to_stsp, tour_cost
from .base import Clock, SolveResult, SolverKind, SolverParams, StspProblem

__all__ = ["nearest_neighbour_tour", "solve"]


def nearest_neighbour_tour(costs: NDArray[np.int64], start: int = 0) -> NDArray[np.int64]:
    """``(n,) int64`` nearest-neighbour ATSP tour from ``start``, deterministic."""
    n = costs.shape[0]
    visited = np.zeros(n, dtype=bool)
    tour = np.empty(n, dtype=np.int64)
    cur = start
    for k in range(n):
        tour[k] = cur
        visited[cur] = True
        if k == n - 1:
            break
        row = np.where(visited, np.iinfo(np.int64).max, costs[cur])
        cur = int(np.argmin(row))
    return tour


def solve(
    problem: StspProblem,
    params: SolverParams,
    *,
    rng: np.random.Generator,
    clock: Clock = time.monotonic,
    incumbent: SolveResult | None = None,
) -> SolveResult:
    """Nearest-neighbour tour from vertex 0 (``rng`` and ``incumbent`` unused: the baseline is what it is)."""
    start = clock()
    tour = atsp_tour_to_stsp(nearest_neighbour_tour(problem.atsp), problem.n)
    cost = tour_cost(problem.dense, tour)
    return SolveResult(tour, cost, None, False, SolverKind.GREEDY, clock() - start)
