"""The side-camera renderer: products where the truth says, gaps, glass, the box, clipping, distortion, streaming."""

from __future__ import annotations

import dataclasses
import math

import cv2
import numpy as np
import pytest

from retailmap.camera import CameraModel, pixel_rays, project_points
from retailmap.errors import ConfigError
from retailmap.geometry import Pose2D
from retailmap.sim import Face, Placement, Store, generate_store, preset, render_packaging
from retailmap.sim.atlas import BACK_PANEL
from retailmap.sim.render import FrameRenderer, motion_from_poses, render_run
from retailmap.sim.render_params import RenderParams

OFFSET_M = 0.61


@pytest.fixture(scope="module")
def store() -> Store:
    return generate_store(preset("model"), 0)


@pytest.fixture(scope="module")
def renderer(store: Store) -> FrameRenderer:
    return FrameRenderer(store)


def facing(face: Face, along_m: float, offset_m: float = OFFSET_M) -> Pose2D:
    """Robot pose driving along ``face`` with the camera ``offset_m`` in front of ``along_m``."""
    p = face.point(along_m) - offset_m * face.normal
    return Pose2D(float(p[0]), float(p[1]), face.heading)


def ncc(a: np.ndarray, b: np.ndarray) -> float:
    x, y = a.astype(np.float64).ravel(), b.astype(np.float64).ravel()
    x, y = x - x.mean(), y - y.mean()
    return float(x @ y / math.sqrt((x @ x) * (y @ y) + 1e-12))


def warped_template(store: Store, product_id: str, quad_px: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """The product's catalog-resolution art warped onto the projected quad (TL, TR, BR, BL) of a frame."""
    prod = next(p for p in store.catalog.catalog.products if p.id == product_id)
    art = render_packaging(store.catalog.design(product_id), prod.width_m, prod.height_m, 600.0)
    h, w = art.shape[:2]
    src = np.float32([[-0.5, -0.5], [w - 0.5, -0.5], [w - 0.5, h - 0.5], [-0.5, h - 0.5]])
    hom = cv2.getPerspectiveTransform(src, quad_px.astype(np.float32))
    return np.asarray(cv2.warpPerspective(art, hom, size, flags=cv2.INTER_AREA))


def quad_mask(quad_px: np.ndarray, shape: tuple[int, int], erode: int = 3) -> np.ndarray:
    mask = np.zeros(shape, np.uint8)
    cv2.fillConvexPoly(mask, np.round(quad_px).astype(np.int32), 1)
    return cv2.erode(mask, np.ones((2 * erode + 1, 2 * erode + 1), np.uint8)).astype(bool)


def product_view(store: Store, pl: Placement) -> tuple[Pose2D, np.ndarray]:
    face = store.faces[pl.side_id]
    pose = facing(face, (pl.start_m + pl.end_m) / 2)
    corners = face.texture_quad(pl.start_m, pl.end_m, pl.z_min_m, pl.z_max_m)
    return pose, corners


def is_under_glass(store: Store, pl: Placement) -> bool:
    return any(g.side_id == pl.side_id and g.start_m <= pl.start_m <= g.end_m for g in store.glass)


def test_products_appear_where_the_truth_places_them(store: Store, renderer: FrameRenderer) -> None:
    """Pixels inside a placed product's projected corners correlate with its packaging, not with another brand's."""
    rng = np.random.default_rng(3)
    bare = [p for p in store.placements if not is_under_glass(store, p)]
    checked = 0
    for k in rng.permutation(len(bare))[:8]:
        pl = bare[int(k)]
        pose, corners = product_view(store, pl)
        px, vis = project_points(renderer.camera, pose, corners)
        assert vis.all()
        frame = renderer.render_geometry(pose).image
        gray = cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY)
        mask = quad_mask(px, gray.shape)
        same = cv2.cvtColor(warped_template(store, pl.product_id, px, (640, 480)), cv2.COLOR_BGR2GRAY)
        brand = store.catalog.design(pl.product_id).brand.name
        other = next(p for p in store.placements if store.catalog.design(p.product_id).brand.name != brand)
        diff = cv2.cvtColor(warped_template(store, other.product_id, px, (640, 480)), cv2.COLOR_BGR2GRAY)
        good, bad = ncc(gray[mask], same[mask]), ncc(gray[mask], diff[mask])
        assert good > 0.8, (pl, good)
        assert bad < good - 0.3, (pl, good, bad)
        checked += 1
    assert checked == 8


