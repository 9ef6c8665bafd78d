"""The store-memory benchmark's goal lines come from the scored seeds: one fresh seed at 75 % gap recall or one
item on an unchanged store reads NOT met, and the table has a row per seed under its header."""

from typing import Any

import pytest


@pytest.fixture(scope="module")
def memory_table(import_benchmark) -> Any:
    return import_benchmark("memory_table")


def _seed(seed: int, gap_recall: float = 100.0, same_gaps: int = 0) -> dict[str, Any]:
    m: dict[str, Any] = {
        "department_changes_true": 6, "department_changes_reported": 6, "department_change_precision_pct": 100.0,
        "department_change_recall_pct": 100.0, "department_changes_true_never_seen": 0,
        "department_change_recall_seen_pct": 100.0, "gaps_true": 4, "gaps_reported": round(4 * gap_recall / 100),
        "gap_precision_pct": 100.0, "gap_recall_pct": gap_recall, "true_gaps_listed_hidden": 0,
        "true_gaps_listed_stocked": 0, "not_seen_facings_reported": 1, "products_moved_true": 4,
        "products_moved_reported": 2, "possible_moves_reported": 0, "product_move_precision_pct": 100.0,
        "product_move_recall_pct": 50.0, "any_move_precision_pct": 100.0, "any_move_recall_pct": 50.0,
    }  # fmt: skip
    same = {"department_changes": 0, "products_moved": 0, "gaps": same_gaps, "new_products": 0,
            "possible_moves": 0, "not_seen_facings": 2, "first_seen": 1}  # fmt: skip
    return {"seed": seed, "metrics": m, "tolerance": {"position_noise_m": 0.004, "tolerance_m": 0.012},
            "sides": "9/9", "unchanged": same}  # fmt: skip


def test_one_fresh_miss_is_not_met(memory_table: Any) -> None:
    """Seed 56 at 75 % gap recall and seed 49's false gap fail the fresh goals; the departments still meet theirs."""
    rows = [_seed(21), _seed(47), _seed(56, gap_recall=75.0), _seed(49, same_gaps=1)]
    text = "\n".join(memory_table.goal_lines(rows, [21], [47, 49, 56]))
    assert "gaps 75.0 % (goal 90 %: NOT met)" in text
    assert "unchanged stores 1 items reported, worst seed 1 (goal 0: NOT met)" in text
    assert "department changes 100.0 % (goal 95 %: met)" in text
    assert "Held-back seeds" not in text and "fresh, never looked at before this scoring: 47, 56, 49." in text


def test_all_goals_met_and_one_row_per_seed(memory_table: Any) -> None:
    """Every goal met reads met; the table has its header, separator and one row per seed, all as wide."""
    rows = [_seed(21), _seed(47), _seed(48)]
    text = "\n".join(memory_table.goal_lines(rows, [21], [47, 48]))
    assert "NOT met" not in text and "gaps 100.0 % (goal 90 %: met)" in text
    lines = memory_table.table(rows, [21], [47, 48])
    assert len(lines) == 2 + len(rows)
    assert lines[2].startswith("| 21 (tuning) |") and lines[3].startswith("| 47 (fresh) |")
    assert all(line.count("|") == lines[0].count("|") == lines[1].count("|") for line in lines)
    assert lines[3].split(" | ")[-2:] == ["0", "2 |"]  # unchanged store: no item, 2 facings to check
