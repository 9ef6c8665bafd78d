"""The generated store obeys the retailer's rules (docs/design.md section 11)."""

import itertools
from collections import defaultdict

import cv2
import numpy as np
import pytest
import shapely

from retailmap.documents.truth import dumps_truth
from retailmap.errors import ConfigError
from retailmap.sim.layout import polygon_mask
from retailmap.sim.params import MIN_AISLE_M, MIN_GLASS_M, ONE_FOOT_M, preset
from retailmap.sim.store import generate_store
from retailmap.sim.truth import truth_document


@pytest.fixture(scope="module", params=[0, 1, 2])
def store(request):
    return generate_store(preset("model"), request.param)


@pytest.fixture(scope="module")
def large():
    return generate_store(preset("large"), 0)


def _check_aisles(st):
    p = st.params
    t = p.wall_thickness_m
    inner = shapely.box(t, t, p.floor_width_m - t, p.floor_depth_m - t).exterior
    polys = [shapely.Polygon(u.polygon) for u in st.units]
    for i, a in enumerate(polys):
        for b in polys[i + 1 :]:
            assert a.distance(b) >= MIN_AISLE_M - 1e-9
        d_wall = a.distance(inner)
        if st.units[i].against_wall:
            assert d_wall == pytest.approx(0.0, abs=1e-9)
            # only the wall side touches: the rest of the outline keeps an aisle to the other walls
            touching = a.exterior.intersection(inner)
            assert touching.length == pytest.approx(float(np.ptp(st.units[i].polygon, axis=0).max()), abs=1e-6)
        else:
            assert d_wall >= MIN_AISLE_M - 1e-9


def test_aisles_at_least_five_feet(store):
    """Every unit is >= 5 ft from every other unit and from the walls (perimeter units touch only their wall)."""
    _check_aisles(store)


def test_aisles_are_free_on_the_grid(store):
    """Measured on the map: the free gap between every pair of facing units is >= 5 ft, less one cell."""
    occ = store.grid.occupied
    dist = cv2.distanceTransform((~occ).astype(np.uint8), cv2.DIST_L2, 5) * store.grid.resolution
    for f in store.faces:
        if not f.departments:
            continue
        probe = f.point(f.length_m / 2) - f.normal * (MIN_AISLE_M / 2)
        r, c = store.grid.frame.world_to_index(probe)
        assert dist[r, c] >= MIN_AISLE_M / 2 - 2 * store.grid.resolution


def test_units_in_the_grid_and_walls_thinner(store):
    """Each unit's cells are occupied; a plain wall is thinner than a wall stretch with perimeter shelving."""
    grid = store.grid
    for u in store.units:
        mask = polygon_mask(grid.frame, u.polygon)
        assert mask.any() and grid.occupied[mask].all()
    assert not grid.unknown.any()

    def run_from_border(x, y_inside):
        _, c = grid.frame.world_to_index([x, y_inside])
        col = grid.occupied[:, c]
        return int(np.argmin(col[::-1])) if y_inside < 1 else int(np.argmin(col))

    top = next(u for u in store.units if u.against_wall and u.wall_edge == 2)  # model: a unit on the top wall
    x_mid = float(top.polygon[:, 0].mean())
    plain_bottom = run_from_border(x_mid, 0.5)
    with_shelf_top = run_from_border(x_mid, store.params.floor_depth_m - 0.5)
    assert plain_bottom == round(store.params.wall_thickness_m / grid.resolution)
    assert with_shelf_top == plain_bottom + round(store.params.perimeter_depth_m / grid.resolution)


def test_faces_are_clockwise_with_the_unit_on_the_right(store):
    """Each face runs with its unit on the right (a right-facing camera sees it) and its normal points in."""
    for f in store.faces:
        unit = store.units[f.unit_id]
        c = unit.polygon.mean(axis=0) - f.point(f.length_m / 2)
        d = f.direction
        assert d[0] * c[1] - d[1] * c[0] < 0  # centre to the right
        assert float(c @ f.normal) > 0
    # free-standing units show four sides, perimeter units three (front + two end panels)
    per_unit = defaultdict(int)
    for f in store.faces:
        per_unit[f.unit_id] += 1
    for u in store.units:
        assert per_unit[u.id] == (3 if u.against_wall else 4)
    assert sum(u.against_wall for u in store.units) >= 1
    assert sum(not u.against_wall for u in store.units) >= 1


