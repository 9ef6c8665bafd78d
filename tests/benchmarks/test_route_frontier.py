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
