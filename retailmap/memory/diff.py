"""Department changes between two labellings of a store's shelf sides (moved, grown, shrunk, added, removed).

Both the change report (confirmed state vs the latest run) and the simulator's truth of a revisit (the store
before vs after) describe department changes with :func:`department_changes`, so they can be compared.

Notes
-----
Per side and department ``d``, with ``O`` the stretches ``d`` held before and ``N`` after, ``gained = N minus O``
and ``lost = O minus N`` (pieces shorter than ``min_m`` dropped as segmentation jitter). Then ``d`` was

- **added** to the side when ``O`` is empty (``removed`` when ``N`` is empty),
- **moved** along the side when it both gained and lost,
- **grown** when it only gained, **shrunk** when it only lost.

A change's stretch is the hull of its gained and lost pieces; ``change_m`` is gained minus lost length.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

Interval = tuple[float, float]


@dataclass(frozen=True, slots=True)
class DepartmentChange:
    """One department's change on one side (metres along the side from its ``face_start``)."""

    kind: str
    side_id: int
    department_id: str
    start_m: float
    end_m: float
    gained_m: float
    lost_m: float

    @property
    def change_m(self) -> float:
        """Net change of the department's length on this side."""
        return self.gained_m - self.lost_m


def _union(items: Iterable[Interval]) -> list[Interval]:
    out: list[list[float]] = []
    for a, b in sorted(items):
        if out and a <= out[-1][1] + 1e-9:
            out[-1][1] = max(out[-1][1], b)
        else:
            out.append([a, b])
    return [(a, b) for a, b in out]


def subtract(a: Sequence[Interval], b: Sequence[Interval]) -> list[Interval]:
    """The parts of the union of ``a`` not covered by ``b``."""
    out: list[Interval] = []
    cut = _union(b)
    for lo, hi in _union(a):
        x = lo
        for c0, c1 in cut:
            if c1 <= x or c0 >= hi:
                continue
            if c0 > x:
                out.append((x, c0))
            x = max(x, c1)
        if x < hi:
            out.append((x, hi))
    return out


def restrict(items: Sequence[Interval], window: Interval) -> list[Interval]:
    """``items`` clipped to ``window``."""
    lo, hi = window
    return [(max(a, lo), min(b, hi)) for a, b in items if min(b, hi) > max(a, lo)]


def _length(items: Iterable[Interval]) -> float:
    return sum(b - a for a, b in items)


def department_changes(
    before: Mapping[int, Sequence[tuple[str, float, float]]],
    after: Mapping[int, Sequence[tuple[str, float, float]]],
    min_m: float,
) -> list[DepartmentChange]:
    """Department changes per side between two labellings (rules in the module notes).

    Parameters
    ----------
    before, after
        Per side id, ``(department_id, start_m, end_m)`` stretches. Only sides present in both are compared
        (a side the latest run did not film has no evidence of change).
    min_m
        Gained or lost pieces shorter than this are ignored.
    """
    out: list[DepartmentChange] = []
    for side in sorted(set(before) & set(after)):
        depts = sorted({d for d, _a, _b in before[side]} | {d for d, _a, _b in after[side]})
        for d in depts:
            o = _union((a, b) for dd, a, b in before[side] if dd == d)
            n = _union((a, b) for dd, a, b in after[side] if dd == d)
            gained = [iv for iv in subtract(n, o) if iv[1] - iv[0] >= min_m]
            lost = [iv for iv in subtract(o, n) if iv[1] - iv[0] >= min_m]
            if not gained and not lost:
                continue
            if not o:
                kind = "added"
            elif not n:
                kind = "removed"
            elif gained and lost:
                kind = "moved"
            else:
                kind = "grown" if gained else "shrunk"
            pieces = gained + lost
            out.append(
                DepartmentChange(
                    kind, side, d, min(a for a, _ in pieces), max(b for _, b in pieces), _length(gained), _length(lost)
                )
            )
    return out