def test_departments_are_whole_sections_and_end_stands_carry_products(store):
    """Department spans start and end on section boundaries and tile each face's sections; end-stands are stocked."""
    w = store.params.section_width_m
    for f in store.faces:
        if len(f.sections) == 0:
            assert f.departments == ()
            continue
        assert f.departments[0].start_m == pytest.approx(f.sections[0, 0])
        assert f.departments[-1].end_m == pytest.approx(f.sections[-1, 1])
        for a, b in itertools.pairwise(f.departments):
            assert a.end_m == pytest.approx(b.start_m) and a.department_id != b.department_id
        for d in f.departments:
            n = (d.end_m - d.start_m) / w
            assert n == pytest.approx(round(n)) and round(n) >= 1
    ends = [f for f in store.faces if not store.units[f.unit_id].against_wall and f.edge in (1, 3)]
    assert ends and all(any(p.side_id == f.id for p in store.placements) for f in ends)
    assert {d.department_id for f in store.faces for d in f.departments} == {
        d.id for d in store.catalog.catalog.departments
    }


def _dept_at(face, along):
    for d in face.departments:
        if d.start_m - 1e-9 <= along <= d.end_m + 1e-9:
            return d.department_id
    raise AssertionError(f"{along} outside every department of side {face.id}")


def test_products_in_allowed_departments_and_columns_agree(store):
    """Each facing lies in one section whose department allows it; both levels of a section share a department."""
    products = {p.id: p for p in store.catalog.catalog.products}
    levels = store.params.shelf_levels
    column = defaultdict(set)
    for q in store.placements:
        f = store.faces[q.side_id]
        k = int(np.searchsorted(f.sections[:, 1], q.start_m + 1e-9))
        s0, s1 = f.sections[k]
        assert s0 - 1e-9 <= q.start_m < q.end_m <= s1 + 1e-9  # never straddles a section boundary
        dept = _dept_at(f, (q.start_m + q.end_m) / 2)
        assert dept in products[q.product_id].departments
        column[(q.side_id, k)].add((q.level, dept))
        z0, z1 = levels[q.level]
        assert q.z_min_m == z0 and q.z_max_m <= z1
        assert q.end_m - q.start_m == pytest.approx(products[q.product_id].width_m, abs=1e-4)
        np.testing.assert_allclose(q.position, f.point((q.start_m + q.end_m) / 2), atol=1e-9)
    for key, entries in column.items():
        assert {lv for lv, _ in entries} == set(range(len(levels))), key
        assert len({d for _, d in entries}) == 1, key


def test_facings_do_not_overlap(store):
    """On each level of each side, facings are disjoint and the gaps fill exactly the empty stretches."""
    by = defaultdict(list)
    for q in store.placements:
        by[(q.side_id, q.level)].append((q.start_m, q.end_m))
    for items in by.values():
        items.sort()
        for (_, b), (a, _) in itertools.pairwise(items):
            assert a >= b - 1e-9
    for g in store.gaps:
        for a, b in by[(g.side_id, g.level)]:
            assert b <= g.start_m + 1e-9 or a >= g.end_m - 1e-9
        assert g.end_m - g.start_m >= store.params.gap_min_m - 1e-9


def test_model_catalog_and_shared_products(store):
    """> 60 products; Seasonal flu shares exactly 3 types with Medicine and 1 with Skin care, stocked in both."""
    prods = store.catalog.catalog.products
    assert len(prods) > 60
    flu_from = defaultdict(set)
    for p in prods:
        if "seasonal_flu" in p.departments and p.departments[0] != "seasonal_flu":
            flu_from[p.departments[0]].add(p.id)
    assert {k: len(v) for k, v in flu_from.items()} == {"medicine": 3, "skin_care": 1}
    placed_in = defaultdict(set)
    for q in store.placements:
        placed_in[q.product_id].add(_dept_at(store.faces[q.side_id], (q.start_m + q.end_m) / 2))
    for home, ids in flu_from.items():
        for pid in ids:
            assert placed_in[pid] == {home, "seasonal_flu"}
    assert len(store.params.shelf_levels) == 2


def test_glass_section_over_two_feet(store):
    """At least one glass door, longer than 2 ft, over whole sections of one face, covering both levels."""
    assert len(store.glass) >= 1
    for g in store.glass:
        f = store.faces[g.side_id]
        assert g.end_m - g.start_m > MIN_GLASS_M
        assert g.start_m in f.sections[:, 0] and g.end_m in f.sections[:, 1]
        assert g.z_min_m < store.params.shelf_levels[0][0] and g.z_max_m >= store.params.shelf_levels[-1][1]


