from __future__ import annotations

import numpy as np

from retailmap.geometry import GridFrame, Pose2D
from retailmap.maps import FREE, OCCUPIED, UNKNOWN, OccupancyGrid
from retailmap.render import Canvas, render_shelves, save_image
from retailmap.render.canvas import FREE_BGR, OCCUPIED_BGR, UNKNOWN_BGR
from retailmap.render.shelves import SHELF_BGR, WALL_SHELF_BGR
from retailmap.shelves import Shelf


def _grid():
    data = np.full((20, 30), FREE, np.int8)
    data[0, :] = OCCUPIED
    data[:, 0] = UNKNOWN
    return OccupancyGrid(data, GridFrame(0.1, Pose2D(0.0, 0.0, 0.0), 20, 30), name="t")


def test_base_image_colours_and_scale():
    """Free is white, unknown light grey, occupied dark, each cell a scale x scale block, row 0 on top."""
    c = Canvas(_grid(), scale=3)
    assert c.image.shape == (60, 90, 3)
    assert tuple(c.image[0, 10]) == OCCUPIED_BGR and tuple(c.image[2, 29]) == OCCUPIED_BGR
    assert tuple(c.image[30, 1]) == UNKNOWN_BGR and tuple(c.image[30, 40]) == FREE_BGR


def test_world_points_land_on_their_cells():
    """The map point (0.55, 0.15) is cell (row 18, col 5); drawn at scale 4 it lands in that cell's block."""
    c = Canvas(_grid(), scale=4)
    x, y = c.px([[0.55, 0.15]])[0]
    assert 5 * 4 <= x < 6 * 4 and 18 * 4 <= y < 19 * 4


def test_filled_polygon_blends_inside_only():
    """A translucent polygon changes pixels inside it by the blend and leaves pixels outside untouched."""
    c = Canvas(_grid(), scale=2)
    c.polygon(np.array([[1.0, 0.5], [2.0, 0.5], [2.0, 1.5], [1.0, 1.5]]), (0, 0, 255), fill_alpha=0.5, thickness=0)
    inside = c.px([[1.5, 1.0]])[0]
    outside = c.px([[2.5, 1.0]])[0]
    assert tuple(c.image[inside[1], inside[0]]) == (128, 128, 255)
    assert tuple(c.image[outside[1], outside[0]]) == FREE_BGR


def test_title_and_legend_and_label_draw():
    """A title adds a white bar on top; legend and label put dark text pixels on the image."""
    c = Canvas(_grid(), scale=10)
    before = c.image.copy()
    c.label(np.array([1.5, 1.0]), "12")
    c.legend([("a", (255, 0, 0))], corner="top-left")
    assert (np.abs(c.image.astype(int) - before).sum(axis=2) > 0).sum() > 50
    h = c.image.shape[0]
    c.title("hello")
    assert c.image.shape[0] > h and (c.image[: c.image.shape[0] - h] < 100).any()


def test_render_shelves_colours_wall_shelves_apart(tmp_path):
    """Free-standing and wall shelves get their own fill colours; the image saves as PNG."""
    g = _grid()
    a = Shelf(0, np.array([[0.5, 0.3], [1.2, 0.3], [1.2, 1.0], [0.5, 1.0]]), False, (True,) * 4)
    b = Shelf(1, np.array([[2.0, 1.2], [2.8, 1.2], [2.8, 1.8], [2.0, 1.8]]), True, (True,) * 4)
    img = render_shelves(g, [a, b], scale=8, title="")
    bar = img.shape[0] - 160
    pa = Canvas(g, 8).px([[0.6, 0.4]])[0]
    pb = Canvas(g, 8).px([[2.7, 1.3]])[0]
    ca, cb = img[pa[1] + bar, pa[0]].astype(int), img[pb[1] + bar, pb[0]].astype(int)
    expect_a = np.round(0.35 * np.array(SHELF_BGR) + 0.65 * 255)
    expect_b = np.round(0.35 * np.array(WALL_SHELF_BGR) + 0.65 * 255)
    assert np.abs(ca - expect_a).max() <= 1 and np.abs(cb - expect_b).max() <= 1
    assert save_image(img, tmp_path / "s.png").stat().st_size > 0
