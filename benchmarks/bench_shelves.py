"""Shelf extraction on the real maps: shelves, sides, bookstore ground truth, time; overlay images.

Run from the repository root: ``python benchmarks/bench_shelves.py``. Prints a markdown table and writes the
section ``## Shelf extraction on real maps`` of ``benchmarks/RESULTS.md`` and ``benchmarks/images/shelves_*.png``.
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

from retailmap.maps import load_map  # noqa: E402
from retailmap.render import render_shelves, save_image  # noqa: E402
from retailmap.shelves import extract_shelves, shelf_sides  # noqa: E402

DATA = Path(os.environ.get("RETAILMAP_SHARED_DATA", ROOT.parent / "shared" / "data")) / "maps"
SECTION = "Shelf extraction on real maps"
REPEATS = 5


def _yaml_for(tmp: Path, folder: str, image: str) -> Path:
    """A map_server YAML for an image that ships without one (same origin as the folder's map.yaml)."""
    shutil.copy(DATA / folder / image, tmp / image)
    y = tmp / f"{Path(image).stem}_{Path(image).suffix[1:]}.yaml"
    y.write_text(
        f"image: {image}\nresolution: 0.05\norigin: [-7.0, -10.5, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    return y


def _bookshelves() -> dict[str, tuple[float, float]]:
    out = {}
    for line in (DATA / "aws_bookstore/gazebo_furniture_poses.txt").read_text().splitlines():
        f = line.split()
        if f and f[0].startswith(("BookshelfA", "BookshelfC")):
            out[f[0]] = (float(f[2]), float(f[3]))
    return out


def main() -> None:
    tmp = Path(tempfile.mkdtemp())
    maps = [
        ("aws_bookstore", DATA / "aws_bookstore/map.yaml"),
        ("nav2_warehouse", DATA / "nav2_warehouse/warehouse.yaml"),
        ("aws_small_warehouse_005", _yaml_for(tmp, "aws_small_warehouse_005", "map.pgm")),
        ("aws_small_warehouse_005_rotated_png", DATA / "aws_small_warehouse_005/map.yaml"),
        ("aws_small_warehouse_005_rotated_pgm", _yaml_for(tmp, "aws_small_warehouse_005", "map_rotated.pgm")),
    ]
    rows, book_rows = [], []
    for name, path in maps:
        grid = load_map(path)
        times = []
        for _ in range(REPEATS):
            t0 = time.perf_counter()
            ex = extract_shelves(grid)
            res = shelf_sides(ex.shelves, grid)
            times.append(time.perf_counter() - t0)
        n_wall = sum(s.against_wall for s in ex.shelves)
        clipped = sum(i.action == "clipped" for i in res.issues)
        lost = sum(i.action != "clipped" for i in res.issues)
        big_drops = sum(d.area_m2 >= 0.1 for d in ex.dropped)
        rows.append(
            f"| {name} | {grid.frame.width} x {grid.frame.height} @ {grid.resolution} m | {len(ex.shelves)} "
            f"| {n_wall} | {len(res.sides)} | {clipped} / {lost} | {len(ex.dropped)} ({big_drops} >= 0.1 m2) "
            f"| {ex.dash_joins} | {statistics.median(times) * 1000:.0f} |"
        )
        img = render_shelves(
            grid, ex.shelves, res.sides, title=f"{name}: {len(ex.shelves)} shelves, {len(res.sides)} sides"
        )
        out = save_image(img, ROOT / "benchmarks/images" / f"shelves_{name}.png")
        print(f"{out.relative_to(ROOT)}: {out.stat().st_size // 1024} KB", file=sys.stderr)
        if name == "aws_bookstore":
            polys = [(s.id, Polygon(s.polygon)) for s in ex.shelves]
            for bname, (x, y) in sorted(_bookshelves().items()):
                d, sid = min((p.distance(Point(x, y)), i) for i, p in polys)
                book_rows.append(f"| {bname} | ({x:.2f}, {y:.2f}) | {sid} | {d:.2f} | {'yes' if d <= 0.3 else 'NO'} |")
    lines = [
        machine() + f" Default `ShelfParams`; time = extraction + sides, median of {REPEATS}.",
        "",
        "| map | size | shelves | against wall | sides | sides clipped / dropped+skipped | blobs dropped "
        "| dash joins | ms |",
        "|---|---|---|---|---|---|---|---|---|",
        *rows,
        "",
        "aws_bookstore ground truth (free-standing bookshelves; distance from the model origin to the nearest shelf "
        "polygon, 0 = inside):",
        "",
        "| model | pose (x, y) | shelf | distance m | within 0.3 m |",
        "|---|---|---|---|---|",
        *book_rows,
        "",
        "Images: `benchmarks/images/shelves_<map>.png` (blue: shelf, orange: against wall, green arrows: sides).",
        "",
    ]
    text = "\n".join(lines)
    print(text)
    write_section(SECTION, text)
    shutil.rmtree(tmp)


if __name__ == "__main__":
    main()
