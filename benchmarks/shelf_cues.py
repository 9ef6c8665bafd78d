"""The cues a laser sees of short free-standing outlines, per kind of object (the cue table of ``bench_shelves.py``).

Measured on the tuning SLAM-style open plans 0-9 (by the truth object under the blob's centre) and the real
bookstore (by the furniture pose within 0.3 m): length, depth, aspect, fill, solidity and the rule that decided.
"""

from __future__ import annotations

from real_map_truth import DATA, furniture_origins
from shapely.geometry import Point, Polygon

from retailmap.maps import load_map
from retailmap.shelves import extract_shelves
from retailmap.shelves.classify import Candidate
from retailmap.sim.plans import store_plan


def separation(seen: dict[str, list[tuple[Candidate, str, str]]], a: str, b: str) -> str:
    """How far apart the size ranges of two kinds of object are (negative: they overlap), one phrase."""
    if a not in seen or b not in seen:
        return ""

    def gap(key: str) -> float:
        va = [float(getattr(c, key)) for c, _, _ in seen[a]]
        vb = [float(getattr(c, key)) for c, _, _ in seen[b]]
        return max(min(vb) - max(va), min(va) - max(vb))

    def said(g: float) -> str:
        return f"{g:.2f} m apart" if g > 0 else f"overlapping by {-g:.2f} m"

    return f"{a} against {b}: lengths {said(gap('length_m'))}, depths {said(gap('depth_m'))}"


def cue_rows() -> list[str]:
    """The cues of short outlines per kind of object: tuning SLAM open plans 0-9 and the bookstore's furniture."""
    seen: dict[str, list[tuple[Candidate, str, str]]] = {}
    for seed in range(10):
        plan = store_plan("open", seed, outline=True)
        ex = extract_shelves(plan.grid)
        for blob, c in zip(ex.layer, ex.candidates, strict=True):
            hit = [o for o in plan.objects if o.polygon.buffer(0.2).contains(Point(*c.centre))]
            what = hit[0].name.rstrip("0123456789. ").strip() if hit else "(none)"
            seen.setdefault(f"plans: {what}", []).append((c, blob.kind, blob.reason))
    grid = load_map(DATA / "aws_bookstore/map.yaml")
    ex = extract_shelves(grid)
    furniture = furniture_origins(("Bookshelf", "Desk", "InfoDesk"))
    for blob, c in zip(ex.layer, ex.candidates, strict=True):
        poly = Polygon(blob.polygon)
        near = sorted((poly.distance(Point(x, y)), n.split("_0")[0]) for n, (x, y) in furniture.items())
        what = near[0][1] if near and near[0][0] <= 0.3 else "(no listed model)"
        seen.setdefault(f"aws_bookstore: {what}", []).append((c, blob.kind, blob.reason))
    rows = []
    for what, items in sorted(seen.items()):
        if all(c.length_m >= 6.0 for c, _, _ in items):
            continue  # gondolas: long, never judged by these cues

        def span(values: list[float], fmt: str = ".2f") -> str:
            lo, hi = min(values), max(values)
            return f"{lo:{fmt}}" if f"{lo:{fmt}}" == f"{hi:{fmt}}" else f"{lo:{fmt}}-{hi:{fmt}}"

        cs = [c for c, _, _ in items]
        verdicts: dict[str, int] = {}
        for _, kind, reason in items:
            rule = reason.split(":")[0] if kind == "fixture" else kind
            if kind != "fixture" and "in a row" in reason:
                rule += " (row)"
            elif kind != "fixture" and "one-sided" in reason:
                rule += " (one-sided unit)"
            verdicts[rule] = verdicts.get(rule, 0) + 1
        rows.append(
            f"| {what} | {len(items)} | {span([c.length_m for c in cs])} | {span([c.depth_m for c in cs])} "
            f"| {span([c.length_m / c.depth_m for c in cs], '.1f')} | {span([c.fill for c in cs])} "
            f"| {span([c.solidity for c in cs])} | {', '.join(f'{k} {n}' for k, n in sorted(verdicts.items()))} |"
        )
    pairs = [
        separation(seen, "aws_bookstore: BookshelfC", "plans: pallet"),
        separation(seen, "aws_bookstore: BookshelfA", "plans: desk"),
    ]
    rows += [
        "",
        "Shape alone (the closest pairs): " + "; ".join(p for p in pairs if p) + " (a cell is 0.05 m).",
    ]
    return rows
