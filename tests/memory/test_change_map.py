"""``change_map.png``: one numbered mark per grouped item (the grouping itself: ``test_change_groups.py``), so
the map stays legible."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from retailmap.maps import load_map
from retailmap.memory import change_map
from retailmap.memory.change_map import render_change_map
from retailmap.memory.run_docs import read_run

from .synth import write_synthetic_run


def _unseen(side: int, level: int, a: float, b: float, reason: str | None = "stocked") -> dict[str, Any]:
    u: dict[str, Any] = {"side_id": side, "level": level, "start_m": a, "end_m": b}
    if reason is None:
        return {**u, "facings": 4}
    return {**u, "name": f"p{side}{level}{a}", "reason": reason, "expected_product_id": "p"}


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