def test_obstacle_in_free_space_and_not_cutting_the_store(store):
    """The 1 sq ft box stands on free cells clear of shelves, and the free space stays one connected region."""
    ob = store.obstacle
    assert ob is not None and ob.size_m == pytest.approx(ONE_FOOT_M)
    assert shapely.Polygon(ob.footprint).area == pytest.approx(ONE_FOOT_M**2)
    mask = polygon_mask(store.grid.frame, ob.footprint)
    assert mask.sum() > 0 and store.grid.free[mask].all()
    for u in store.units:
        assert shapely.Polygon(u.polygon).distance(shapely.Polygon(ob.footprint)) >= store.params.obstacle_clearance_m
    blocked = store.grid.occupied | mask
    radius = store.params.robot_radius_m / store.grid.resolution
    ok = cv2.distanceTransform((~blocked).astype(np.uint8), cv2.DIST_L2, 5) > radius
    n, labels = cv2.connectedComponents(ok.astype(np.uint8), connectivity=8)
    assert n - 1 == 1
    # and every stocked face's driving line (0.61 m out) is in that one region, unless the box stands on it
    box = shapely.Polygon(ob.footprint)
    for f in store.faces:
        if f.departments:
            probe = f.point(f.length_m / 2) - 0.61 * f.normal
            r, c = store.grid.frame.world_to_index(probe)
            near_box = box.distance(shapely.Point(probe)) <= store.params.robot_radius_m + store.grid.resolution
            assert labels[r, c] == 1 or near_box


def test_same_seed_same_truth_other_seed_differs():
    """Generation is deterministic: seed 0 twice gives the identical truth text, seed 1 a different one."""
    a = dumps_truth(truth_document(generate_store(preset("model"), 0)))
    b = dumps_truth(truth_document(generate_store(preset("model"), 0)))
    c = dumps_truth(truth_document(generate_store(preset("model"), 1)))
    assert a == b and a != c


def test_store_too_small_is_refused():
    """Units that cannot keep 5 ft aisles raise ConfigError instead of squeezing the aisles."""
    with pytest.raises(ConfigError, match="too small"):
        generate_store(preset("model", floor_width_m=9.0), 0)


def test_large_preset_dimensions(large):
    """The large preset: ~1,000 products, ~120 departments (each stocked), ~40 units, 5 ft aisles."""
    cat = large.catalog.catalog
    assert len(cat.products) == 1000
    assert len(cat.departments) == 120
    assert len(large.units) == 40
    assert {d.department_id for f in large.faces for d in f.departments} == {d.id for d in cat.departments}
    assert len({q.product_id for q in large.placements}) > 950
    assert len({d.colour for d in cat.departments}) == 120
    _check_aisles(large)


def test_obstacle_keeps_the_dock_clear():
    """In a small empty room (where the dock is a large share of the free floor) 200 placements never put the box
    within reach of the dock, the route planner's default start: a robot can always leave it (a box beside the
    dock once kept a revisit's robot from driving at all)."""
    from retailmap.geometry import GridFrame, Pose2D
    from retailmap.maps import OccupancyGrid
    from retailmap.sim.store import place_obstacle

    res, n = 0.05, 80  # a 4 m x 4 m room, walls 0.1 m
    data = np.zeros((n, n), np.int8)
    data[:2, :] = data[-2:, :] = data[:, :2] = data[:, -2:] = 100
    grid = OccupancyGrid(data, GridFrame(res, Pose2D(0.0, 0.0, 0.0), n, n))
    p = preset("model")
    free = cv2.distanceTransform((~grid.occupied).astype(np.uint8), cv2.DIST_L2, 5) * res > p.robot_radius_m
    rows, cols = np.nonzero(free)
    xy = grid.frame.cell_to_world(rows, cols)
    dock = xy[np.argmin(np.hypot(xy[:, 0], xy[:, 1]))]
    keep = p.obstacle_size_m / np.sqrt(2) + p.obstacle_clearance_m + 2 * p.robot_radius_m
    for seed in range(200):
        ob = place_obstacle(grid, p, np.random.default_rng(seed))
        assert np.hypot(*(np.asarray(ob.center) - dock)) >= keep - 2 * res, (seed, ob.center, dock)
