"""The store-memory benchmark's table and goal lines, computed from the scored seeds (``bench_memory.py``).

A seed's result is ``{"seed", "metrics" (metrics.json), "tolerance", "sides", "unchanged" (the unchanged
store's change summary, if checked)}``. :func:`table` writes one row per seed; :func:`goal_lines` the worst
figures against the issue's goals, for the tuning, held-back and fresh seeds apart, so a missed goal can never
read as met.
"""

from __future__ import annotations

from typing import Any

HINTS = ("possible_moves", "not_seen_facings", "first_seen")  # listed apart, not changes

HEADER = (
    "| seed | dept changes true / reported | dept precision % | dept recall % "
    "| true dept changes on never-seen stretches | dept recall on seen stretches % | gaps true / reported "
    "| gap precision % | gap recall % | true gaps listed not seen: hidden / print seen | facings listed to check "
    "| moves true / confirmed + possible | confirmed moves P / R % "
    "| with possible moves P / R % | revisit sides segmented "
    "| position noise / gap tolerance mm | unchanged store: items reported | unchanged store: facings to check |"
)


def changes_reported(summary: dict[str, int]) -> int:
    """Items a change report counts as changes (possible moves, facings not seen and what no earlier run
    confirmed, first seen, are listed apart)."""
    return sum(v for k, v in summary.items() if k not in HINTS)


def mm(v: float | None) -> str:
    """Metres as millimetres with one decimal ("-" for None)."""
    return "-" if v is None else f"{1000 * v:.1f}"


def _fmt(v: float | None) -> str:
    return "-" if v is None else f"{v:.1f}"


def table(rows: list[dict[str, Any]], tuned_on: list[int], fresh: list[int]) -> list[str]:
    """The markdown table, one row per seed (marked tuning / fresh)."""
    lines = [HEADER, "|" + "---|" * HEADER.count(" | ") + "---|"]
    for r in rows:
        m = r["metrics"]
        same = r.get("unchanged")
        same_txt = "-"
        if same is not None:
            n = changes_reported(same)
            same_txt = str(n) + (
                "" if not n else f" ({', '.join(f'{k} {v}' for k, v in same.items() if v and k not in HINTS)})"
            )
            if same.get("possible_moves"):
                same_txt += f" + {same['possible_moves']} possible move(s)"
        same_check = "-" if same is None else str(same.get("not_seen_facings", 0))
        mark = " (tuning)" if r["seed"] in tuned_on else " (fresh)" if r["seed"] in fresh else ""
        lines.append(
            f"| {r['seed']}{mark} | {m['department_changes_true']} / {m['department_changes_reported']} "
            f"| {_fmt(m['department_change_precision_pct'])} | {_fmt(m['department_change_recall_pct'])} "
            f"| {m['department_changes_true_never_seen']} | {_fmt(m['department_change_recall_seen_pct'])} "
            f"| {m['gaps_true']} / {m['gaps_reported']} | {_fmt(m['gap_precision_pct'])} | {_fmt(m['gap_recall_pct'])} "
            f"| {m['true_gaps_listed_hidden']} / {m['true_gaps_listed_stocked']} | {m['not_seen_facings_reported']} "
            f"| {m['products_moved_true']} / {m['products_moved_reported']} + {m['possible_moves_reported']} "
            f"| {_fmt(m['product_move_precision_pct'])} / {_fmt(m['product_move_recall_pct'])} "
            f"| {_fmt(m['any_move_precision_pct'])} / {_fmt(m['any_move_recall_pct'])} | {r['sides']} "
            f"| {mm(r['tolerance']['position_noise_m'])} / {mm(r['tolerance']['tolerance_m'])} | {same_txt} "
            f"| {same_check} |"
        )
    return lines


def worst(key: str, only: list[dict[str, Any]]) -> float:
    """The lowest value of metric ``key`` over ``only`` (NaN if none has it)."""
    vals = [r["metrics"][key] for r in only if r["metrics"][key] is not None]
    return min(vals) if vals else float("nan")


def worst_pair(prefix: str, only: list[dict[str, Any]]) -> float:
    """The worse of precision and recall (department recall over the changes an earlier run could see)."""
    recall = "department_change_recall_seen_pct" if prefix == "department_change" else f"{prefix}_recall_pct"
    return min(worst(f"{prefix}_precision_pct", only), worst(recall, only))


def _goal(v: float, target: float) -> str:
    return f"{v:.1f} % (goal {target:g} %: {'met' if v >= target else 'NOT met'})"


def _seeds(only: list[dict[str, Any]]) -> str:
    return ", ".join(str(r["seed"]) for r in only) or "none"


def goal_lines(rows: list[dict[str, Any]], tuned_on: list[int], fresh: list[int]) -> list[str]:
    """Findings: which seeds are which, and the worst of them against the goals (issue 11)."""
    held = [r for r in rows if r["seed"] not in tuned_on and r["seed"] not in fresh]
    tuned = [r for r in rows if r["seed"] in tuned_on]
    new = [r for r in rows if r["seed"] in fresh]
    out = [
        f"- Tuned on seeds {_seeds(tuned)}; held back: {_seeds(held)} (not used to set the rules); fresh, never "
        f"looked at before this scoring: {_seeds(new)}.",
    ]
    if held:
        out.append(
            f"- Held-back seeds, worst of precision and recall: department changes (>= one 0.9 m section) "
            f"{_goal(worst_pair('department_change', held), 95)}, gaps (>= one facing) "
            f"{_goal(worst_pair('gap', held), 90)}."
        )
    if new:
        same = [changes_reported(r["unchanged"]) for r in new if "unchanged" in r]
        out += [
            f"- Fresh seeds, worst of precision and recall: department changes "
            f"{_goal(worst_pair('department_change', new), 95)}, gaps {_goal(worst_pair('gap', new), 90)}; "
            f"unchanged stores {sum(same)} items reported, worst seed {max(same, default=0)} "
            f"(goal 0: {'met' if same and sum(same) == 0 else 'NOT met'}).",
            f"- Held back and fresh together ({len(held) + len(new)} seeds), worst: department changes "
            f"{_goal(worst_pair('department_change', held + new), 95)}, gaps "
            f"{_goal(worst_pair('gap', held + new), 90)}.",
        ]
    out.append(
        f"- All {len(rows)} seeds, worst: department changes {worst_pair('department_change', rows):.1f} %, "
        f"gaps {worst_pair('gap', rows):.1f} %."
    )
    return out
