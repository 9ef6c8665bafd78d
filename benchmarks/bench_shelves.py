"""Shelf extraction on the real maps and on seeded store plans with known answers; overlay images.

Run from the repository root: ``python benchmarks/bench_shelves.py``. Prints markdown tables and writes the
sections ``## Shelf extraction on real maps`` and ``## Shelves on store plans with known answers`` of
``benchmarks/RESULTS.md``, and ``benchmarks/images/shelves_*.png`` / ``route_plan_*.png``.

The plan families (:mod:`retailmap.sim.plans`): ``walled`` (walls, wall shelving drawn as a thickened wall,
joined gondolas) and ``open`` (no walls, narrow aisles, fixtures that are not shelving). Seeds 0-3 at 0.05 m,
drawn and SLAM-style, were looked at while the rules were written ("tuned"), and seeds 0-9 of the SLAM-style
open family at 0.05 m, 0.1 m and turned 4 degrees while the SLAM outline rules were (the cue table is measured
on them); seeds 10-19, and the same families turned by 4 degrees, at 0.1 m or drawn as a SLAM map shows them
(every solid an occupied outline around unknown), were not ("held out").
Goal: >= 90 % of shelving units found at IoU >= 0.5, < 5 % of filmed length on non-shelving, worst case per
group.
"""

from __future__ import annotations

import os
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

from shapely.geometry import Point, Polygon

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from _results import machine, write_section  # noqa: E402
from real_map_truth import (  # noqa: E402
    DATA,
    bookshelves,
    bookstore_findings,
    bookstore_truth,
    change_findings,
    kind_changes,
)
from shelf_cues import cue_rows  # noqa: E402

from retailmap.maps import load_map  # noqa: E402
from retailmap.render import render_shelves, save_image  # noqa: E402
from retailmap.render.route import render_route  # noqa: E402
from retailmap.routing.plan import plan_route  # noqa: E402
from retailmap.routing.solvers.base import SolverParams  # noqa: E402
from retailmap.shelves import ShelfParams, extract_shelves, shelf_sides  # noqa: E402
from retailmap.sim.plan_score import score_plan  # noqa: E402
from retailmap.sim.plans import store_plan  # noqa: E402

SECTION = "Shelf extraction on real maps"
PLAN_SECTION = "Shelves on store plans with known answers"
REPEATS = 5
#: The rule before the SLAM outline cues: every short free-standing SLAM outline a shelf, no round rule.
OLD_RULE = ShelfParams(small_outlines_are_shelves=True, round_max_fill=0.0)
#: (group, family, seeds, resolution m, rotation deg, SLAM-style outlines, ShelfParams)
PLAN_GROUPS = [
    ("tuned", "walled", range(0, 4), 0.05, 0.0, False, ShelfParams()),
    ("tuned", "open", range(0, 4), 0.05, 0.0, False, ShelfParams()),
    ("tuned, SLAM-style (faces only)", "walled", range(0, 4), 0.05, 0.0, True, ShelfParams()),
    ("tuned, SLAM-style (faces only)", "open", range(0, 10), 0.05, 0.0, True, ShelfParams()),
    ("tuned, SLAM-style, turned 4 deg", "open", range(0, 10), 0.05, 4.0, True, ShelfParams()),
    ("tuned, SLAM-style, 0.1 m cells", "open", range(0, 10), 0.1, 0.0, True, ShelfParams()),
    ("held out", "walled", range(10, 20), 0.05, 0.0, False, ShelfParams()),
    ("held out", "open", range(10, 20), 0.05, 0.0, False, ShelfParams()),
    ("held out, turned 4 deg", "walled", range(10, 15), 0.05, 4.0, False, ShelfParams()),
    ("held out, turned 4 deg", "open", range(10, 15), 0.05, 4.0, False, ShelfParams()),
    ("held out, 0.1 m cells", "walled", range(10, 15), 0.1, 0.0, False, ShelfParams()),
    ("held out, 0.1 m cells", "open", range(10, 15), 0.1, 0.0, False, ShelfParams()),
    ("held out, SLAM-style (faces only)", "walled", range(10, 15), 0.05, 0.0, True, ShelfParams()),
    ("held out, SLAM-style (faces only)", "open", range(10, 15), 0.05, 0.0, True, ShelfParams()),
    ("held out, SLAM-style, turned 4 deg", "walled", range(10, 15), 0.05, 4.0, True, ShelfParams()),
    ("held out, SLAM-style, turned 4 deg", "open", range(10, 15), 0.05, 4.0, True, ShelfParams()),
    ("held out, SLAM-style, 0.1 m cells", "walled", range(10, 15), 0.1, 0.0, True, ShelfParams()),
    ("held out, SLAM-style, 0.1 m cells", "open", range(10, 15), 0.1, 0.0, True, ShelfParams()),
    (
        "held out, SLAM-style, small_outlines_are_shelves = true (old rule)",
        "open",
        range(10, 15),
        0.05,
        0.0,
        True,
        OLD_RULE,
    ),
]


