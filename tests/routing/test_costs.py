import itertools
import math

import numpy as np
import pytest

from retailmap.geometry import GridFrame, Pose2D
from retailmap.routing.costs import FreeSpaceGraph, PathParams, polyline_length


def _room(h=40, w=60, wall=True):
    free = np.ones((h, w), dtype=bool)
    if wall:  # a vertical wall with a gap at the bottom
        free[0:30, 28:32] = False
    return free, GridFrame(0.1, Pose2D(0.0, 0.0, 0.0), h, w)


def test_straight_distance_is_euclidean_within_bound():
    """In open space the graph distance is within 2.7 % of the straight line and never shorter."""
    free, frame = _room(wall=False)
    g = FreeSpaceGraph(free, frame, PathParams(resolution_m=0.1))
    a, b = g.snap([[0.55, 0.55], [5.05, 2.35]])
    d = g.distances(np.array([a]), np.array([b]))[0, 0]
    straight = float(np.hypot(*(g.node_position(np.array([b])) - g.node_position(np.array([a])))[0]))
    assert straight <= d <= straight * 1.028


def test_path_goes_around_the_wall():
    """A path from one side of a wall to the other goes through the gap and stays in free cells."""
    free, frame = _room()
    g = FreeSpaceGraph(free, frame, PathParams(resolution_m=0.1))
    a, b = g.snap([[1.0, 3.5], [5.0, 3.5]])
    d = g.distances(np.array([a]), np.array([b]))[0, 0]
    # must dip below the wall's lower end at y = 1.0 m: at least two slanted legs
    assert d > 2 * math.hypot(2.0, 2.5) - 0.2
    path = g.path(int(a), int(b))
    assert min(path[:, 1]) < 1.0
    for p, q in itertools.pairwise(path):
        assert g.line_free(p, q)
    assert polyline_length(path) <= d + 1e-9


def test_unreachable_is_inf_and_components_differ():
    """A closed-off pocket is unreachable: distance inf and a different component."""
    free, frame = _room(wall=False)
    free[:, 28:32] = False
    g = FreeSpaceGraph(free, frame)
    nodes = g.snap([[1.0, 1.0], [5.0, 1.0]])
    assert np.isinf(g.distances(nodes[:1], nodes[1:])[0, 0])
    assert g.component(nodes)[0] != g.component(nodes)[1]


def test_coarse_graph_keeps_origin_and_blocks_partial_cells():
    """Merging 0.05 m cells into 0.1 m ones keeps the map origin; a half-blocked coarse cell is not free."""
    free = np.ones((5, 5), dtype=bool)
    free[4, 0] = False  # lower-left fine cell
    g = FreeSpaceGraph(free, GridFrame(0.05, Pose2D(2.0, 3.0, 0.0), 5, 5), PathParams(resolution_m=0.1))
    assert g.frame.origin == Pose2D(2.0, 3.0, 0.0) and g.mask.shape == (3, 3)
    assert not g.mask[2, 0] and g.mask[2, 1]
    node = g.snap([[2.02, 3.02]])[0]  # inside the blocked coarse cell: snapped to a free neighbour
    pos = g.node_position(np.array([node]))[0]
    assert np.hypot(*(pos - [2.05, 3.05])) == pytest.approx(0.1)


@pytest.mark.parametrize("res", [0.05, 0.1, 0.2])
def test_distance_symmetric(res):
    """Driving distances are symmetric in an undirected free space."""
    free, frame = _room()
    g = FreeSpaceGraph(free, frame, PathParams(resolution_m=res))
    n = g.snap([[1.0, 3.5], [5.0, 3.5], [3.0, 0.5]])
    d = g.distances(n, n)
    np.testing.assert_allclose(d, d.T)