def test_product_pixels_match_art_colour(store: Store, renderer: FrameRenderer) -> None:
    """The mean colour inside a product's quad is its packaging's mean colour (within shading and grain)."""
    pl = next(p for p in store.placements if p.level == 1 and not is_under_glass(store, p))
    pose, corners = product_view(store, pl)
    px, _ = project_points(renderer.camera, pose, corners)
    frame = renderer.render_geometry(pose).image
    art = warped_template(store, pl.product_id, px, (640, 480))
    mask = quad_mask(px, frame.shape[:2])
    assert np.abs(frame[mask].mean(axis=0) - art[mask].mean(axis=0)).max() < 20


def test_gap_shows_the_dark_back_panel(store: Store, renderer: FrameRenderer) -> None:
    """A gap's region (above the shelf, below the shadow) is the dark back panel, far darker than products."""
    gap = max((g for g in store.gaps if g.level == 0), key=lambda g: g.end_m - g.start_m)
    face = store.faces[gap.side_id]
    z0 = store.params.shelf_levels[gap.level][0]
    pose = facing(face, (gap.start_m + gap.end_m) / 2)
    corners = face.texture_quad(gap.start_m + 0.01, gap.end_m - 0.01, z0 + 0.01, z0 + 0.12)
    px, vis = project_points(renderer.camera, pose, corners)
    assert vis.all()
    frame = renderer.render_geometry(pose).image
    region = frame[quad_mask(px, frame.shape[:2], erode=1)]
    assert region.size > 0
    assert np.abs(np.median(region, axis=0) - np.array(BACK_PANEL)).max() < 12
    assert region.mean() < 70


def test_glass_adds_reflections_but_products_still_correlate(store: Store) -> None:
    """Under glass, a product differs from its reflection-free render yet still correlates with its packaging."""
    pane = store.glass[0]
    pl = next(p for p in store.placements if p.side_id == pane.side_id and pane.start_m <= p.start_m <= pane.end_m)
    pose, corners = product_view(store, pl)
    clear = FrameRenderer(store, params=RenderParams(reflection_strength=0.0))
    glossy = FrameRenderer(store)
    px, _ = project_points(glossy.camera, pose, corners)
    a, b = clear.render_geometry(pose).image, glossy.render_geometry(pose).image
    mask = quad_mask(px, a.shape[:2])
    assert np.abs(a[mask].astype(int) - b[mask].astype(int)).mean() > 8
    assert (b[mask].astype(int) >= a[mask].astype(int) - 1).all()  # reflections only add light
    gray = cv2.cvtColor(b, cv2.COLOR_BGR2GRAY)
    tmpl = cv2.cvtColor(warped_template(store, pl.product_id, px, (640, 480)), cv2.COLOR_BGR2GRAY)
    assert ncc(gray[mask], tmpl[mask]) > 0.6
    bare = next(p for p in store.placements if not is_under_glass(store, p))
    pose2, _ = product_view(store, bare)
    assert np.array_equal(clear.render_geometry(pose2).image, glossy.render_geometry(pose2).image)


def test_obstacle_occludes_the_shelf_behind_it(store: Store, renderer: FrameRenderer) -> None:
    """Looking at the box with a shelf behind it, the box's pixels are nearer and differ from the box-free view."""
    ob = store.obstacle
    assert ob is not None
    cx, cy = ob.center
    pose = Pose2D(cx, cy + 0.8, 0.0)  # heading +x: the camera looks -y, at the box and face 12 beyond it
    with_box = renderer.render_geometry(pose)
    without = FrameRenderer(dataclasses.replace(store, obstacle=None)).render_geometry(pose)
    centre = np.array([[cx, cy + ob.size_m / 2, 0.8 * ob.height_m]])
    px, _ = project_points(renderer.camera, pose, centre)
    r, c = round(px[0, 1]), round(px[0, 0])
    near = 1.0 / with_box.inv_depth[r, c]
    assert abs(near - (0.8 - ob.size_m / 2)) < 0.1
    assert 1.0 / without.inv_depth[r, c] > 1.2
    patch = np.s_[r - 5 : r + 5, c - 5 : c + 5]
    assert np.abs(with_box.image[patch].astype(int) - without.image[patch]).mean() > 20
    assert 12 in with_box.faces  # the shelf is still seen above the box


