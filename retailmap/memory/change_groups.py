"""How the change map groups and words what changed: one numbered item per swap, exchange or cluster.

:mod:`retailmap.memory.change_map` draws one mark and writes one panel line per item: department changes
that overlap on one side are one stretch (:func:`department_groups`: a swap is "B replaces A"), an exchange of
two products is one pair (:func:`exchange_pairs`), facings to check close together on one side are one group
(:func:`not_seen_groups`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from .change_files import ChangesDocument


def department_groups(doc: ChangesDocument) -> list[dict[str, Any]]:
    """Department changes that overlap on one side, as one item each: ``side_id, start_m, end_m, gained, lost``.

    ``gained`` / ``lost`` are the changes of the group that gained / lost shelf there (a swap of two departments
    is one group with one of each).
    """
    out: list[dict[str, Any]] = []
    by_side: dict[int, list[dict[str, Any]]] = {}
    for d in doc["departments"]:
        by_side.setdefault(d["side_id"], []).append(d)
    for side, items in sorted(by_side.items()):
        items.sort(key=lambda d: (d["start_m"], d["end_m"]))
        groups: list[list[dict[str, Any]]] = []
        for d in items:
            if groups and d["start_m"] < max(g["end_m"] for g in groups[-1]) - 0.05:
                groups[-1].append(d)
            else:
                groups.append([d])
        for g in groups:
            out.append(
                {
                    "side_id": side,
                    "start_m": min(d["start_m"] for d in g),
                    "end_m": max(d["end_m"] for d in g),
                    "gained": [d for d in g if d["gained_m"] > 0],
                    "lost": [d for d in g if d["lost_m"] > 0 and d["gained_m"] <= 0],
                }
            )
    return out


def not_seen_groups(items: Sequence[dict[str, Any]], join_m: float = 0.5) -> list[dict[str, Any]]:
    """``not_seen`` items of one side lying within ``join_m`` of each other, as one mark each.

    Returns ``side_id, start_m, end_m, items`` per group (items by level, then start): a short side with
    several facings to check gets one band and one number on the map, the facings listed under it.
    """
    out: list[dict[str, Any]] = []
    for u in sorted(items, key=lambda u: (u["side_id"], u["start_m"], u["end_m"])):
        g = out[-1] if out else None
        if g is not None and g["side_id"] == u["side_id"] and u["start_m"] <= g["end_m"] + join_m:
            g["end_m"] = max(g["end_m"], u["end_m"])
            g["items"].append(u)
        else:
            out.append({"side_id": u["side_id"], "start_m": u["start_m"], "end_m": u["end_m"], "items": [u]})
    for g in out:
        g["items"].sort(key=lambda u: (u["level"], u["start_m"]))
    return out


def not_seen_text(u: dict[str, Any]) -> str:
    """One facing (or row of facings) to check: level, stretch, product and why."""
    return f"level {u['level']}, {u['start_m']:.2f}-{u['end_m']:.2f} m: " + (
        f"{u['name']} ({u['reason']})" if "reason" in u else f"{u['facings']} facings"
    )


def group_text(g: dict[str, Any]) -> str:
    """A department group's panel line: where, and who replaces whom (or what one department did)."""
    where = f"side {g['side_id']}, {g['start_m']:.1f}-{g['end_m']:.1f} m"
    gained = ", ".join(f"{d['department_name']} ({d['change_m']:+.1f} m)" for d in g["gained"])
    lost = ", ".join(f"{d['department_name']} ({d['change_m']:+.1f} m)" for d in g["lost"])
    if gained and lost:
        return f"{where}: {gained} replaces {lost}"
    d = (g["gained"] or g["lost"])[0]
    return f"{where}: {d['department_name']} {d['kind']} ({d['change_m']:+.1f} m)"


def place_text(p: dict[str, Any]) -> str:
    """Side, level and start of a product's place."""
    return f"side {p['side_id']} level {p['level']} at {p['start_m']:.2f} m"


def exchange_pairs(moves: Sequence[dict[str, Any]]) -> list[tuple[dict[str, Any], dict[str, Any] | None]]:
    """Moves with their exchange partner (the product it replaced, moved to where it was), each pair once."""
    out: list[tuple[dict[str, Any], dict[str, Any] | None]] = []
    done: set[int] = set()
    for i, m in enumerate(moves):
        if i in done:
            continue
        j = next(
            (
                j
                for j, n in enumerate(moves)
                if j > i and j not in done
                and n["product_id"] == m["replaced_product_id"] and n["replaced_product_id"] == m["product_id"]
            ),
            None,
        )  # fmt: skip
        done.add(i)
        if j is not None:
            done.add(j)
        out.append((m, None if j is None else moves[j]))
    return out
