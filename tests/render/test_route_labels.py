"""Side numbers on the route image: a short side's number sits beside its arrow, never over it."""

from __future__ import annotations

import numpy as np

from retailmap.render.route import SEGMENT_BGR, render_route
from retailmap.routing.plan import plan_route
from tests.shelves.plans import grid_of, paint, room


def test_short_side_arrows_stay_visible_beside_their_numbers():
    """Twin gondolas of different lengths (their 0.6-0.7 m ends edge to edge) and a plain gondola, drawn at one
    pixel per cell, where a number is longer than those arrows: at the middle of every side arrow shorter than
    1 m the image is still the arrow's green (the number sits beside it, no white label box over it)."""
    data = room(14.0, 9.0, 0.2)
    paint(data, 2.0, 4.0, 10.0, 4.6)  # twin front
    paint(data, 2.0, 4.6, 7.5, 5.2)  # twin back
    paint(data, 3.0, 7.0, 9.0, 8.0)
    grid = grid_of(data)
    result = plan_route(grid)
    scale = 1
    image = render_route(grid, result.extraction.shelves, result.route, scale=scale)
    short = [s for s in result.route.segments if s.length < 1.0]
    assert len(short) >= 3
    title_px = image.shape[0] - grid.frame.height * scale  # the title bar above the map
    green = np.all(np.abs(image.astype(int) - np.array(SEGMENT_BGR)) <= 40, axis=2)
    for seg in short:
        x, y = grid.frame.world_to_pixel((0.5 * (seg.start + seg.end)).reshape(1, 2), scale)[0]
        r, c = int(y) + title_px, int(x)
        assert green[r - 1 : r + 2, c - 1 : c + 2].sum() >= 3, (seg.start, seg.end)
