"""The 3-node ATSP <-> STSP transform: costs preserved both ways, broken tours rejected."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from retailmap.errors import CostMatrixError, TourError
from retailmap.routing.transforms import (
    atsp_to_stsp,
    atsp_tour_to_stsp,
    big_m,
    check_costs,
    stsp_edges,
    stsp_to_atsp_tour,
    tour_cost,
)


@st.composite
def instance_and_tour(draw: st.DrawFn, max_n: int = 8) -> tuple[np.ndarray, np.ndarray]:
    n = draw(st.integers(2, max_n))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    costs = rng.integers(0, 50, size=(n, n))
    return costs, rng.permutation(n)


@given(instance_and_tour())
def test_encode_preserves_cost_and_decode_inverts(case: tuple[np.ndarray, np.ndarray]) -> None:
    """An ATSP tour encodes to an STSP tour of the same cost, and decoding gives the same tour back."""
    costs, tour = case
    n = costs.shape[0]
    tour = np.roll(tour, -int(np.flatnonzero(tour == 0)[0]))  # decode starts at vertex 0
    dense = atsp_to_stsp(costs)
    np.testing.assert_array_equal(dense, dense.T)
    stsp = atsp_tour_to_stsp(tour, n)
    assert tour_cost(dense, stsp) == tour_cost(check_costs(costs), tour)
    np.testing.assert_array_equal(stsp_to_atsp_tour(stsp, n), tour)


@given(instance_and_tour(), st.integers(0, 100), st.booleans())
def test_decode_any_rotation_and_direction(case: tuple[np.ndarray, np.ndarray], shift: int, rev: bool) -> None:
    """The STSP tour read from any node, in either direction, decodes to a rotation of the same ATSP tour."""
    costs, tour = case
    n = costs.shape[0]
    stsp = np.roll(atsp_tour_to_stsp(tour, n), shift)
    if rev:
        stsp = stsp[::-1]
    decoded = stsp_to_atsp_tour(stsp, n)
    k = int(np.flatnonzero(decoded == tour[0])[0])
    np.testing.assert_array_equal(np.roll(decoded, -k), tour)
    assert tour_cost(atsp_to_stsp(costs), stsp) == tour_cost(check_costs(costs), decoded)


@given(instance_and_tour(), st.data())
def test_decode_rejects_broken_chains(case: tuple[np.ndarray, np.ndarray], data: st.DataObject) -> None:
    """Swapping two STSP nodes of different triples breaks a chain (uses an M edge) and is rejected."""
    costs, tour = case
    n = costs.shape[0]
    stsp = atsp_tour_to_stsp(tour, n)
    i = data.draw(st.integers(0, 3 * n - 1))
    j = data.draw(st.integers(0, 3 * n - 1).filter(lambda j: j // 3 != i // 3))
    stsp[[i, j]] = stsp[[j, i]]
    with pytest.raises(TourError):
        stsp_to_atsp_tour(stsp, n)
    assert tour_cost(atsp_to_stsp(costs), stsp) >= big_m(check_costs(costs))


def test_decode_rejects_non_permutations() -> None:
    """A tour of the wrong length or with repeated nodes is rejected."""
    with pytest.raises(TourError, match="entries"):
        stsp_to_atsp_tour(np.arange(5), 2)
    with pytest.raises(TourError, match="permutation"):
        stsp_to_atsp_tour(np.array([0, 2, 4, 1, 3, 3]), 2)


@given(instance_and_tour())
@settings(max_examples=30)
def test_big_m_exceeds_every_atsp_tour(case: tuple[np.ndarray, np.ndarray]) -> None:
    """M is larger than the cost of any ATSP tour, so an optimal STSP tour never uses an M edge."""
    costs, tour = case
    assert tour_cost(check_costs(costs), tour) < big_m(check_costs(costs))


def test_sparse_edges_are_the_finite_entries() -> None:
    """The sparse view lists exactly the STSP pairs below M, with their costs, u < v."""
    costs = np.array([[0, 3, 1], [2, 0, 5], [4, 6, 0]])
    dense = atsp_to_stsp(costs)
    e = stsp_edges(costs)
    m = big_m(check_costs(costs))
    assert e.n_nodes == 9 and e.n_edges == 2 * 3 + 3 * 2
    assert np.all(e.u < e.v)
    np.testing.assert_array_equal(dense[e.u, e.v], e.w)
    finite = np.argwhere(np.triu(dense < m, k=1))
    assert {tuple(p) for p in finite.tolist()} == set(zip(e.u.tolist(), e.v.tolist(), strict=True))
    assert int(dense[2 * 3 + 0, 1]) == 3  # u_{2n+0} - u_1 carries s_01


@pytest.mark.parametrize(
    ("costs", "problem"),
    [
        (np.zeros((2, 3), dtype=int), "square"),
        (np.array([[0.0, 1.5], [1.0, 0.0]]), "integers"),
        (np.array([[0, -1], [1, 0]]), "negative"),
    ],
)
def test_check_costs_rejects_bad_matrices(costs: np.ndarray, problem: str) -> None:
    """Non-square, fractional or negative cost matrices raise CostMatrixError."""
    with pytest.raises(CostMatrixError, match=problem):
        check_costs(costs)
