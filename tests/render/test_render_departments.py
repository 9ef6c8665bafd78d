"""Department and virtual map images: unfilmed stretches are hatched with their own legend entry."""

from pathlib import Path

import cv2
import numpy as np
import pytest

from retailmap.catalog import load_catalog
from retailmap.mapping.records import DepartmentSpan
from retailmap.maps import load_map
from retailmap.render.canvas import Canvas
from retailmap.render.departments import NOT_FILMED, _band, render_department_map, render_virtual_map
from retailmap.shelves import ShelfParams, extract_shelves, shelf_sides

ROOT = Path(__file__).resolve().parents[2]
SCALE = 4


@pytest.fixture(scope="module")
def store():
    grid = load_map(ROOT / "store_maps" / "model_store.yaml")
    ex = extract_shelves(grid, ShelfParams())
    sides = shelf_sides(ex.shelves, grid, ShelfParams()).sides
    return grid, ex.shelves, sides, load_catalog(ROOT / "planogram_db" / "model_store")


def _pixels(grid, side, s0, s1, image):
    """Pixel colours inside the band drawn for side stretch s0..s1 (inner part, away from outlines)."""
    canvas = Canvas(grid, SCALE)
    quad = _band(side, s0 + 0.1, s1 - 0.1, 0.06, 0.18)
    mask = np.zeros(image.shape[:2], np.uint8)
    top = image.shape[0] - canvas.image.shape[0]  # the title bar sits above the map
    cv2.fillPoly(mask, [(canvas.px(quad) + np.array([0, top])).reshape(-1, 1, 2).astype(np.int32)], 1)
    return image[mask.astype(bool)]


def test_unfilmed_stretch_is_hatched_not_a_department(store):
    """The department colour fills the filmed part only; the unfilmed metre shows the hatch colour and white."""
    grid, shelves, sides, catalog = store
    side = max(sides, key=lambda s: s.face_length)
    dep = catalog.departments[0]
    length = side.face_length
    spans = [DepartmentSpan(side.id, side.shelf_id, dep.id, 0.0, length - 1.0)]
    img = render_department_map(
        grid, shelves, sides, spans, catalog, not_filmed={side.id: [(length - 1.0, length)]}, scale=SCALE
    )
    filmed = _pixels(grid, side, 0.0, length - 1.0, img)
    unfilmed = _pixels(grid, side, length - 1.0, length, img)
    colour = np.array(dep.bgr)
    assert (np.abs(filmed.astype(int) - colour).sum(axis=1) < 10).mean() > 0.8
    assert (np.abs(unfilmed.astype(int) - colour).sum(axis=1) < 10).mean() == 0.0
    assert (np.abs(unfilmed.astype(int) - np.array(NOT_FILMED)).sum(axis=1) < 30).any()
    plain = render_department_map(grid, shelves, sides, spans, catalog, scale=SCALE)
    assert not np.array_equal(plain, img)  # the legend entry and the hatch are only drawn when asked


def test_virtual_map_marks_unfilmed_stretches(store):
    """The virtual map draws the hatch where nothing was filmed."""
    grid, shelves, sides, catalog = store
    side = sides[0]
    img = render_virtual_map(
        grid, shelves, sides, [], catalog, {}, not_filmed={side.id: [(0.0, side.face_length)]}, scale=SCALE
    )
    px = _pixels(grid, side, 0.0, side.face_length, img)
    assert (np.abs(px.astype(int) - np.array(NOT_FILMED)).sum(axis=1) < 30).any()
