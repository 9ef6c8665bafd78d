import itertools
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from retailmap.catalog import Catalog, Department, Product
from retailmap.mapping.departments import (
    SegmentationParams,
    allowed_matrix,
    department_totals,
    segment_side,
    segment_sides,
    segment_string,
)
from retailmap.mapping.records import SoftObject
from retailmap.shelves.records import ShelfSide


def _catalog():
    depts = (Department("a", "A", "#ff0000"), Department("b", "B", "#00ff00"), Department("c", "C", "#0000ff"))
    prods = (
        Product("pa", "pa", "x", 0.2, 0.3, ("a",)),
        Product("pb", "pb", "x", 0.2, 0.3, ("b",)),
        Product("pc", "pc", "x", 0.2, 0.3, ("c",)),
        Product("pab", "pab", "x", 0.2, 0.3, ("a", "b")),  # shared by a and b
    )
    return Catalog(Path("."), depts, prods)


def _obj(i, along, probs):
    p = np.asarray(probs, dtype=float)
    return SoftObject(i, 0, along, 0.1, 0, np.array([along, 0.0]), p / p.sum())


def _brute(logp, kmax, penalty):
    n, _t = logp.shape
    best = -np.inf
    for k in range(1, min(kmax, n) + 1):
        for cuts in itertools.combinations(range(1, n), k - 1):
            b = (0, *cuts, n)
            v = sum(logp[b[i] : b[i + 1]].sum(axis=0).max() - penalty for i in range(k))
            best = max(best, v)
    return best


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 7), st.integers(1, 3), st.integers(1, 4), st.floats(0, 3), st.integers(0, 10**6))
def test_dp_matches_brute_force(n, t, kmax, penalty, seed):
    """The DP finds the same optimum as enumerating every segmentation."""
    logp = np.log(np.random.default_rng(seed).dirichlet(np.ones(t), size=n))
    runs = segment_string(logp, kmax, penalty)
    value = sum(logp[a:b, d].sum() - penalty for a, b, d in runs)
    assert value == pytest.approx(_brute(logp, kmax, penalty))
    assert runs[0][0] == 0 and runs[-1][1] == n and len(runs) <= kmax
    assert all(r[1] == s[0] for r, s in itertools.pairwise(runs))


def test_segmentation_recovers_two_departments_with_one_outlier():
    """Six 'a' objects then four 'b' objects, one 'a' misread as 'c': two departments, the outlier relabelled."""
    cat = _catalog()
    objs = [_obj(i, 0.2 + 0.2 * i, [0.8, 0.1, 0.05, 0.05]) for i in range(6)]
    objs[3] = _obj(3, 0.8, [0.2, 0.05, 0.7, 0.05])
    objs += [_obj(6 + i, 1.5 + 0.2 * i, [0.05, 0.85, 0.05, 0.05]) for i in range(4)]
    spans, relabelled = segment_side(0, 7, 2.4, objs, cat, SegmentationParams(segment_penalty=2.0))
    assert [s.department_id for s in spans] == ["a", "b"]
    assert spans[0].start_m == 0.0 and spans[-1].end_m == 2.4
    assert spans[0].end_m == pytest.approx(0.5 * (1.2 + 0.1 + 1.5 - 0.1))
    assert relabelled[3].label == 0  # 'c' cannot stand in 'a': most likely allowed product is 'pa'
    totals = department_totals(spans)
    assert sum(totals.values()) == pytest.approx(2.4)


def test_shared_product_supports_both_departments():
    """A product allowed in two departments does not force a boundary between them."""
    cat = _catalog()
    objs = [_obj(i, 0.3 * i, [0.45, 0.0, 0.0, 0.55]) for i in range(5)]
    spans, _ = segment_side(0, 0, 1.5, objs, cat)
    assert len(spans) == 1 and spans[0].department_id == "a"


def test_section_snapping():
    """With a standard section width the boundary moves to the nearest section multiple between the runs."""
    cat = _catalog()
    objs = [_obj(i, 0.1 + 0.2 * i, [0.9, 0.03, 0.03, 0.04]) for i in range(3)]
    objs += [_obj(3 + i, 0.75 + 0.2 * i, [0.03, 0.9, 0.03, 0.04]) for i in range(3)]
    spans, _ = segment_side(0, 0, 1.2, objs, cat, SegmentationParams(section_width_m=0.6))
    assert spans[0].end_m == pytest.approx(0.6)


def test_allowed_matrix_and_params_validation():
    """The allowed matrix follows the catalog; nonsense parameters are refused."""
    np.testing.assert_array_equal(allowed_matrix(_catalog())[3], [True, True, False])
    with pytest.raises(ValueError, match="prob_floor"):
        SegmentationParams(prob_floor=0.0)
    assert segment_side(0, 0, 1.0, [], _catalog()) == ([], [])


def test_segment_sides_is_segment_side_per_side_with_objects():
    """Every side that holds objects is segmented on its own face length; sides without objects get nothing."""
    cat = _catalog()

    def side(i, length):
        a, b = np.array([0.0, float(i)]), np.array([length, float(i)])
        return ShelfSide(i, 10 + i, 0, a, b, a, b, 0.61)

    sides = [side(0, 1.2), side(1, 2.0), side(2, 3.0)]
    on0 = [_obj(i, 0.2 + 0.3 * i, [0.9, 0.03, 0.03, 0.04]) for i in range(3)]
    on2 = [
        SoftObject(5 + i, 2, 0.5 + 0.4 * i, 0.1, 0, np.array([0.0, 2.0]), np.array([0.03, 0.9, 0.03, 0.04]))
        for i in range(4)
    ]
    spans, objs = segment_sides(on2 + on0, sides, cat)
    assert [(s.side_id, s.shelf_id, s.department_id) for s in spans] == [(0, 10, "a"), (2, 12, "b")]
    assert spans[0].end_m == pytest.approx(1.2) and spans[1].end_m == pytest.approx(3.0)
    assert [o.id for o in objs] == [0, 1, 2, 5, 6, 7, 8]


def test_lookalike_runners_up_do_not_invent_a_boundary():
    """Shared products whose runner-up is a lookalike of another department stay in their neighbours'.

    Nine objects of the shared product 'pab' (a and b), each giving 0.24 to the a-only lookalike 'pa', then
    four b-only objects: with the paper's plain sum the runners-up add up to an 'a' run (the seed-5 failure of
    the seed sweep); the sharpened posterior keeps one 'b' department.
    """
    cat = _catalog()
    objs = [_obj(i, 0.1 + 0.2 * i, [0.24, 0.0, 0.24, 0.52]) for i in range(9)]
    objs += [_obj(9 + i, 1.9 + 0.2 * i, [0.05, 0.85, 0.05, 0.05]) for i in range(4)]
    plain, _ = segment_side(0, 0, 2.7, objs, cat, SegmentationParams(posterior_power=1.0))
    assert [s.department_id for s in plain] == ["a", "b"]
    spans, _ = segment_side(0, 0, 2.7, objs, cat)
    assert [s.department_id for s in spans] == ["b"]
    with pytest.raises(ValueError, match="posterior_power"):
        SegmentationParams(posterior_power=0.5)
