"""Fitting the driving-distance computation into a plan's time limit: probe, project, coarsen if needed.

The distance matrix of a store plan is one Dijkstra run per side end over the free-space graph
(:meth:`.costs.FreeSpaceGraph.distances`); on a 500-side store at 0.10 m it takes tens of seconds, most of a
60 s ``--time-limit``. :func:`fit_graph` times a few Dijkstra runs, projects the whole matrix and, when it
would take more than the share of the limit it is given, rebuilds the graph with coarser cells (exact
shortest paths on that coarser graph; a stated, smaller-scale degradation instead of a blown limit).
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, replace

import numpy as np
import numpy.typing as npt

from ..geometry import GridFrame
from .costs import FreeSpaceGraph, PathParams

__all__ = ["GraphFit", "fit_graph"]

log = logging.getLogger(__name__)

_PROBE_SOURCES = 4  # Dijkstra runs timed to project the whole matrix


@dataclass(frozen=True, slots=True, eq=False)
class GraphFit:
    """The free-space graph to compute distances on, and what fitting it cost.

    Attributes
    ----------
    graph
        The graph (the one asked for, or a coarser one).
    projected_s
        Projected seconds of the distance matrix on the graph asked for.
    warning
        One line saying the graph was coarsened and why, or ``None``.
    """

    graph: FreeSpaceGraph
    projected_s: float
    warning: str | None


def _probe_seconds(graph: FreeSpaceGraph, n_sources: int) -> float:
    """Projected seconds for ``n_sources`` Dijkstra runs on ``graph``, from timing a few of them."""
    k = min(_PROBE_SOURCES, graph.n_nodes)
    if k == 0 or n_sources == 0:
        return 0.0
    probe = np.linspace(0, graph.n_nodes - 1, k).astype(np.int64)
    t = time.perf_counter()
    graph.distances(probe, probe[:1])
    return (time.perf_counter() - t) / k * n_sources


def fit_graph(
    free: npt.NDArray[np.bool_],
    frame: GridFrame,
    params: PathParams,
    n_sources: int,
    budget_s: float,
    max_resolution_m: float,
) -> GraphFit:
    """Build the free-space graph whose distance matrix (``n_sources`` Dijkstra runs) fits in ``budget_s``.

    Parameters
    ----------
    free, frame, params
        As for :class:`~.costs.FreeSpaceGraph`.
    n_sources
        Dijkstra runs the distance matrix needs (side ends and the depot).
    budget_s
        Seconds the matrix may take.
    max_resolution_m
        The coarsest cell size allowed; the graph is never coarser, even if the budget is then exceeded.

    Returns
    -------
    GraphFit
        The graph, the projection on the graph asked for, and a warning when it was coarsened.

    Notes
    -----
    Dijkstra on the grid graph costs about ``N log N`` for ``N`` cells, and merging cells ``f x f`` divides
    ``N`` by ``f^2``, so the resolution is multiplied by the smallest whole ``f`` with
    ``projected / f^2 <= budget`` (capped at ``max_resolution_m``). Cells merge as in
    :class:`~.costs.FreeSpaceGraph`: a coarse cell is free only if all its fine cells are, so every path on
    the coarse graph is drivable and at most a cell longer per turn than on the fine one.
    """
    graph = FreeSpaceGraph(free, frame, params)
    projected = _probe_seconds(graph, n_sources)
    if projected <= budget_s:
        return GraphFit(graph, projected, None)
    base = graph.frame.resolution
    most = max(1, math.floor(max_resolution_m / base + 1e-9))
    left = max(budget_s, 0.0)
    f = min(most, max(2, math.ceil(math.sqrt(projected / max(budget_s, 1e-3)))))
    if f <= 1:
        return GraphFit(graph, projected, f"driving distances projected at {projected:.1f} s ({left:.1f} s left)")
    coarse = FreeSpaceGraph(free, frame, replace(params, resolution_m=base * f))
    warning = (
        f"driving distances on a {coarse.frame.resolution:.2f} m path graph instead of {base:.2f} m: at "
        f"{base:.2f} m they were projected at {projected:.1f} s of the {left:.1f} s they may take within the time "
        "limit (connections may be slightly longer than the shortest)"
    )
    log.warning("%s", warning)
    return GraphFit(coarse, projected, warning)
