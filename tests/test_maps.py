import cv2
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from retailmap.errors import MapFormatError
from retailmap.geometry import GridFrame, Pose2D
from retailmap.maps import MapMode, OccupancyGrid, grey_to_cells, load_map, save_map


def _write(tmp_path, pixels, **keys):
    cv2.imwrite(str(tmp_path / "m.pgm"), pixels)
    doc = {
        "image": "m.pgm",
        "resolution": 0.05,
        "origin": [1.0, -2.0, 0.0],
        "negate": 0,
        "occupied_thresh": 0.65,
        "free_thresh": 0.196,
        **keys,
    }
    lines = [f"{k}: {v}" for k, v in doc.items()]
    (tmp_path / "m.yaml").write_text("\n".join(lines) + "\n")
    return tmp_path / "m.yaml"


def test_trinary_values_and_orientation(tmp_path):
    """0/205/254 read as occupied/unknown/free, row 0 stays the top row, origin is the lower-left corner."""
    px = np.array([[0, 205, 254], [254, 254, 0]], dtype=np.uint8)
    grid = load_map(_write(tmp_path, px))
    np.testing.assert_array_equal(grid.data, [[100, -1, 0], [0, 0, 100]])
    # lower-left cell (row 1, col 0) has its centre half a cell from the origin
    np.testing.assert_allclose(grid.frame.cell_to_world(1, 0), [1.025, -1.975])


def test_negate_and_scale_modes():
    """negate flips the probability; scale keeps intermediate values as map_io does."""
    grey = np.array([[0.0, 127.5, 255.0]])
    np.testing.assert_array_equal(
        grey_to_cells(grey, negate=True, occupied_thresh=0.65, free_thresh=0.25), [[0, -1, 100]]
    )
    scale = grey_to_cells(grey, negate=False, occupied_thresh=0.65, free_thresh=0.25, mode=MapMode.SCALE)
    np.testing.assert_array_equal(scale, [[100, 62, 0]])
    raw = grey_to_cells(
        np.array([[0.0, 42.0, 255.0]]), negate=False, occupied_thresh=0.65, free_thresh=0.25, mode=MapMode.RAW
    )
    np.testing.assert_array_equal(raw, [[0, 42, -1]])


@given(st.lists(st.sampled_from([-1, 0, 100]), min_size=12, max_size=12))
def test_save_load_roundtrip(tmp_path_factory, cells):
    """A trinary grid saved and loaded again is cell-for-cell the same, origin included."""
    tmp = tmp_path_factory.mktemp("rt")
    data = np.array(cells, dtype=np.int8).reshape(3, 4)
    grid = OccupancyGrid(data, GridFrame(0.1, Pose2D(-3.0, 4.5, 0.1), 3, 4))
    back = load_map(save_map(grid, tmp / "x.yaml"))
    np.testing.assert_array_equal(back.data, data)
    assert back.frame == grid.frame


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("image: m.pgm\nresolution: 0.05\n", "origin"),
        ("image: m.pgm\nresolution: -1\norigin: [0, 0, 0]\n", "resolution"),
        ("image: nope.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n", "not found"),
        ("image: m.pgm\nresolution: 0.05\norigin: [0, 0]\n", "origin"),
        ("image: [m.pgm\n", "YAML"),
        ("image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nmode: fancy\n", "mode"),
    ],
)
def test_bad_yaml_is_named(tmp_path, text, match):
    """Malformed YAML raises MapFormatError naming the problem."""
    cv2.imwrite(str(tmp_path / "m.pgm"), np.zeros((2, 2), np.uint8))
    (tmp_path / "m.yaml").write_text(text)
    with pytest.raises(MapFormatError, match=match):
        load_map(tmp_path / "m.yaml")


def test_unreadable_image(tmp_path):
    """An image file that is not an image is reported, not a crash."""
    (tmp_path / "m.pgm").write_bytes(b"not an image")
    (tmp_path / "m.yaml").write_text("image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n")
    with pytest.raises(MapFormatError, match="readable"):
        load_map(tmp_path / "m.yaml")


@pytest.mark.parametrize(
    "name", ["aws_bookstore/map.yaml", "nav2_warehouse/warehouse.yaml", "aws_small_warehouse_005/map.yaml"]
)
def test_real_maps_load(shared_data, name):
    """The real maps load with all three cell kinds where their sources have them."""
    grid = load_map(shared_data / "maps" / name)
    assert grid.occupied.any() and grid.free.any()
    assert grid.free.sum() > grid.occupied.sum()
