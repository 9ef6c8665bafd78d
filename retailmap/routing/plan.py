"""The store planner: from an occupancy map to the shortest route that films every shelf side.

map -> shelves and sides (:mod:`retailmap.shelves`) -> free-space driving distances between side ends
(:mod:`.costs`) -> DRPP -> ATSP (:mod:`.drpp`) -> STSP -> solve -> decode (:mod:`.solve`) -> route with
waypoints and drivable path (:mod:`.route`).
"""

from __future__ import annotations

import dataclasses
import logging
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ..config import check
from ..errors import NoShelvesError, RoutingError, StartPoseError
from ..geometry import FloatArray, Pose2D
from ..maps import OccupancyGrid
from ..shelves import ShelfExtraction, ShelfParams, SideResult, extract_shelves, shelf_sides
from ..shelves.records import Shelf
from .costs import FreeSpaceGraph, PathParams
from .drpp import drpp_to_atsp, tour_to_arc_order
from .graph_budget import fit_graph
from .route import DroppedSide, Route
from .solve import solve_atsp
from .solvers.base import SolverKind, SolverParams
from .trace import assemble_route

log = logging.getLogger(__name__)

Progress = Callable[[str], None]

_TRACE_RESERVE_S = 1.0  # kept from the time limit for the greedy baseline and tracing the path after solving
_MIN_SOLVE_S = 1.0  # the solver gets at least this long even when extraction used up the limit


def _quiet(_: str) -> None:
    return None


@dataclass(frozen=True, slots=True)
class PlanParams:
    """Route-planning settings (TOML table ``[plan]``).

    Attributes
    ----------
    waypoint_spacing_m
        Waypoint spacing along shelf sides (the filmed stretches, driven straight).
    connection_spacing_m
        Waypoint spacing along the connecting paths between sides.
    snap_m
        How far a side end or the start may lie from the drivable graph and still be snapped onto it.
    setup_share
        Share of the time limit that shelf extraction and driving distances may take together; the solver
        gets the rest. Distances projected to take longer are computed on a coarser path graph
        (:func:`.graph_budget.fit_graph`), with a warning.
    max_path_resolution_m
        The coarsest path-graph cell that coarsening may reach (the route's connections get at most about
        this much longer per turn).
    """

    waypoint_spacing_m: float = 0.5
    connection_spacing_m: float = 1.0
    snap_m: float = 0.3
    setup_share: float = 0.5
    max_path_resolution_m: float = 0.3

    def __post_init__(self) -> None:
        check(
            0.01 <= self.waypoint_spacing_m <= 100,
            f"waypoint_spacing_m must be in [0.01, 100], got {self.waypoint_spacing_m}",
        )
        check(
            0.01 <= self.connection_spacing_m <= 100,
            f"connection_spacing_m must be in [0.01, 100], got {self.connection_spacing_m}",
        )
        check(self.snap_m >= 0, "snap_m must be >= 0")
        check(0.05 <= self.setup_share <= 0.95, f"setup_share must be in [0.05, 0.95], got {self.setup_share}")
        check(
            0.01 <= self.max_path_resolution_m <= 1.0,
            f"max_path_resolution_m must be in [0.01, 1] m, got {self.max_path_resolution_m}",
        )


@dataclass(frozen=True, slots=True, eq=False)
class PlanResult:
    """A planned route with the shelves and sides it was planned on."""

    route: Route
    extraction: ShelfExtraction
    sides: SideResult


def _mm(d: FloatArray) -> npt.NDArray[np.int64]:
    return np.rint(np.asarray(d) * 1000.0).astype(np.int64)


def _choose_start(graph: FreeSpaceGraph, side_nodes: npt.NDArray[np.int64]) -> tuple[int, Pose2D]:
    """The drivable node nearest the map origin within the component holding the most side ends."""
    comps = graph.component(side_nodes)
    comps = comps[comps >= 0]
    if len(comps) == 0:
        raise RoutingError("no shelf side can be reached in free space")
    main = int(np.bincount(comps).argmax())
    nodes = np.flatnonzero(graph.component(np.arange(graph.n_nodes)) == main)
    pos = graph.node_position(nodes)
    k = int(np.argmin(np.hypot(pos[:, 0], pos[:, 1])))
    return int(nodes[k]), Pose2D(float(pos[k, 0]), float(pos[k, 1]), 0.0)


