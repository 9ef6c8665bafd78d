"""Stocking the shelves: department spans over the sections, products on every level, gaps, glass doors.

Notes
-----
**Departments.** All sections of the store, taken face by face in driving order, form one sequence. It is cut
into runs of ``department_run_sections`` sections; the first pass gives every department one run (in random
order, runs shortened toward the minimum until they fit), later passes cycle random permutations of the
departments, never repeating a department in two neighbouring runs. A run may continue round a unit's corner.
A section's department holds on every level (all shelves of a vertical column hold the same department).

**Products.** Each department deals its products (its own and those shared into it) from a shuffled deck,
reshuffled when empty, so every product appears before any repeats. On each level of a section products are
set from the section's start: ``facings`` adjacent copies, ``product_spacing_m`` apart; a slot is left empty
with ``out_of_stock_prob``; a product that no longer fits is swapped for the next one in the deck that does.
"""

from __future__ import annotations

import numpy as np

from ..catalog import Product
from ..errors import ConfigError
from .params import StoreParams
from .records import DepartmentSpan, Face, Gap, GlassPane, Placement

#: Rounding of along-face positions (0.1 mm), so the truth file is exact.
DECIMALS = 4


def department_sequence(n_sections: int, dept_ids: list[str], p: StoreParams, rng: np.random.Generator) -> list[str]:
    """Choose the department of each of ``n_sections`` sections in store order (see the module notes).

    Raises
    ------
    ConfigError
        If there are too few sections for every department to get a run of the minimum length.
    """
    lo, hi = p.department_run_sections
    n_dep = len(dept_ids)
    if n_sections < n_dep * lo:
        raise ConfigError(f"{n_sections} sections cannot hold {n_dep} departments of at least {lo} sections")
    order = [int(i) for i in rng.permutation(n_dep)]
    lengths = [int(v) for v in rng.integers(lo, hi + 1, size=n_dep)]
    while sum(lengths) > n_sections:
        shrinkable = [i for i, v in enumerate(lengths) if v > lo]
        lengths[int(rng.choice(shrinkable))] -= 1
    runs = list(zip(order, lengths, strict=True))
    total = sum(lengths)
    while total < n_sections:
        perm = [int(i) for i in rng.permutation(n_dep)]
        if n_dep > 1 and perm[0] == runs[-1][0]:
            perm[0], perm[1] = perm[1], perm[0]
        for d in perm:
            size = min(int(rng.integers(lo, hi + 1)), n_sections - total)
            if size < lo:  # too short for a run of its own: the previous run grows instead
                runs[-1] = (runs[-1][0], runs[-1][1] + size)
            else:
                runs.append((d, size))
            total += size
            if total == n_sections:
                break
    return [dept_ids[d] for d, size in runs for _ in range(size)]


def spans_of(sections: np.ndarray, depts: list[str]) -> tuple[DepartmentSpan, ...]:
    """Merge neighbouring sections of one department into spans."""
    out: list[DepartmentSpan] = []
    for (s0, s1), d in zip(sections, depts, strict=True):
        if out and out[-1].department_id == d and abs(out[-1].end_m - s0) < 1e-9:
            out[-1] = DepartmentSpan(d, out[-1].start_m, round(float(s1), DECIMALS))
        else:
            out.append(DepartmentSpan(d, round(float(s0), DECIMALS), round(float(s1), DECIMALS)))
    return tuple(out)


class _Deck:
    """A department's products dealt in shuffled rounds."""

    def __init__(self, products: list[Product], rng: np.random.Generator) -> None:
        self.products, self.rng = products, rng
        self.cards: list[Product] = []

    def draw(self, room: float) -> Product | None:
        if not self.cards:
            self.cards = [self.products[int(i)] for i in self.rng.permutation(len(self.products))]
        for k, prod in enumerate(self.cards):
            if prod.width_m <= room:
                return self.cards.pop(k)
        return None


