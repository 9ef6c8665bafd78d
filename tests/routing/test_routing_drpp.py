"""Laporte's DRPP -> ATSP transform, its decode, and the walk expansion on a digraph."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from retailmap.errors import CostMatrixError, TourError
from retailmap.routing import drpp_to_atsp, read_drpp, solve_atsp, tour_to_arc_order
from retailmap.routing.drpp_walk import ClosedWalk, campos_to_atsp, expand_walk, graph_paths, verify_walk

DATA = Path(__file__).resolve().parents[1] / "data" / "routing"


def test_transform_without_and_with_depot() -> None:
    """Vertices are the required arcs (plus depot 0); costs are the connections; service costs added once."""
    connect = np.array([[0, 4], [2, 0]])
    plain = drpp_to_atsp([5, 3], connect)
    np.testing.assert_array_equal(plain.costs, connect)
    assert not plain.has_depot and plain.required_total == 8 and plain.route_cost(6) == 14
    depot = drpp_to_atsp([5, 3], connect, from_depot=[7, 1], to_depot=[0, 9])
    np.testing.assert_array_equal(depot.costs, [[0, 7, 1], [0, 0, 4], [9, 2, 0]])
    np.testing.assert_array_equal(depot.arc_of_vertex, [-1, 0, 1])
    assert depot.has_depot


def test_decode_order_from_depot_and_rejects_bad_tours() -> None:
    """A tour decodes to the arc order read from the depot; a tour missing an arc raises TourError."""
    t = drpp_to_atsp([1, 1, 1], np.zeros((3, 3), dtype=int), from_depot=[0, 0, 0], to_depot=[0, 0, 0])
    np.testing.assert_array_equal(tour_to_arc_order(t, [2, 0, 3, 1]), [2, 0, 1])
    with pytest.raises(TourError, match="once"):
        tour_to_arc_order(t, [0, 1, 1, 2])
    with pytest.raises(TourError):
        tour_to_arc_order(t, [0, 1, 2])


def test_transform_rejects_bad_input() -> None:
    """Wrong shapes, floats, negatives and a half-given depot raise CostMatrixError."""
    with pytest.raises(CostMatrixError, match="shape"):
        drpp_to_atsp([1, 2], np.zeros((3, 3), dtype=int))
    with pytest.raises(CostMatrixError, match="integers"):
        drpp_to_atsp([1, 2], np.zeros((2, 2)))
    with pytest.raises(CostMatrixError, match="negative"):
        drpp_to_atsp([1, -2], np.zeros((2, 2), dtype=int))
    with pytest.raises(CostMatrixError, match="both"):
        drpp_to_atsp([1, 2], np.zeros((2, 2), dtype=int), from_depot=[0, 0])


def test_tiny_drpp_optimum_and_cheapest_parallel_copy() -> None:
    """Tiny hand-checked instance: optimum 5 + 4 + 3 + 2 = 14; deadheading 1 -> 2 uses the cost-1 copy."""
    inst = read_drpp(DATA / "tiny.drpp")
    paths = graph_paths(inst)
    assert paths.dist[0, 1] == 1 and paths.cheapest_arc[0, 1] == 1
    assert paths.dist[3, 2] == 2 + 1 + 4  # 4 -> 1 -> 2 (cheap copy) -> 3
    for depot in (None, 2):
        transform, paths = campos_to_atsp(inst, depot=depot)
        result = solve_atsp(transform.costs, solver="exact")
        walk = expand_walk(inst, paths, tour_to_arc_order(transform, result.tour), depot=depot)
        assert walk.cost == transform.route_cost(result.cost) == 14
        assert int(walk.serviced.sum()) == 2


def test_verify_walk_rejects_missed_or_repeated_service() -> None:
    """A walk that services a required arc twice, a non-required arc, or is not closed is rejected."""
    inst = read_drpp(DATA / "tiny.drpp")
    good = ClosedWalk(np.array([0, 2, 3, 4]), np.array([True, False, True, False]), 14)
    verify_walk(inst, good)
    twice = ClosedWalk(np.array([0, 2, 3, 4, 0, 5]), np.array([True, False, True, False, True, False]), 29)
    with pytest.raises(TourError, match="twice"):
        verify_walk(inst, twice)
    wrong = ClosedWalk(np.array([0, 2, 3, 4]), np.array([True, True, True, False]), 14)
    with pytest.raises(TourError, match="non-required"):
        verify_walk(inst, wrong)
    broken = ClosedWalk(np.array([0, 3, 4]), np.array([True, True, False]), 10)
    with pytest.raises(TourError, match="closed"):
        verify_walk(inst, broken)