def _yaml_for(tmp: Path, folder: str, image: str) -> Path:
    """A map_server YAML for an image that ships without one (same origin as the folder's map.yaml)."""
    shutil.copy(DATA / folder / image, tmp / image)
    y = tmp / f"{Path(image).stem}_{Path(image).suffix[1:]}.yaml"
    y.write_text(
        f"image: {image}\nresolution: 0.05\norigin: [-7.0, -10.5, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    return y


def main() -> None:
    tmp = Path(tempfile.mkdtemp())
    maps = [
        ("aws_bookstore", DATA / "aws_bookstore/map.yaml"),
        ("nav2_warehouse", DATA / "nav2_warehouse/warehouse.yaml"),
        ("aws_small_warehouse_005", _yaml_for(tmp, "aws_small_warehouse_005", "map.pgm")),
        ("aws_small_warehouse_005_rotated_png", DATA / "aws_small_warehouse_005/map.yaml"),
        ("aws_small_warehouse_005_rotated_pgm", _yaml_for(tmp, "aws_small_warehouse_005", "map_rotated.pgm")),
    ]
    rows, book_rows, truth_rows, change_rows = [], [], [], []
    truth_found: dict[str, tuple[int, int, int, int, float]] = {}
    for name, path in maps:
        grid = load_map(path)
        times = []
        for _ in range(REPEATS):
            t0 = time.perf_counter()
            ex = extract_shelves(grid)
            res = shelf_sides(ex.shelves, grid)
            times.append(time.perf_counter() - t0)
        n_wall = sum(s.against_wall for s in ex.shelves)
        wall_t = f"{ex.wall_thickness_m:.2f}" if ex.wall_thickness_m > 0 else "-"
        clipped = sum(i.action == "clipped" for i in res.issues)
        lost = sum(i.action != "clipped" for i in res.issues)
        big_drops = sum(d.area_m2 >= 0.1 for d in ex.dropped)
        rows.append(
            f"| {name} | {grid.frame.width} x {grid.frame.height} @ {grid.resolution} m | {len(ex.shelves)} "
            f"| {n_wall} | {len(ex.fixtures)} | {wall_t} | {len(res.sides)} | {clipped} / {lost} "
            f"| {len(ex.dropped)} ({big_drops} >= 0.1 m2) "
            f"| {ex.dash_joins} | {statistics.median(times) * 1000:.0f} |"
        )
        img = render_shelves(
            grid,
            ex.shelves,
            res.sides,
            fixtures=ex.fixtures,
            title=f"{name}: {len(ex.shelves)} shelves, {len(ex.fixtures)} fixtures, {len(res.sides)} sides",
        )
        out = save_image(img, ROOT / "benchmarks/images" / f"shelves_{name}.png")
        print(f"{out.relative_to(ROOT)}: {out.stat().st_size // 1024} KB", file=sys.stderr)
        change_rows += kind_changes(name, ex, extract_shelves(grid, OLD_RULE))
        if name == "aws_bookstore":
            for label, params in (("default", ShelfParams()), ("old rule", OLD_RULE)):
                ff, nf, wf, nw, filmed, wasted, on = bookstore_truth(grid, params)
                truth_rows.append(
                    f"| {label} | {ff} / {nf} | {wf} / {nw} | {100 * (ff + wf) / (nf + nw):.0f} % | {filmed:.1f} "
                    f"| {wasted:.1f} ({100 * wasted / max(filmed, 1e-9):.0f} %) | {', '.join(on) or '-'} |"
                )
                truth_found[label] = (ff, nf, wf, nw, wasted / max(filmed, 1e-9))
            polys = [(s.id, Polygon(s.polygon)) for s in ex.shelves]
            for bname, (x, y) in sorted(bookshelves().items()):
                d, sid = min((p.distance(Point(x, y)), i) for i, p in polys)
                kind = next(s.kind for s in ex.shelves if s.id == sid)
                book_rows.append(
                    f"| {bname} | ({x:.2f}, {y:.2f}) | {sid} ({kind}) | {d:.2f} | {'yes' if d <= 0.3 else 'NO'} |"
                )
    lines = [
        machine()
        + f" Load average {os.getloadavg()[0]:.1f}. Default `ShelfParams`; time = extraction + sides, median of"
        + f" {REPEATS}.",
        "",
        "| map | size | shelves | against wall | fixtures (not filmed) | wall m | sides "
        "| sides clipped / dropped+skipped | blobs dropped | dash joins | ms |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
        *rows,
        "",
        "aws_bookstore ground truth (free-standing bookshelves; distance from the model origin to the nearest shelf "
        "polygon, 0 = inside):",
        "",
        "| model | pose (x, y) | shelf | distance m | within 0.3 m |",
        "|---|---|---|---|---|",
        *book_rows,
        "",
        "aws_bookstore against every furniture pose (16 bookshelves: A and C free-standing, B against the walls; "
        "5 + 2 desks and an info desk; origins only, so: found = a routed shelf within 0.3 m of the origin, "
        "wasted = filming of routed shelves with no bookshelf origin within 0.3 m):",
        "",
        "| `[shelves]` | free-standing found | against the wall found | found | filmed m | wasted m | wasted on |",
        "|---|---|---|---|---|---|---|",
        *truth_rows,
        "",
        *bookstore_findings(truth_found),
        "",
        "Every blob whose kind differs from the old rule (`small_outlines_are_shelves = true`, no round rule), "
        "polygon by polygon (the polygons themselves are the same); 'is' names the object at that place: the "
        "bookstore's furniture poses (within 0.5 m), the other maps' simulation worlds (`WORLD_OBJECTS` in "
        "`real_map_truth.py`, within 0.6 m):",
        "",
        "| map | centre (x, y) | old rule | now | reason | is |",
        "|---|---|---|---|---|---|",
        *(change_rows or ["| (none) | | | | | |"]),
        "",
        change_findings(change_rows),
        "",
        "Images: `benchmarks/images/shelves_<map>.png` (blue: shelf, orange: against wall, grey: fixture, not "
        "filmed; green arrows: sides).",
        "",
    ]
    text = "\n".join(lines)
    print(text)
    write_section(SECTION, text)
    shutil.rmtree(tmp)
    plans()


def _plan_findings(summary: list[tuple[str, str, bool, float, float, list[str]]]) -> list[str]:
    """Findings from the worst-case table (computed, not written by hand)."""
    held = [r for r in summary if r[0].startswith("held out") and "old rule" not in r[0]]
    failed = [r for r in held if not r[2]]
    out = [
        f"Findings: {len(held) - len(failed)} of {len(held)} held-out groups (default `ShelfParams`) meet the goal"
        + (
            "."
            if not failed
            else "; not met: "
            + "; ".join(
                f"{g} {f} (worst plan {100 * fm:.0f} % found, {100 * wm:.1f} % wasted, on {', '.join(on) or '-'})"
                for g, f, _, fm, wm, on in failed
            )
            + "."
        )
    ]
    slam_open = [r for r in held if r[1] == "open" and "SLAM" in r[0]]
    old = [r for r in summary if "old rule" in r[0]]
    if slam_open and old:
        on = sorted({n for r in slam_open for n in r[5]})
        out.append(
            f"SLAM-style open plans held out: worst plan {100 * min(r[3] for r in slam_open):.0f} % found, "
            f"{100 * max(r[4] for r in slam_open):.1f} % wasted (of {len(slam_open)} groups"
            + (f", on {', '.join(on)}" if on else "")
            + f"); with the old rule (every short SLAM outline a shelf) {100 * old[0][4]:.1f} % wasted. Short "
            "free-standing outlines are judged by depth, roundness and their row (cue table below)."
        )
    return out


def _faces_finding(worst: list[tuple[str, str, float, str]]) -> str:
    """One computed line: the worst plan's share of filmable shelving faces filmed, held out and tuned."""
    held = [w for w in worst if w[0].startswith("held out") and "old rule" not in w[0]]
    low = min(held, key=lambda w: w[2]) if held else None
    return (
        f"Faces: on every held-out plan at least {100 * low[2]:.1f} % of the filmable shelving faces are filmed "
        f"(worst {low[3]}, group {low[0]} {low[1]})."
        if low
        else ""
    )


def plans() -> None:
    """Score every plan of every group; worst case per group; overlay and route images of two held-out plans."""
    rows, worst = [], []
    summary: list[tuple[str, str, bool, float, float, list[str]]] = []
    faces_worst: list[tuple[str, str, float, str]] = []
    for group, family, seeds, res, rot, outline, params in PLAN_GROUPS:
        found_min, waste_max, fix_routed, n_fix, times = 1.0, 0.0, 0, 0, []
        faces_min, faces_min_plan, faces, faces_filmed = 1.0, "", 0.0, 0.0
        misses: list[str] = []
        wasted_on: set[str] = set()
        units = found = 0
        filmed = wasted = 0.0
        for seed in seeds:
            plan = store_plan(family, seed, res, rot, outline)
            t0 = time.perf_counter()
            ex = extract_shelves(plan.grid, params)
            sides = shelf_sides(ex.shelves, plan.grid, params).sides
            times.append(time.perf_counter() - t0)
            sc = score_plan(plan, ex.shelves, sides)
            rows.append(
                f"| {group} | {plan.grid.name} @ {res} m | {sc.units} | {sc.found} ({100 * sc.found_fraction:.0f} %) "
                f"| {sc.filmed_m:.0f} | {sc.wasted_m:.1f} ({100 * sc.wasted_fraction:.1f} %) "
                f"| {100 * sc.faces_filmed_fraction:.1f} % | {sc.fixtures_routed} / {sc.fixtures} | {len(ex.fixtures)} "
                f"| {times[-1] * 1000:.0f} |"
            )
            faces, faces_filmed = faces + sc.faces_m, faces_filmed + sc.faces_filmed_m
            if sc.faces_filmed_fraction < faces_min:
                faces_min, faces_min_plan = sc.faces_filmed_fraction, plan.grid.name
            found_min, waste_max = min(found_min, sc.found_fraction), max(waste_max, sc.wasted_fraction)
            units, found, filmed, wasted = (
                units + sc.units,
                found + sc.found,
                filmed + sc.filmed_m,
                wasted + sc.wasted_m,
            )
            fix_routed, n_fix = fix_routed + sc.fixtures_routed, n_fix + sc.fixtures
            misses += [f"{plan.grid.name}: {m}" for m in sc.missed]
            wasted_on |= set(sc.wasted)
        ok = found_min >= 0.9 and waste_max < 0.05
        summary.append((group, family, ok, found_min, waste_max, sorted(wasted_on)))
        faces_worst.append((group, family, faces_min, faces_min_plan))
        worst.append(
            f"| {group} | {family} | {len(seeds)} | {units} | {100 * found / units:.1f} % | {100 * found_min:.0f} % "
            f"| {100 * wasted / max(filmed, 1e-9):.2f} % | {100 * waste_max:.1f} % "
            f"| {100 * faces_filmed / max(faces, 1e-9):.1f} % | {100 * faces_min:.1f} % | {fix_routed} / {n_fix} "
            f"| {max(times) * 1000:.0f} | {'yes' if ok else 'NO'} |"
        )
        if misses or wasted_on:
            worst.append(
                f"| | missed: {'; '.join(misses[:6]) or 'none'}{' ...' if len(misses) > 6 else ''}; "
                f"wasted on: {', '.join(sorted(wasted_on)) or 'nothing'} | | | | | | | | | | | |"
            )
    images = []
    for family, seed in (("walled", 10), ("open", 10)):
        plan = store_plan(family, seed)
        ex = extract_shelves(plan.grid)
        sides = shelf_sides(ex.shelves, plan.grid).sides
        out = save_image(
            render_shelves(plan.grid, ex.shelves, sides, fixtures=ex.fixtures),
            ROOT / "benchmarks/images" / f"shelves_plan_{plan.grid.name}.png",
        )
        result = plan_route(plan.grid, solver="lkh", solver_params=SolverParams(time_limit_s=10.0))
        route_png = save_image(
            render_route(plan.grid, result.extraction.shelves, result.route),
            ROOT / "benchmarks/images" / f"route_plan_{plan.grid.name}.png",
        )
        images += [f"`{out.relative_to(ROOT)}`", f"`{route_png.relative_to(ROOT)}`"]
    plan = store_plan("walled", 10, outline=True)
    ex = extract_shelves(plan.grid)
    out = save_image(
        render_shelves(plan.grid, ex.shelves, shelf_sides(ex.shelves, plan.grid).sides, fixtures=ex.fixtures),
        ROOT / "benchmarks/images" / f"shelves_plan_{plan.grid.name}.png",
    )
    images.append(f"`{out.relative_to(ROOT)}`")
    lines = [
        machine()
        + f" Load average {os.getloadavg()[0]:.1f} at the end (timings are pessimistic on a loaded machine)."
        + " Default `ShelfParams`; ms = extraction + sides of one plan (the worst column: the slowest).",
        "",
        "Worst case per group (found: true shelving units with a routed shelf at IoU >= 0.5; wasted: filmed face "
        "length on anything that is not shelving; faces filmed: of the true shelving faces a robot can film (not "
        "against another object or a wall, room for the driving line), the part some side films; fixtures "
        "routed: true fixtures that get a filmed side; goal: found and wasted):",
        "",
        "| group | family | plans | units | found (all) | found (worst plan) | wasted (all) | wasted (worst plan) "
        "| faces filmed (all) | faces filmed (worst plan) | fixtures routed | ms (worst) | goal met |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
        *worst,
        "",
        *_plan_findings(summary),
        _faces_finding(faces_worst),
        "",
        "The cues a laser sees of the short outlines (shorter than 6 m), measured on the tuning SLAM-style open "
        "plans 0-9 at 0.05 m (by the truth object under the blob's centre) and the real bookstore (by the "
        "furniture pose within 0.3 m); verdict: the rule that decided (`ShelfParams` defaults). A narrow "
        "bookcase is shallow, tables, desks and pallets deeper; round tables fill ~79 % of their rectangle; the "
        "square bookcases are as large as pallets and only their row tells them apart:",
        "",
        "| object | blobs | length m | depth m | aspect | fill | solidity | verdict |",
        "|---|---|---|---|---|---|---|---|",
        *cue_rows(),
        "",
        "Every plan:",
        "",
        "| group | plan | units | found | filmed m | wasted m | faces filmed | fixtures routed / true "
        "| fixtures found | ms |",
        "|---|---|---|---|---|---|---|---|---|---|",
        *rows,
        "",
        "Images (a held-out plan of each family, shelves and route): " + ", ".join(images) + ".",
        "",
    ]
    text = "\n".join(lines)
    print(text)
    write_section(PLAN_SECTION, text)


if __name__ == "__main__":
    main()
