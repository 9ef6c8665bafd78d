from __future__ import annotations

import math
import shutil

import numpy as np
import pytest
from shapely.geometry import Point, Polygon

from retailmap.errors import ConfigError, NoShelvesError
from retailmap.geometry import GridFrame, Pose2D
from retailmap.maps import OccupancyGrid, load_map
from retailmap.shelves import ShelfParams, extract_shelves, shelf_sides
from retailmap.shelves.polygons import canonical

from .plans import drawn_plan, grid_of, room

TOL = 0.05  # one cell


def _find(shelves, corners):
    want = canonical(np.asarray(corners, dtype=float))
    for s in shelves:
        if len(s.polygon) == len(want) and np.abs(s.polygon - want).max() <= TOL + 1e-9:
            return s
    raise AssertionError(f"no shelf at {want.tolist()}; have {[np.round(s.polygon, 2).tolist() for s in shelves]}")


def test_drawn_plan_exact_polygons_and_wall_flags():
    """A drawn plan gives exactly its four shelves (within a cell), perimeter ones flagged with their free edges."""
    ex = extract_shelves(drawn_plan())
    assert len(ex.shelves) == 4
    assert [s.id for s in ex.shelves] == [0, 1, 2, 3]
    a = _find(ex.shelves, [(3, 3), (6, 3), (6, 4), (3, 4)])
    b = _find(ex.shelves, [(8, 2), (9, 2), (9, 7), (8, 7)])
    c = _find(ex.shelves, [(2, 0), (7, 0), (7, 0.8), (2, 0.8)])  # includes the wall behind it
    d = _find(ex.shelves, [(13.8, 4), (15, 4), (15, 8), (13.8, 8)])
    assert not a.against_wall and not b.against_wall
    assert c.against_wall and d.against_wall
    assert a.free_edges == (True,) * 4 and b.free_edges == (True,) * 4
    assert c.free_edges == (False, True, True, True)  # the bottom edge is the wall's outer face
    assert d.free_edges == (True, False, True, True)
    assert ex.wall.any()


def test_polygons_are_ccw_and_start_lower_left():
    """Every polygon is counter-clockwise and starts at its vertex of smallest x + y."""
    for s in extract_shelves(drawn_plan()).shelves:
        x, y = s.polygon[:, 0], s.polygon[:, 1]
        assert np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y) > 0
        assert np.argmin(x + y) == 0


def test_rotated_plan_gives_rotated_rectangle():
    """A plan whose origin is rotated 2 degrees gives the same shelf, rotated 2 degrees in the map frame."""
    g = drawn_plan()
    yaw = math.radians(2.0)
    rot = OccupancyGrid(g.data, GridFrame(g.resolution, Pose2D(1.0, -2.0, yaw), g.frame.height, g.frame.width))
    ex = extract_shelves(rot)
    assert len(ex.shelves) == 4
    want = rot.frame.cell_to_world(*np.array([[g.frame.height - 80 - 0.5, 60 - 0.5]]).T)  # corner (3, 4)
    assert min(np.hypot(*(s.polygon - want[0]).T).min() for s in ex.shelves) < TOL


def test_small_blobs_are_dropped_with_reason():
    """Chair-leg dots (0.1 m) are dropped as too short, and the reason says so."""
    data = room(6.0, 6.0, 0.2)
    from .plans import paint

    paint(data, 2.0, 2.0, 4.0, 3.0)
    for x in (1.0, 1.5, 4.5):
        paint(data, x, 4.5, x + 0.1, 4.6)
    ex = extract_shelves(grid_of(data))
    assert len(ex.shelves) == 1
    assert len(ex.dropped) == 3 and all(d.reason.startswith("too short") for d in ex.dropped)


def test_empty_room_raises_no_shelves():
    """A room without furniture raises NoShelvesError with a one-line message naming the map."""
    with pytest.raises(NoShelvesError, match="plan: no shelves") as err:
        extract_shelves(grid_of(room(5.0, 5.0, 0.2)))
    assert "\n" not in str(err.value)


def test_params_are_validated():
    """Nonsense parameters are refused with a ConfigError naming the field."""
    with pytest.raises(ConfigError, match="min_length_m"):
        ShelfParams(min_length_m=-1)
    with pytest.raises(ConfigError, match="camera_side"):
        ShelfParams(camera_side="up")  # type: ignore[arg-type]
    assert ShelfParams(camera_side="left").camera_side.value == "left"  # type: ignore[arg-type]


# -- real maps ------------------------------------------------------------------------------------------------


def _poses(path):
    out = {}
    for line in path.read_text().splitlines():
        if line.startswith("#") or not line.strip():
            continue
        f = line.split()
        out[f[0]] = (float(f[2]), float(f[3]))
    return out


def test_bookstore_bookshelves_found(shared_data):
    """aws_bookstore: 14-16 blobs in the layer; each free-standing bookshelf (A, C) lies in or within 0.3 m of a
    routed shelf (the square C bookcases by their row with an A one), the round information desk is a fixture."""
    folder = shared_data / "maps/aws_bookstore"
    ex = extract_shelves(load_map(folder / "map.yaml"))
    assert 14 <= len(ex.layer) <= 16 and len(ex.shelves) >= 12
    info = _poses(folder / "gazebo_furniture_poses.txt")["InfoDesk_01_001"]
    (desk,) = [f for f in ex.fixtures if Polygon(f.polygon).contains(Point(*info))]
    assert desk.reason.startswith("round"), desk.reason
    polys = [Polygon(s.polygon) for s in ex.shelves]
    poses = _poses(folder / "gazebo_furniture_poses.txt")
    books = {k: v for k, v in poses.items() if k.startswith(("BookshelfA", "BookshelfC"))}
    assert len(books) == 8
    for name, (x, y) in books.items():
        d = min(p.distance(Point(x, y)) for p in polys)
        assert d <= 0.3, f"{name} at ({x}, {y}) is {d:.2f} m from every shelf"


