"""The same store again after changes: departments swapped or resized, products moved, facings emptied.

:func:`revisit_store` takes a generated store and applies seeded changes, returning the changed store and
their truth (the ``changes`` section of the revisit's ``truth.json``)::

    "changes": {
      "version": 1, "seed": S, "base_seed": seed of the store before,
      "operations": [{"op": "swap" | "resize", ...}],
      "departments": [{"kind", "side_id", "department_id", "start_m", "end_m", "gained_m", "lost_m"}],
      "products_moved": [{"product_id", "side_id", "level", "start_m", "end_m", "position", "from": {...}}],
      "emptied": [{"product_id", "side_id", "level", "start_m", "end_m", "position"}]
    }

Notes
-----
- **swap**: two department spans of the same number of sections and different departments exchange
  departments; **resize**: the boundary between two neighbouring spans of one side moves by whole sections
  (the shrinking span keeps at least one). Changed sections are restocked from their new department
  (:func:`retailmap.sim.stocking.stock_faces` on just those sections).
- **products moved**: two facings of different products with the same width (to 5 mm), outside changed
  sections, exchange products; each is a move of its product to the other's place.
- **emptied**: facings outside changed sections and moves are taken off the shelf (out of stock).
- ``departments`` lists the changes per side and department as :func:`retailmap.memory.diff.department_changes`
  describes them, so a change report can be scored against it. The movable box is placed again (it moves
  between nights).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..config import check
from ..errors import ConfigError
from ..memory.diff import department_changes
from .records import Face, Placement, Store
from .stocking import _gaps, spans_of, stock_faces
from .store import place_obstacle

VERSION = 1


@dataclass(frozen=True, slots=True)
class RevisitParams:
    """How many changes a revisit applies (TOML table ``[revisit]``).

    Attributes
    ----------
    department_swaps
        Pairs of equal-length department spans that exchange departments.
    department_resizes
        Department boundaries moved along their side.
    resize_sections
        Sections a boundary moves.
    product_swaps
        Pairs of facings that exchange products (two products moved each).
    facings_emptied
        Facings taken off the shelf.
    move_obstacle
        Place the movable box again.
    """

    department_swaps: int = 1
    department_resizes: int = 1
    resize_sections: int = 1
    product_swaps: int = 2
    facings_emptied: int = 4
    move_obstacle: bool = True

    def __post_init__(self) -> None:
        for name in ("department_swaps", "department_resizes", "product_swaps", "facings_emptied"):
            check(getattr(self, name) >= 0, f"{name} must be >= 0")
        check(self.resize_sections >= 1, "resize_sections must be >= 1")


def _section_depts(store: Store) -> dict[tuple[int, int], str]:
    out = {}
    for f in store.faces:
        for k, (s0, s1) in enumerate(f.sections):
            c = (s0 + s1) / 2
            out[(f.id, k)] = next(d.department_id for d in f.departments if d.start_m <= c <= d.end_m)
    return out


def _spans(store: Store) -> list[tuple[int, list[int], str]]:
    """Every span as ``(face id, section indices, department)``."""
    out = []
    for f in store.faces:
        for d in f.departments:
            ks = [k for k, (s0, s1) in enumerate(f.sections) if d.start_m - 1e-9 <= s0 and s1 <= d.end_m + 1e-9]
            out.append((f.id, ks, d.department_id))
    return out


def _swap(depts: dict[tuple[int, int], str], store: Store, touched: set[tuple[int, int]], rng: np.random.Generator,
          ops: list[dict[str, Any]]) -> None:  # fmt: skip
    spans = [s for s in _spans(store) if not any((s[0], k) in touched for k in s[1])]
    pairs = [
        (i, j)
        for i in range(len(spans))
        for j in range(i + 1, len(spans))
        if len(spans[i][1]) == len(spans[j][1]) and spans[i][2] != spans[j][2]
    ]
    if not pairs:
        raise ConfigError("no two department spans of equal length are left to swap")
    i, j = pairs[int(rng.integers(len(pairs)))]
    (fa, ka, da), (fb, kb, db) = spans[i], spans[j]
    for k in ka:
        depts[(fa, k)] = db
    for k in kb:
        depts[(fb, k)] = da
    touched.update((fa, k) for k in ka)
    touched.update((fb, k) for k in kb)
    ops.append({"op": "swap", "a": {"side_id": fa, "department_id": da}, "b": {"side_id": fb, "department_id": db},
                "sections": len(ka)})  # fmt: skip


def _resize(depts: dict[tuple[int, int], str], store: Store, touched: set[tuple[int, int]], n: int,
            rng: np.random.Generator, ops: list[dict[str, Any]]) -> None:  # fmt: skip
    options = []
    for f in store.faces:
        ks = list(range(len(f.sections)))
        for k in ks[1:]:
            left, right = depts[(f.id, k - 1)], depts[(f.id, k)]
            if left == right:
                continue
            run_l = [j for j in range(k) if all(depts[(f.id, i)] == left for i in range(j, k))]
            run_r = [j for j in range(k, len(ks)) if all(depts[(f.id, i)] == right for i in range(k, j + 1))]
            for grow_left in (True, False):
                moved = list(range(k, k + n)) if grow_left else list(range(k - n, k))
                shrinking = len(run_r) if grow_left else len(run_l)
                if shrinking > n and not any((f.id, m) in touched for m in moved):
                    options.append((f.id, moved, left if grow_left else right))
    if not options:
        raise ConfigError("no department boundary is left to move")
    fid, moved, dept = options[int(rng.integers(len(options)))]
    old = depts[(fid, moved[0])]
    for m in moved:
        depts[(fid, m)] = dept
    touched.update((fid, m) for m in moved)
    ops.append({"op": "resize", "side_id": fid, "grown": dept, "shrunk": old, "sections": n})


def _in(q: Placement, face: Face, ks: set[int]) -> bool:
    c = (q.start_m + q.end_m) / 2
    return any(face.sections[k][0] <= c <= face.sections[k][1] for k in ks)


def _facing(q: Placement) -> dict[str, Any]:
    return {"product_id": q.product_id, "side_id": q.side_id, "level": q.level, "start_m": q.start_m,
            "end_m": q.end_m, "position": list(q.position)}  # fmt: skip


def _exchangeable(a: Placement, b: Placement) -> bool:
    """Different products of one width (to 5 mm) on different shelf levels or sides."""
    same_width = abs((a.end_m - a.start_m) - (b.end_m - b.start_m)) < 0.005
    return a.product_id != b.product_id and same_width and (a.side_id, a.level) != (b.side_id, b.level)


def revisit_store(store: Store, params: RevisitParams | None = None, rng: int = 0) -> tuple[Store, dict[str, Any]]:
    """Apply seeded changes to ``store`` (see the module notes).

    Returns
    -------
    Store, dict
        The changed store and the ``changes`` document.

    Raises
    ------
    ConfigError
        If the store has too few spans, boundaries or facings for the changes asked for.
    """
    p = params or RevisitParams()
    gen = np.random.default_rng(rng)
    dept_rng, stock_rng, move_rng, empty_rng, box_rng = gen.spawn(5)
    depts = _section_depts(store)
    touched: set[tuple[int, int]] = set()
    ops: list[dict[str, Any]] = []
    for _ in range(p.department_swaps):
        _swap(depts, store, touched, dept_rng, ops)
    for _ in range(p.department_resizes):
        _resize(depts, store, touched, p.resize_sections, dept_rng, ops)
    faces = tuple(
        dataclasses.replace(f, departments=spans_of(f.sections, [depts[(f.id, k)] for k in range(len(f.sections))]))
        for f in store.faces
    )
    changed = {f.id: {k for (fid, k) in touched if fid == f.id} for f in faces}
    kept = [q for q in store.placements if not _in(q, faces[q.side_id], changed[q.side_id])]
    partial = tuple(
        dataclasses.replace(f, sections=f.sections[sorted(changed[f.id])],
                            departments=spans_of(f.sections[sorted(changed[f.id])],
                                                 [depts[(f.id, k)] for k in sorted(changed[f.id])]))
        for f in faces
    )  # fmt: skip
    restocked, _ = stock_faces(partial, store.catalog.catalog.products, store.params, stock_rng)
    placements = kept + list(restocked)
    # products moved: facings of equal width exchange products
    fixed = {i for i, q in enumerate(placements) if _in(q, faces[q.side_id], changed[q.side_id])}
    moved: list[dict[str, Any]] = []
    for _ in range(p.product_swaps):
        free = [i for i in range(len(placements)) if i not in fixed]
        pairs = [(i, j) for i in free for j in free if i < j and _exchangeable(placements[i], placements[j])]
        if not pairs:
            raise ConfigError("no two facings of equal width are left to exchange")
        i, j = pairs[int(move_rng.integers(len(pairs)))]
        a, b = placements[i], placements[j]
        ha, hb = a.z_max_m - a.z_min_m, b.z_max_m - b.z_min_m
        placements[i] = dataclasses.replace(a, product_id=b.product_id, z_max_m=round(a.z_min_m + hb, 4))
        placements[j] = dataclasses.replace(b, product_id=a.product_id, z_max_m=round(b.z_min_m + ha, 4))
        moved.append({**_facing(placements[i]), "from": _facing(b)})
        moved.append({**_facing(placements[j]), "from": _facing(a)})
        fixed.update((i, j))
    free = [i for i in range(len(placements)) if i not in fixed]
    if len(free) < p.facings_emptied:
        raise ConfigError(f"only {len(free)} facings are left to empty")
    gone = {int(i) for i in empty_rng.choice(free, size=p.facings_emptied, replace=False)}
    emptied = [_facing(placements[i]) for i in sorted(gone)]
    placements = [q for i, q in enumerate(placements) if i not in gone]
    gaps = []
    for f in faces:
        for span in f.departments:
            secs = [s for s in f.sections if span.start_m - 1e-9 <= s[0] and s[1] <= span.end_m + 1e-9]
            for level in range(len(store.params.shelf_levels)):
                here = [q for q in placements if q.side_id == f.id and q.level == level]
                gaps.extend(_gaps(f.id, level, secs, here, store.params.gap_min_m))
    obstacle = store.obstacle
    if p.move_obstacle and obstacle is not None:
        obstacle = place_obstacle(store.grid, store.params, box_rng)
    new = dataclasses.replace(store, faces=faces, placements=tuple(placements), gaps=tuple(gaps), obstacle=obstacle)
    before = {f.id: [(d.department_id, d.start_m, d.end_m) for d in f.departments] for f in store.faces}
    after = {f.id: [(d.department_id, d.start_m, d.end_m) for d in f.departments] for f in faces}
    half = store.params.section_width_m / 2
    doc = {
        "version": VERSION,
        "seed": rng,
        "base_seed": store.seed,
        "operations": ops,
        "departments": [dataclasses.asdict(c) for c in department_changes(before, after, half)],
        "products_moved": moved,
        "emptied": emptied,
    }
    return new, doc
