"""Processing's use of coverage: unfilmed stretches, spans cut to what was seen, report entry and warnings."""

import pytest

from retailmap.mapping.coverage import SideCoverage
from retailmap.mapping.filmed import coverage_entry, coverage_warnings, cut_spans, unfilmed_stretches
from retailmap.mapping.records import DepartmentSpan

COV = SideCoverage(3, 6.0, 0.7, ((0.05, 2.0), (2.1, 3.0), (4.8, 5.95)), 12)


def test_unfilmed_stretches_skip_short_gaps():
    """Gaps of 5 cm at the ends and 10 cm between views are bridged; the 1.8 m gap is unfilmed."""
    assert unfilmed_stretches(COV, 0.3) == ((3.0, 4.8),)
    assert unfilmed_stretches(COV, 0.0) == ((0.0, 0.05), (2.0, 2.1), (3.0, 4.8), (5.95, 6.0))
    never = SideCoverage(4, 2.5, 0.0, (), 0)
    assert unfilmed_stretches(never, 0.3) == ((0.0, 2.5),)


def test_spans_are_cut_at_unfilmed_stretches():
    """A span across the gap becomes two pieces; spans of other sides and outside the gap are kept."""
    spans = [
        DepartmentSpan(3, 1, "a", 0.0, 4.0),
        DepartmentSpan(3, 1, "b", 4.0, 6.0),
        DepartmentSpan(5, 1, "a", 0.0, 6.0),
    ]
    out = cut_spans(spans, {3: [(3.0, 4.8)]})
    got = [(s.side_id, s.department_id, s.start_m, s.end_m) for s in out]
    assert got == [(3, "a", 0.0, 3.0), (3, "b", 4.8, 6.0), (5, "a", 0.0, 6.0)]
    total = sum(s.length_m for s in out if s.side_id == 3)
    assert total == pytest.approx(6.0 - 1.8)
    split = cut_spans([DepartmentSpan(3, 1, "a", 0.0, 6.0)], {3: [(1.0, 2.0), (3.0, 4.0)]})
    assert [(s.start_m, s.end_m) for s in split] == [(0.0, 1.0), (2.0, 3.0), (4.0, 6.0)]


def test_report_entry_and_warnings():
    """Sides under 90 % are counted as not filmed and each gets one warning naming it."""
    good = SideCoverage(1, 4.0, 0.97, ((0.0, 3.88),), 20)
    entry = coverage_entry([good, COV])
    assert entry["sides_total"] == 2 and entry["sides_filmed"] == 1
    assert entry["per_side"] == [{"side_id": 1, "filmed_fraction": 0.97}, {"side_id": 3, "filmed_fraction": 0.7}]
    (w,) = coverage_warnings([good, COV])
    assert "side 3" in w and "70 %" in w
