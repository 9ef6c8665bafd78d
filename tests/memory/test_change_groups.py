"""Change map items: overlapping department changes are one stretch (a swap: "B replaces A"), an exchange of
two products one pair, facings to check close together on one side one group."""

from __future__ import annotations

from typing import Any

from retailmap.memory.change_groups import department_groups, exchange_pairs, group_text, not_seen_groups

from .test_change_map import _unseen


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
    assert group_text(groups[0]) == "side 2, 0.9-1.8 m: B (+0.9 m) replaces A (-0.9 m)"
    moves = [{"product_id": "x", "replaced_product_id": "y"}, {"product_id": "z", "replaced_product_id": "w"},
             {"product_id": "y", "replaced_product_id": "x"}]  # fmt: skip
    assert [(m["product_id"], None if o is None else o["product_id"]) for m, o in exchange_pairs(moves)] == [
        ("x", "y"), ("z", None)
    ]  # fmt: skip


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
