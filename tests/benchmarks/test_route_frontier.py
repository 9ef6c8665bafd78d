"""The route-frontier benchmark's band lines come from the plans: a store left unproven shows up as a count below
the band's size and as its gap, so a band that only looks proven cannot read as one."""

from typing import Any

import pytest


@pytest.fixture(scope="module")
def frontier(import_benchmark) -> Any:
    return import_benchmark("bench_route_frontier")


def test_bands_count_proofs_and_the_worst_gap_left(frontier: Any) -> None:
    """Two stores in 100-199 (one unproven at 0.5 %), one proven in 300-399; no line for an empty band."""
    results = [
        ("4x6", 108, 456.0, 456.0, True, 3.8),
        ("5x6", 132, 200.0, 199.0, False, 60.1),
        ("8x9", 300, 1199.78, 1199.78, True, 40.9),
    ]
    assert frontier.bands(results) == [
        "- 100-199 sides: proven 1/2, slowest proof 3.8 s, worst gap left 0.500 % of the route.",
        "- 300-399 sides: proven 1/1, slowest proof 40.9 s.",
    ]


def test_the_shapes_span_the_sizes_and_hold_the_tuned_grids(frontier: Any) -> None:
    """The sweep runs from the smallest grid (4 x 6) to the largest (10 x 12) and holds the three tuned grids."""
    cells = [int(r) * int(c) for r, c in (s.split("x") for s in frontier.SHAPES)]
    assert cells[0] == 24 and cells[-1] == 120 and len(frontier.SHAPES) == 27
    assert frontier.TUNED.issubset(frontier.SHAPES)


def test_irregular_stores_span_the_sizes(frontier: Any) -> None:
    """The irregular sweep runs from about 100 to about 500 sides, one seed per store, no seed twice."""
    sides = [frontier.approx_sides("irregular", s) for s in frontier.IRREGULAR]
    assert sides == sorted(sides) and sides[0] < 200 and 400 <= sides[-1] < 500
    assert len({s.split(":")[0] for s in frontier.IRREGULAR}) == len(frontier.IRREGULAR)
    assert frontier.approx_sides("grid", "4x6") == 108  # the grid store's perimeter units add 12


def test_an_irregular_store_is_seeded_and_every_gondola_is_found(import_benchmark) -> None:
    """Same seed, same map; another seed, another map; every gondola of a 2 x 3 store is one shelf."""
    from retailmap.shelves.extract import extract_shelves

    instances = import_benchmark("instances")
    store = instances.irregular_store(5, 2, 3)
    assert (store.data == instances.irregular_store(5, 2, 3).data).all()
    other = instances.irregular_store(6, 2, 3)
    assert other.data.shape != store.data.shape or (other.data != store.data).any()
    shelves = extract_shelves(store).shelves
    assert len(shelves) == 6 and {s.kind for s in shelves} == {"shelf"}