def _start_node(graph: FreeSpaceGraph, grid: OccupancyGrid, start: Pose2D, snap_m: float) -> int:
    xy = np.array([[start.x, start.y]])
    if not grid.frame.contains(xy)[0]:
        raise StartPoseError(f"start ({start.x:.2f}, {start.y:.2f}) is outside the map")
    rc = grid.frame.world_to_index(xy)[0]
    if not graph.fine[rc[0], rc[1]]:
        raise StartPoseError(
            f"start ({start.x:.2f}, {start.y:.2f}) is inside an obstacle or within the robot radius of one"
        )
    node = int(graph.snap(xy, snap_m)[0])
    if node < 0:
        raise StartPoseError(f"start ({start.x:.2f}, {start.y:.2f}) is in a space too narrow to drive")
    return node


def plan_route(
    grid: OccupancyGrid,
    *,
    shelf_params: ShelfParams | None = None,
    path_params: PathParams | None = None,
    solver_params: SolverParams | None = None,
    plan_params: PlanParams | None = None,
    solver: str | SolverKind = SolverKind.AUTO,
    start: Pose2D | None = None,
    rng: np.random.Generator | int | None = 0,
    progress: Progress = _quiet,
    shelves: Sequence[Shelf] | None = None,
) -> PlanResult:
    """Plan the shortest closed route that drives along every reachable shelf side, camera facing it.

    Parameters
    ----------
    grid
        The store map.
    shelf_params, path_params, solver_params, plan_params
        Settings of each stage; defaults from the paper where it gives them. ``solver_params.time_limit_s``
        bounds the whole plan: the solver gets what extraction and driving distances left of it.
    solver
        ``auto`` (exact within the time limit, else LKH), ``exact``, ``lkh`` or ``greedy``.
    start
        The robot's start / dock pose (the depot). Default: the drivable cell nearest the map origin, in the
        free-space component holding most shelf sides (SLAM maps start at their origin).
    rng
        Seed for LKH.
    progress
        Called with a short message at each stage.
    shelves
        A shelf layer to plan on instead of extracting one from the map (e.g. an edited layer read by
        :func:`retailmap.shelves.layer.read_layer`); its fixtures are not filmed unless ``route_fixtures``.

    Returns
    -------
    PlanResult
        The route (cost, bound, optimality, greedy baseline, ordered segments, waypoints, path) and the shelves.

    Raises
    ------
    NoShelvesError
        If the map has no shelves, or no side can be driven.
    StartPoseError
        If ``start`` is off the map, in an obstacle, or cannot reach the shelves.

    Notes
    -----
    Costs are integer millimetres: ``s_jk`` = free-space path length from the end of side ``j`` to the start
    of side ``k``; the depot is a zero-length required arc. The route cost is the ATSP tour cost plus the
    constant total side length (Laporte 1997), so minimizing the tour minimizes the route.
    """
    t0 = time.perf_counter()
    sp = shelf_params or ShelfParams()
    pp = plan_params or PlanParams()
    if shelves is None:
        progress("extracting shelves")
        extraction = extract_shelves(grid, sp)
    else:
        routed = tuple(s for s in shelves if s.kind != "fixture" or sp.route_fixtures)
        if not routed:
            raise NoShelvesError(f"{grid.name}: the shelf layer has no shelves to film ({len(shelves)} fixtures)")
        extraction = ShelfExtraction(routed, fixtures=tuple(s for s in shelves if s not in routed))
    sides_res = shelf_sides(extraction.shelves, grid, sp)
    dropped = [
        DroppedSide(i.shelf_id, i.edge, -1, f"{i.action}: {i.reason}")
        for i in sides_res.issues
        if i.action != "clipped"
    ]
    progress(f"{len(extraction.shelves)} shelves, {len(sides_res.sides)} sides; building free-space graph")
    limit_s = (solver_params or SolverParams()).time_limit_s
    fit = fit_graph(
        sides_res.drivable,
        grid.frame,
        path_params or PathParams(),
        len(sides_res.sides) + 1,
        budget_s=pp.setup_share * limit_s - (time.perf_counter() - t0),
        max_resolution_m=pp.max_path_resolution_m,
    )
    graph = fit.graph
    warnings = [] if fit.warning is None else [fit.warning]
    sides = list(sides_res.sides)
    starts = graph.snap(np.array([s.start for s in sides]).reshape(-1, 2), pp.snap_m)
    ends = graph.snap(np.array([s.end for s in sides]).reshape(-1, 2), pp.snap_m)
    if start is None:
        depot, start_pose = _choose_start(graph, np.concatenate([starts, ends]))
        start_source = "nearest drivable cell to the map origin"
    else:
        depot, start_pose, start_source = _start_node(graph, grid, start, pp.snap_m), start, "given"
    comp = graph.component(np.array([depot]))[0]
    keep = [
        i
        for i in range(len(sides))
        if starts[i] >= 0 and ends[i] >= 0 and graph.component(np.array([starts[i], ends[i]])).tolist() == [comp, comp]
    ]
    for i in sorted(set(range(len(sides))) - set(keep)):
        s = sides[i]
        dropped.append(DroppedSide(s.shelf_id, s.edge, s.id, "unreachable from the start in free space"))
        log.warning("side %d of shelf %d is unreachable from the start; planned without it", s.id, s.shelf_id)
    if not keep:
        if start is not None:
            raise StartPoseError(f"no shelf side can be reached from start ({start.x:.2f}, {start.y:.2f})")
        raise NoShelvesError(f"{grid.name}: no shelf side can be driven")
    sides = [sides[i] for i in keep]
    starts, ends = starts[keep], ends[keep]

    progress(f"driving distances between {len(sides)} sides")
    d = graph.distances(np.concatenate([ends, [depot]]), np.concatenate([starts, [depot]]))
    required = _mm(np.array([s.length for s in sides]))
    transform = drpp_to_atsp(required, _mm(d[:-1, :-1]), from_depot=_mm(d[-1, :-1]), to_depot=_mm(d[:-1, -1]))
    progress(f"solving the {len(sides) + 1}-vertex ATSP")
    params = solver_params or SolverParams()
    # The time limit is the whole plan's: what extraction and distances took is no longer the solver's.
    left = params.time_limit_s - (time.perf_counter() - t0) - _TRACE_RESERVE_S
    if left < _MIN_SOLVE_S:
        warnings.append(
            f"{params.time_limit_s - left:.1f} s of the {params.time_limit_s:.1f} s time limit used before solving; "
            f"the solver got {_MIN_SOLVE_S:.0f} s"
        )
        log.warning("%s", warnings[-1])
    params = dataclasses.replace(params, time_limit_s=max(left, _MIN_SOLVE_S))
    result = solve_atsp(transform.costs, solver=solver, params=params, rng=rng)
    greedy = solve_atsp(transform.costs, solver=SolverKind.GREEDY, params=solver_params)
    order = tour_to_arc_order(transform, result.tour)

    progress("tracing the drivable path")
    route = assemble_route(grid, graph, sides, starts, ends, depot, start_pose, order, pp)
    total = transform.route_cost(result.cost)
    bound = None if result.lower_bound is None else transform.route_cost(result.lower_bound)
    final = Route(
        map_name=grid.name,
        solver=result.solver.value,
        cost_m=total / 1000.0,
        lower_bound_m=None if bound is None else bound / 1000.0,
        optimal=result.optimal,
        greedy_cost_m=transform.route_cost(greedy.cost) / 1000.0,
        start=start_pose,
        start_source=start_source,
        segments=route[0],
        waypoints=route[1],
        path=route[2],
        seconds=time.perf_counter() - t0,
        dropped_sides=tuple(dropped),
        warnings=tuple(warnings) + result.warnings,
    )
    log.info(
        "route on %s: %.2f m (%s, optimal=%s), greedy %.2f m",
        grid.name,
        final.cost_m,
        final.solver,
        final.optimal,
        final.greedy_cost_m,
    )
    return PlanResult(final, extraction, sides_res)
