"""What processing makes of coverage: the report entry, warnings, unfilmed stretches, spans cut to what was seen.

:func:`~retailmap.mapping.coverage.side_coverage` measures, per side, the stretches the usable frames saw. A
department map must not claim a department where the camera never looked: unfilmed stretches of at least
``min_gap_m`` are cut out of the department spans and shown as "not filmed" in the images and tables; every
side filmed over less than the threshold share of its length is a warning.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from .coverage import FILMED_FRACTION, SideCoverage
from .records import DepartmentSpan

#: ``side id -> ((start_m, end_m), ...)`` stretches along each face not seen by any usable frame.
Stretches = Mapping[int, Sequence[tuple[float, float]]]


def unfilmed_stretches(coverage: SideCoverage, min_gap_m: float) -> tuple[tuple[float, float], ...]:
    """The stretches of a side nobody saw, at least ``min_gap_m`` long, in metres from ``face_start``.

    Shorter gaps (half a frame between two views, a few centimetres at a face's end) are left out: the
    segmentation bridges them and they would only speckle the map.
    """
    out: list[tuple[float, float]] = []
    at = 0.0
    for s0, s1 in (*coverage.seen, (coverage.length_m, coverage.length_m)):
        lo, hi = at, max(min(s0, coverage.length_m), 0.0)
        if hi - lo >= min_gap_m and hi - lo > 0:
            out.append((lo, hi))
        at = max(at, s1)
    return tuple(out)


def cut_spans(spans: Sequence[DepartmentSpan], unfilmed: Stretches, min_length_m: float = 1e-6) -> list[DepartmentSpan]:
    """Remove the unfilmed stretches from department spans (a span across a gap becomes two)."""
    out: list[DepartmentSpan] = []
    for sp in spans:
        pieces = [(sp.start_m, sp.end_m)]
        for g0, g1 in unfilmed.get(sp.side_id, ()):
            nxt: list[tuple[float, float]] = []
            for a, b in pieces:
                if g1 <= a or g0 >= b:
                    nxt.append((a, b))
                    continue
                if g0 - a > min_length_m:
                    nxt.append((a, g0))
                if b - g1 > min_length_m:
                    nxt.append((g1, b))
            pieces = nxt
        out.extend(DepartmentSpan(sp.side_id, sp.shelf_id, sp.department_id, a, b) for a, b in pieces)
    return out


def coverage_entry(coverage: Sequence[SideCoverage], threshold: float = FILMED_FRACTION) -> dict[str, Any]:
    """The ``coverage`` entry of ``report.json``.

    ``{"sides_total", "sides_filmed", "filmed_threshold", "per_side": [{"side_id", "filmed_fraction"}]}``; a side
    counts as filmed at ``threshold`` of its length.
    """
    return {
        "sides_total": len(coverage),
        "sides_filmed": sum(c.filmed(threshold) for c in coverage),
        "filmed_threshold": threshold,
        "per_side": [{"side_id": c.side_id, "filmed_fraction": round(c.filmed_fraction, 4)} for c in coverage],
    }


def coverage_warnings(coverage: Sequence[SideCoverage], threshold: float = FILMED_FRACTION) -> list[str]:
    """One warning per side filmed over less than ``threshold`` of its length."""
    return [
        f"side {c.side_id} filmed over {100 * c.filmed_fraction:.0f} % of its {c.length_m:.2f} m "
        f"(below {100 * threshold:.0f} %): its unfilmed stretches are marked 'not filmed'"
        for c in coverage
        if not c.filmed(threshold)
    ]