def test_nav2_racks_are_separate(shared_data):
    """nav2_warehouse: the big racks, the three racks standing end to end and the box are each their own blob;
    the box (1.2 x 0.9 m, standing alone: the world's pallet box at (-4, 12)) is a fixture, the racks shelves."""
    g = load_map(shared_data / "maps/nav2_warehouse/warehouse.yaml")
    ex = extract_shelves(g)
    assert 15 <= len(ex.shelves) <= 30
    # rack centres read off the image, (row, col)
    centres = [
        (233, 460),
        (538, 622),
        (1271, 206),
        (1271, 439),
        (1271, 706),
        (341, 155),
        (478, 155),
        (616, 155),
        (437, 371),
    ]
    polys = [Polygon(s.polygon) for s in ex.layer]
    hits = []
    for rc in centres:
        p = Point(*g.frame.cell_to_world([rc[0]], [rc[1]])[0])
        inside = [i for i, poly in enumerate(polys) if poly.contains(p)]
        assert len(inside) == 1, f"rack at cell {rc} in shelves {inside}"
        hits.append(inside[0])
    assert len(set(hits)) == len(centres)
    kinds = [ex.layer[i].kind for i in hits]
    assert kinds[:-1] == ["shelf"] * (len(centres) - 1) and kinds[-1] == "fixture", kinds


def _warehouse_yaml(tmp_path, shared_data, image):
    src = shared_data / "maps/aws_small_warehouse_005"
    shutil.copy(src / image, tmp_path / image)
    y = tmp_path / (image.replace(".", "_") + ".yaml")
    y.write_text(
        f"image: {image}\nresolution: 0.05\norigin: [-7.0, -10.5, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    return y


@pytest.mark.parametrize("image", ["map.pgm", "map_rotated.pgm"])
def test_small_warehouse_dashed_racks(tmp_path, shared_data, image):
    """aws_small_warehouse_005: the two dashed rack rows become long thin shelves, in the tilted map too; the
    boxes, bins and clutter piles (1.2-2.2 m outlines 0.8-2 m deep) stay in the layer."""
    ex = extract_shelves(load_map(_warehouse_yaml(tmp_path, shared_data, image)))
    racks = [s for s in ex.shelves if _length(s) >= 5.0 and _depth(s) <= 0.4 and not s.against_wall]
    assert len(racks) >= 2
    assert ex.dash_joins >= 8
    assert 8 <= len(ex.layer) <= 20 and len(ex.shelves) >= 4


def test_small_warehouse_shipped_yaml_reads_the_png(shared_data):
    """The shipped map.yaml references map_rotated.png (portrait, 286 x 423); its racks are found too."""
    g = load_map(shared_data / "maps/aws_small_warehouse_005/map.yaml")
    assert (g.frame.width, g.frame.height) == (286, 423)
    ex = extract_shelves(g)
    racks = [s for s in ex.shelves if _length(s) >= 5.0 and _depth(s) <= 0.4]
    assert len(racks) >= 1 and 8 <= len(ex.layer) <= 20
    # a trash can, a clutter pile (round) and a pallet of boxes, at their poses in the world file
    # (aws-robomaker-small-warehouse-world, worlds/no_roof_small_warehouse.world): fixtures, not filmed
    for x, y in ((-1.592, 7.715), (-1.491, 5.222), (-1.574, 2.302)):
        (blob,) = [b for b in ex.layer if Polygon(b.polygon).distance(Point(x, y)) <= 0.3]
        assert blob.kind == "fixture", blob.reason


def _rect_sides(s):
    r = np.asarray(Polygon(s.polygon).minimum_rotated_rectangle.exterior.coords)[:4]
    return np.hypot(*(np.roll(r, -1, axis=0) - r).T)


def _length(s):
    return float(_rect_sides(s).max())


def _depth(s):
    return float(_rect_sides(s).min())


def test_model_store_units_and_perimeter_shelving_found():
    """Every shelving unit of the committed model store (generated truth) is found, the two wall units as
    perimeter shelving whose wall side is not filmed, and every stocked face gets a side on its face line."""
    from retailmap.sim import generate_store, preset
    from tests.conftest import REPO

    store = generate_store(preset("model"), 0)
    grid = load_map(REPO / "store_maps" / "model_store.yaml")
    ex = extract_shelves(grid)
    assert len(ex.shelves) == len(store.units)
    for unit in store.units:
        truth = Polygon(unit.polygon)
        best = max(ex.shelves, key=lambda s: Polygon(s.polygon).intersection(truth).area)
        assert Polygon(best.polygon).intersection(truth).area > 0.8 * truth.area
        assert best.against_wall == unit.against_wall
        if unit.against_wall:
            assert not all(best.free_edges)
    sides = shelf_sides(ex.shelves, grid).sides
    stocked = [f for f in store.faces if store.face_placements(f.id)]
    for face in stocked:
        mid = 0.5 * (np.asarray(face.face_start) + np.asarray(face.face_end))
        assert min(np.hypot(*(0.5 * (s.face_start + s.face_end) - mid)) for s in sides) < 0.1