def stock_faces(
    faces: tuple[Face, ...], products: tuple[Product, ...], p: StoreParams, rng: np.random.Generator
) -> tuple[tuple[Placement, ...], tuple[Gap, ...]]:
    """Products on every level of every section, and the empty stretches left (see the module notes)."""
    decks: dict[str, _Deck] = {}
    for dept in {d.department_id for f in faces for d in f.departments}:
        members = [q for q in products if dept in q.departments]
        if not members:
            raise ConfigError(f"department {dept} has no products to stock")
        decks[dept] = _Deck(members, rng)
    lo_s, hi_s = p.product_spacing_m
    placements: list[Placement] = []
    gaps: list[Gap] = []
    for face in faces:
        for span in face.departments:
            in_span = [s for s in face.sections if span.start_m - 1e-9 <= s[0] and s[1] <= span.end_m + 1e-9]
            for level, (z0, _z1) in enumerate(p.shelf_levels):
                here: list[Placement] = []
                for s0, s1 in in_span:
                    x = float(s0) + float(rng.uniform(lo_s, hi_s))
                    while True:
                        prod = decks[span.department_id].draw(float(s1) - x)
                        if prod is None:
                            break
                        for _ in range(int(rng.integers(p.facings[0], p.facings[1] + 1))):
                            if x + prod.width_m > s1:
                                break
                            if rng.random() >= p.out_of_stock_prob:
                                a, b = round(x, DECIMALS), round(x + prod.width_m, DECIMALS)
                                c = face.point((a + b) / 2)
                                here.append(Placement(prod.id, face.id, a, b, level, z0,
                                                            round(z0 + prod.height_m, DECIMALS),
                                                            (float(c[0]), float(c[1]))))  # fmt: skip
                            x += prod.width_m + float(rng.uniform(lo_s, hi_s))
                placements.extend(here)
                gaps.extend(_gaps(face.id, level, in_span, here, p.gap_min_m))
    return tuple(placements), tuple(gaps)


def _gaps(side_id: int, level: int, sections: list[np.ndarray], placed: list[Placement], min_m: float) -> list[Gap]:
    """Empty stretches over consecutive ``sections`` of one level, given its ``placed`` products, ``>= min_m``."""
    if not sections:
        return []
    lo, hi = float(sections[0][0]), float(sections[-1][1])
    items = sorted((q.start_m, q.end_m) for q in placed)
    out, x = [], lo
    for a, b in [*items, (hi, hi)]:
        if a - x >= min_m:
            out.append(Gap(side_id, level, round(x, DECIMALS), round(a, DECIMALS)))
        x = max(x, b)
    return out


def place_glass(faces: tuple[Face, ...], p: StoreParams, rng: np.random.Generator) -> tuple[GlassPane, ...]:
    """``glass_sections`` glass doors, each over ``glass_span_sections`` whole sections of a random face.

    Raises
    ------
    ConfigError
        If no face has enough free sections left for another door.
    """
    span = p.glass_span_sections
    z_min = p.shelf_levels[0][0] - p.shelf_edge_m
    z_max = p.shelf_levels[-1][1]
    taken: set[tuple[int, int]] = set()
    out: list[GlassPane] = []
    for _ in range(p.glass_sections):
        options = [
            (f.id, k)
            for f in faces
            for k in range(len(f.sections) - span + 1)
            if not any((f.id, k + j) in taken for j in range(span))
        ]
        if not options:
            raise ConfigError(f"no face has {span} free sections for another glass door")
        fid, k = options[int(rng.integers(len(options)))]
        sec = faces[fid].sections
        taken.update((fid, k + j) for j in range(span))
        out.append(GlassPane(fid, round(float(sec[k][0]), DECIMALS), round(float(sec[k + span - 1][1]), DECIMALS),
                             z_min, z_max))  # fmt: skip
    return tuple(sorted(out, key=lambda g: (g.side_id, g.start_m)))
