"""The shelf overlay image.

Shelves filled translucent with their ids, perimeter shelving in its own colour, fixtures (not filmed) grey,
shelf sides as arrows in driving order; ids never overprint, the legend sits beside the map.
"""

from __future__ import annotations

from collections.abc import Sequence

from ..maps import OccupancyGrid
from ..shelves.records import Shelf, ShelfSide
from .canvas import Canvas, Colour, Image, choose_scale

SHELF_BGR: Colour = (200, 120, 30)
WALL_SHELF_BGR: Colour = (30, 140, 240)
SIDE_BGR: Colour = (40, 170, 40)
FIXTURE_BGR: Colour = (150, 150, 150)


def render_shelves(
    grid: OccupancyGrid,
    shelves: Sequence[Shelf],
    sides: Sequence[ShelfSide] = (),
    *,
    fixtures: Sequence[Shelf] = (),
    scale: int | None = None,
    title: str | None = None,
) -> Image:
    """Draw shelves and sides over the map.

    Parameters
    ----------
    grid
        The map underneath.
    shelves, sides
        What to draw (map metres).
    fixtures
        Blobs classified as fixtures (not filmed), drawn grey with their ids.
    scale
        Pixels per cell; default brings the longer side near 1200 px.
    title
        Title bar text; default names the map and the counts.

    Returns
    -------
    numpy.ndarray
        ``(H, W, 3) uint8`` BGR image (title bar on top).
    """
    canvas = Canvas(grid, scale or choose_scale(grid))
    for f in fixtures:
        canvas.polygon(f.polygon, FIXTURE_BGR, fill_alpha=0.35, thickness=1)
    for s in shelves:
        colour = FIXTURE_BGR if s.kind == "fixture" else WALL_SHELF_BGR if s.against_wall else SHELF_BGR
        canvas.polygon(s.polygon, colour, fill_alpha=0.35, thickness=2)
    for d in sides:
        canvas.arrow(d.start, d.end, SIDE_BGR, thickness=2)
    canvas.labels(
        [(s.centroid, str(s.id), (0, 0, 0)) for s in shelves]
        + [(f.centroid, str(f.id), (90, 90, 90)) for f in fixtures],
        scale=0.9,
    )
    n_wall = sum(s.against_wall for s in shelves)
    entries = [
        (f"shelf ({len(shelves) - n_wall})", SHELF_BGR),
        (f"against wall ({n_wall})", WALL_SHELF_BGR),
        (f"side, driving direction ({len(sides)})", SIDE_BGR),
    ]
    if fixtures:
        entries.append((f"fixture, not filmed ({len(fixtures)})", FIXTURE_BGR))
    canvas.legend(entries, corner="outside")
    canvas.title(title if title is not None else f"{grid.name}: {len(shelves)} shelves, {len(sides)} sides")
    return canvas.image
