"""What the real maps' worlds hold, to score shelf layers on them: furniture poses and named objects.

The bookstore ships its furniture poses (``gazebo_furniture_poses.txt``: model origins, no footprints); the two
warehouses' objects are listed here from their simulation worlds' files. Used by ``bench_shelves.py`` for the
bookstore's found / wasted figures and to name what a blob whose kind changed stands on.
"""

from __future__ import annotations

import os
from pathlib import Path

from shapely.geometry import Point, Polygon

from retailmap.maps import OccupancyGrid
from retailmap.shelves import ShelfExtraction, ShelfParams, extract_shelves, shelf_sides

ROOT = Path(__file__).resolve().parents[1]
DATA = Path(os.environ.get("RETAILMAP_SHARED_DATA", ROOT.parent / "shared" / "data")) / "maps"

#: Objects of the real maps' simulation worlds near blobs the outline rules judge (name, x, y in the map frame),
#: from the worlds' files: nav2_minimal_turtlebot_simulation nav2_minimal_tb4_sim/worlds/warehouse.sdf and
#: aws-robomaker-small-warehouse-world worlds/no_roof_small_warehouse.world (the shipped yaml's frame).
WORLD_OBJECTS = {
    "nav2_warehouse": [
        ("pallet_box_0", -4.0, 12.0),
        ("shelf_0", -10.0, 21.5),
        ("shelf_1", -7.0, 23.6),
        ("shelf_2", -4.0, 21.5),
        ("Jersey barrier_0", -10.4, 14.75),
        ("Jersey barrier_1", -10.4, 10.5),
        ("Jersey barrier_2", -10.4, 6.5),
        ("Jersey barrier_3", -12.85, 4.85),
    ],
    "aws_small_warehouse_005_rotated_png": [
        ("TrashCanC_01_002", -1.592, 7.715),
        ("ClutteringA_01_018", -1.491, 5.222),
        ("ClutteringC_01_031", -1.574, 2.302),
        ("Bucket_01_021", -1.832, -6.375),
        ("ClutteringD_01_005", -1.635, -7.812),
        ("ClutteringC_01_027", 3.325, 3.822),
    ],
}


def furniture_origins(prefixes: tuple[str, ...]) -> dict[str, tuple[float, float]]:
    """The aws_bookstore models whose names start with ``prefixes``: name -> (x, y) of the model origin."""
    out = {}
    for line in (DATA / "aws_bookstore/gazebo_furniture_poses.txt").read_text().splitlines():
        f = line.split()
        if f and f[0].startswith(prefixes):
            out[f[0]] = (float(f[2]), float(f[3]))
    return out


def bookshelves() -> dict[str, tuple[float, float]]:
    return furniture_origins(("BookshelfA", "BookshelfC"))


def bookstore_truth(grid: OccupancyGrid, params: ShelfParams) -> tuple[int, int, int, int, float, float, list[str]]:
    """Score the bookstore's shelf layer against the furniture poses (origins only, no footprints).

    A bookshelf is found when a routed shelf polygon lies within 0.3 m of its origin; a routed shelf with no
    bookshelf origin within 0.3 m films nothing that is shelving: its filmed length is wasted, charged to the
    desk whose origin it holds (or to no listed model). Returns found free-standing (A, C) / 8, found wall
    (B) / 8, filmed m, wasted m, what the waste is on.
    """
    ex = extract_shelves(grid, params)
    sides = shelf_sides(ex.shelves, grid, params).sides
    polys = {s.id: Polygon(s.polygon) for s in ex.shelves}
    books = furniture_origins(("Bookshelf",))
    desks = furniture_origins(("Desk", "InfoDesk"))

    def near(sid: int, pts: dict[str, tuple[float, float]]) -> list[str]:
        return [n for n, (x, y) in pts.items() if polys[sid].distance(Point(x, y)) <= 0.3]

    found = {n for sid in polys for n in near(sid, books)}
    free_found = sum(n in found for n in books if n.startswith(("BookshelfA", "BookshelfC")))
    wall_found = sum(n in found for n in books if n.startswith("BookshelfB"))
    filmed = sum(d.face_length for d in sides)
    wasted, on = 0.0, set()
    for sid in polys:
        if not near(sid, books):
            wasted += sum(d.face_length for d in sides if d.shelf_id == sid)
            on |= {n.split("_0")[0] for n in near(sid, desks)} or {"no listed model"}
    n_free = sum(n.startswith(("BookshelfA", "BookshelfC")) for n in books)
    return free_found, n_free, wall_found, len(books) - n_free, filmed, wasted, sorted(on)