def test_pose_facing_away_renders_no_shelf(store: Store, renderer: FrameRenderer) -> None:
    """Facing the bare right wall from close by, no shelf face is drawn and the depth is the wall's."""
    x_wall = store.params.floor_width_m - store.params.wall_thickness_m
    pose = Pose2D(x_wall - 0.6, 4.0, math.pi / 2)  # heading +y: the camera looks +x at the wall
    out = renderer.render_geometry(pose)
    assert out.faces == ()
    assert abs(1.0 / out.inv_depth[240, 320] - 0.6) < 1e-3
    assert (out.inv_depth > 0).all()  # walls, floor and ceiling close the room


def test_render_matches_a_ray_cast_even_when_a_face_reaches_behind_the_camera(
    store: Store, renderer: FrameRenderer
) -> None:
    """Pixels hitting a face equal the atlas texel at the ray's hit point, also for a face partly behind the camera."""
    face = store.faces[6]
    atlas = renderer.scene.atlas.build(face)
    top = renderer.params.unit_top_m
    ppm_x = atlas.shape[1] / face.length_m
    # looking obliquely along the face from close to its start: much of the face plane lies behind the camera
    p = face.point(1.0) - 0.3 * face.normal
    for pose in (facing(face, 1.3), Pose2D(float(p[0]), float(p[1]), face.heading + math.radians(50))):
        out = renderer.render_geometry(pose)
        assert face.id in out.faces
        vv, uu = np.mgrid[5:475:7, 5:635:7]
        pix = np.stack([uu.ravel(), vv.ravel()], axis=1).astype(np.float64)
        origin, dirs = pixel_rays(renderer.camera, pose, pix)
        n3 = np.array([*face.normal, 0.0])
        s = ((np.array([*face.face_start, 0.0]) - origin) @ n3) / (dirs @ n3)
        hit = origin + s[:, None] * dirs
        along = (hit[:, :2] - face.face_start) @ face.direction
        rot, _ = renderer.camera.optical_in_map(pose)
        depth = s * (dirs @ rot[:, 2])
        seen = out.inv_depth[pix[:, 1].astype(int), pix[:, 0].astype(int)]
        on = (s > 0) & (along > 0.01) & (along < face.length_m - 0.01) & (hit[:, 2] > 0.01) & (hit[:, 2] < top - 0.01)
        on &= np.abs(seen * depth - 1) < 1e-3  # the face is what this pixel shows
        assert on.sum() > 200
        cols = np.clip(np.round((face.length_m - along[on]) * ppm_x - 0.5), 0, atlas.shape[1] - 1).astype(int)
        rows = np.clip(np.round((top - hit[on, 2]) * renderer.params.px_per_m - 0.5), 0, atlas.shape[0] - 1)
        expected = atlas[rows.astype(int), cols].astype(int)
        got = out.image[pix[on, 1].astype(int), pix[on, 0].astype(int)].astype(int)
        assert np.median(np.abs(expected - got)) < 12
        assert (s[on] > 0).all()


def test_distorted_camera_draws_points_where_project_points_puts_them(store: Store) -> None:
    """With plumb_bob distortion, the frame at ``project_points(X)`` shows what the pinhole frame shows for ``X``."""
    pinhole = FrameRenderer(store)
    dist_cam = dataclasses.replace(CameraModel(), distortion=(-0.25, 0.08, 0.001, -0.001, 0.0))
    distorted = FrameRenderer(store, dist_cam)
    face = store.faces[0]
    pose = facing(face, 1.8)
    a, b = pinhole.render_geometry(pose).image, distorted.render_geometry(pose).image
    grid = np.stack(np.meshgrid(np.linspace(1.5, 2.1, 25), np.linspace(0.22, 0.70, 20)), -1).reshape(-1, 2)
    pts = np.column_stack([face.point(grid[:, 0]), grid[:, 1]])
    pa, va = project_points(pinhole.camera, pose, pts)
    pb, vb = project_points(dist_cam, pose, pts)
    ok = va & vb
    assert ok.sum() > 300
    ca = a[np.round(pa[ok, 1]).astype(int), np.round(pa[ok, 0]).astype(int)].astype(int)
    cb = b[np.round(pb[ok, 1]).astype(int), np.round(pb[ok, 0]).astype(int)].astype(int)
    assert np.median(np.abs(ca - cb)) < 10
    assert not np.array_equal(a, b)


