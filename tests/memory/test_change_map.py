"""``change_map.png``: changes grouped into one numbered mark each (a swap, an exchange, the facings to check on
a short side), so the map stays legible."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from retailmap.maps import load_map
from retailmap.memory import change_map
from retailmap.memory.change_map import _group_text, _pairs, department_groups, not_seen_groups, render_change_map
from retailmap.memory.run_docs import read_run

from .synth import write_synthetic_run


def test_change_map_groups_a_swap_into_one_stretch() -> None:
    """Two departments exchanging one stretch are one numbered item ("B replaces A"); a separate removal elsewhere
    on the side is its own item; exchanged products are one pair."""

    def dep(name: str, kind: str, a: float, b: float, gained: float, lost: float) -> dict[str, Any]:
        return {"kind": kind, "side_id": 2, "department_id": name, "department_name": name, "start_m": a,
                "end_m": b, "gained_m": gained, "lost_m": lost, "change_m": gained - lost}  # fmt: skip

    doc: Any = {"departments": [dep("A", "shrunk", 0.9, 1.8, 0, 0.9), dep("B", "grown", 0.9, 1.8, 0.9, 0),
                                dep("C", "removed", 2.7, 3.6, 0, 0.9)]}  # fmt: skip
    groups = department_groups(doc)
    assert [(g["start_m"], [d["department_id"] for d in g["gained"]], [d["department_id"] for d in g["lost"]])
            for g in groups] == [(0.9, ["B"], ["A"]), (2.7, [], ["C"])]  # fmt: skip
    assert _group_text(groups[0]) == "side 2, 0.9-1.8 m: B (+0.9 m) replaces A (-0.9 m)"
    moves = [{"product_id": "x", "replaced_product_id": "y"}, {"product_id": "z", "replaced_product_id": "w"},
             {"product_id": "y", "replaced_product_id": "x"}]  # fmt: skip
    assert [(m["product_id"], None if o is None else o["product_id"]) for m, o in _pairs(moves)] == [
        ("x", "y"), ("z", None)
    ]  # fmt: skip


def _unseen(side: int, level: int, a: float, b: float, reason: str | None = "stocked") -> dict[str, Any]:
    u: dict[str, Any] = {"side_id": side, "level": level, "start_m": a, "end_m": b}
    if reason is None:
        return {**u, "facings": 4}
    return {**u, "name": f"p{side}{level}{a}", "reason": reason, "expected_product_id": "p"}


def test_not_seen_items_close_on_one_side_are_one_mark() -> None:
    """Facings to check within half a metre of each other on one side are one group (listed by level, then
    place); farther along the side, or on another side, they are their own."""
    items = [_unseen(3, 1, 0.35, 0.43), _unseen(3, 0, 0.32, 0.37), _unseen(3, 0, 0.58, 0.66, "hidden"),
             _unseen(3, 1, 1.9, 2.3, None), _unseen(4, 0, 0.4, 0.5)]  # fmt: skip
    groups = not_seen_groups(items)
    assert [(g["side_id"], g["start_m"], g["end_m"], len(g["items"])) for g in groups] == [
        (3, 0.32, 0.66, 3), (3, 1.9, 2.3, 1), (4, 0.4, 0.5, 1)
    ]  # fmt: skip
    assert [(u["level"], u["start_m"]) for u in groups[0]["items"]] == [(0, 0.32), (0, 0.58), (1, 0.35)]


def test_map_gives_a_short_side_with_six_to_check_one_badge(
    store0: dict[str, Any], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Six facings to check on the shortest side (the seed-25 revisit's case) put one number on the map, not six
    crowded ones, and the panel lists all six under it; a gap beside them keeps its own number."""
    run = write_synthetic_run(store0["truth"], tmp_path / "r", map_path=store0["map"], catalog_path=store0["catalog"])
    sides = read_run(run).sides
    short = min(sides, key=lambda s: s.length_m)
    items = [_unseen(short.side_id, k % 2, 0.05 + 0.1 * k, 0.12 + 0.1 * k) for k in range(6)]
    gap = {"side_id": short.side_id, "level": 0, "start_m": 0.3, "end_m": 0.4, "expected_product_id": "g",
           "name": "G", "position": list(short.point(0.35))}  # fmt: skip
    doc: Any = {"store": "s", "run": {"seq": 2}, "summary": {"gaps": 1, "products_moved": 0}, "departments": [],
                "gaps": [gap], "products_moved": [], "possible_moves": [], "new_products": [], "not_filmed": [],
                "not_seen": items}  # fmt: skip
    seen: dict[str, list[Any]] = {}
    real_labels, real_panel = change_map.place_labels, change_map._panel

    def labels(img: Any, items: Any, **kw: Any) -> Any:
        seen["labels"] = [lb.text for lb in items]
        return real_labels(img, items, **kw)

    def panel(img: Any, lines: Any, scale: float) -> Any:
        seen["panel"] = [t for t, _, _ in lines]
        return real_panel(img, lines, scale)

    monkeypatch.setattr(change_map, "place_labels", labels)
    monkeypatch.setattr(change_map, "_panel", panel)
    img = render_change_map(load_map(store0["map"]), sides, doc, {})
    assert isinstance(img, np.ndarray) and img.shape[1] > img.shape[0]
    assert seen["labels"] == ["1", "2"]  # the gap, then one mark for the six
    numbered = [t for t in seen["panel"] if t.startswith("2 ")]
    assert len(numbered) == 1 and numbered[0].endswith(": 6 to check")
    assert sum(1 for t in seen["panel"] if t.startswith(" ") and t.endswith("(stocked)")) == 6