def known_object(name: str, poly: Polygon) -> str:
    """The named object of the map's world at ``poly`` (furniture poses, ``WORLD_OBJECTS``), or ``-``."""
    if name == "aws_bookstore":
        objects, tol = [(n, x, y) for n, (x, y) in furniture_origins(("Bookshelf", "Desk", "InfoDesk")).items()], 0.5
    else:
        objects, tol = WORLD_OBJECTS.get(name, []), 0.6
    near = sorted((poly.distance(Point(x, y)), n) for n, x, y in objects)
    return near[0][1] if near and near[0][0] <= tol else "-"


def kind_changes(name: str, ex: ShelfExtraction, old: ShelfExtraction) -> list[str]:
    """Table rows: blobs of ``ex``'s layer whose kind differs from the same polygon's in ``old``."""
    rows = []
    before = [(Polygon(b.polygon), b.kind) for b in old.layer]
    for b in ex.layer:
        poly = Polygon(b.polygon)
        kind = max(before, key=lambda q: q[0].intersection(poly).area)[1]
        if kind != b.kind:
            c = poly.centroid
            rows.append(
                f"| {name} | ({c.x:.2f}, {c.y:.2f}) | {kind} | {b.kind} | {b.reason} | {known_object(name, poly)} |"
            )
    return rows


def change_findings(rows: list[str]) -> str:
    """One computed line on the table of changed blobs."""
    cells = [[c.strip() for c in r.strip("|").split("|")] for r in rows]
    to_fixture = sum(c[2] != "fixture" and c[3] == "fixture" for c in cells)
    named = [c[5] for c in cells if c[5] != "-"]
    shelving = [n for n in named if n.startswith(("Bookshelf", "shelf_"))]
    return (
        f"Findings: {len(rows)} blobs of the real maps change kind, {to_fixture} of them from shelving to fixture; "
        f"{len(named)} lie at a named object of their world, {len(shelving)} of those shelving"
        + (f" ({', '.join(shelving)})." if shelving else ": every named change is a fix.")
        + " The two unrotated / rotated `pgm` maps of the small warehouse are in other frames than its world."
    )


def bookstore_findings(truth: dict[str, tuple[int, int, int, int, float]]) -> list[str]:
    """Findings from the bookstore truth table (computed, not written by hand)."""
    ff, nf, wf, nw, waste = truth["default"]
    ff_old, _, _, _, waste_old = truth["old rule"]
    out = [
        f"Findings: by default {ff} of the {nf} free-standing bookshelves are found ({ff_old} with the old rule): "
        "the narrow ones as one-sided units (<= `unit_max_depth_m` deep), the square ones, as large as a pallet, "
        "by their row with a narrow one (`row_gap_m`, `row_max_ratio`)."
        + (
            f" {nw - wf} of the {nw} bookshelves against the walls are not found: the map shows them only as the wall "
            "line (their origins lie behind it), so nothing in the grid tells them from wall."
            if wf < nw
            else ""
        ),
        f"{100 * waste:.0f} % of the filming ({100 * waste_old:.0f} % with the old rule) goes to routed shelves "
        "without a bookshelf (the table's 'wasted on'): desks the laser sees as outlines the size of a gondola, "
        "which a grid cannot tell from shelving; a reviewer sets their `kind` to `fixture` in the shelf layer "
        "(`retailmap shelves`, then `plan --shelves`).",
    ]
    return out