def test_same_pose_and_seed_give_the_same_frame(store: Store, renderer: FrameRenderer) -> None:
    """Determinism: same store, pose and seed give identical frames, across renderers; another seed differs."""
    pose = facing(store.faces[8], 1.0)
    one = renderer.render(pose, 7, speed_mps=0.5, yaw_rate=0.1)
    two = FrameRenderer(store).render(pose, 7, speed_mps=0.5, yaw_rate=0.1)
    assert one.shape == (480, 640, 3) and one.dtype == np.uint8
    assert np.array_equal(one, two)
    assert not np.array_equal(one, renderer.render(pose, 8, speed_mps=0.5, yaw_rate=0.1))


def test_frames_do_not_depend_on_what_was_rendered_before(store: Store) -> None:
    """With a one-face atlas cache (constant rebuilds), a pose renders the same before and after other poses."""
    small = FrameRenderer(store, params=RenderParams(atlas_cache_faces=1))
    corner = store.faces[6].face_end
    poses = [facing(store.faces[6], 1.3), Pose2D(float(corner[0]) - 0.5, float(corner[1]) - 0.5, -math.pi / 4)]
    first = [small.render_geometry(p).image for p in poses]
    for f in store.faces[::3]:
        small.render_geometry(facing(f, f.length_m / 2, 1.5))
    assert all(np.array_equal(a, small.render_geometry(p).image) for a, p in zip(first, poses, strict=True))
    fresh = FrameRenderer(store)
    assert all(np.array_equal(a, fresh.render_geometry(p).image) for a, p in zip(first, poses, strict=True))


def test_render_params_validate_and_load_from_a_table() -> None:
    """RenderParams rejects bad values and loads overrides from a TOML-like table."""
    from retailmap.config import params_from_table

    assert params_from_table(RenderParams, {"px_per_m": 700.0}).px_per_m == 700.0
    for bad in ({"px_per_m": 0}, {"far_level": 0}, {"glass_tint": 1.0}, {"ceiling_m": 0.5}):
        with pytest.raises(ConfigError):
            params_from_table(RenderParams, bad)


def test_render_run_streams_indexed_stamped_frames(store: Store) -> None:
    """``render_run`` yields Frame(index, stamp, image) in order, reproducibly for a seed, and reports progress."""
    face = store.faces[0]
    poses = np.array([facing(face, a) for a in (0.5, 0.625, 0.75)])
    stamps = np.array([10.0, 10.25, 10.5])
    seen: list[tuple[int, int]] = []
    frames = list(render_run(store, CameraModel(), poses, stamps, 4, progress=lambda d, t: seen.append((d, t))))
    assert [f.index for f in frames] == [0, 1, 2]
    assert [f.stamp for f in frames] == [10.0, 10.25, 10.5]
    assert seen == [(1, 3), (2, 3), (3, 3)]
    again = list(render_run(store, CameraModel(), poses, stamps, 4))
    assert all(np.array_equal(a.image, b.image) for a, b in zip(frames, again, strict=True))
    with pytest.raises(ConfigError):
        next(render_run(store, CameraModel(), poses, stamps[:2]))


def test_motion_from_poses_on_a_circle() -> None:
    """Speed and yaw rate differentiated from poses on a circle of radius 2 m at 0.5 m/s: 0.5 m/s and 0.25 rad/s."""
    t = np.linspace(0, 4, 41)
    ang = 0.25 * t
    poses = np.column_stack([2 * np.sin(ang), -2 * np.cos(ang), ang])
    v, w = motion_from_poses(poses, t)
    assert np.allclose(v[1:-1], 0.5, atol=1e-3)
    assert np.allclose(w, 0.25)


def test_unit_top_below_the_shelves_is_rejected(store: Store) -> None:
    """A unit top below the highest shelf level cannot be drawn: ConfigError."""
    with pytest.raises(ConfigError):
        FrameRenderer(store, params=RenderParams(unit_top_m=0.5))
