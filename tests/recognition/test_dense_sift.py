import numpy as np

from retailmap.recognition.dense_sift import colour_features, contrast_mask, dense_sift, describe, grid_positions


def test_grid_shape_and_centring():
    """The mesh has floor((n - 1 - 2b) / step) + 1 points per axis, spaced by step and centred in the image."""
    pos = grid_positions((100, 60), step=5, border=12)
    xs, ys = np.unique(pos[:, 0]), np.unique(pos[:, 1])
    assert len(xs) == (60 - 1 - 24) // 5 + 1 and len(ys) == (100 - 1 - 24) // 5 + 1
    assert len(pos) == len(xs) * len(ys)
    np.testing.assert_allclose(np.diff(xs), 5)
    assert abs((xs[0] - 0) - (59 - xs[-1])) < 1e-4 and abs(ys[0] - (99 - ys[-1])) < 1e-4
    assert xs[0] >= 12 and ys[0] >= 12


def test_blank_margins_are_not_described():
    """On a white image with one textured square, only mesh points near the square survive the contrast mask."""
    rng = np.random.default_rng(0)
    img = np.full((120, 120), 255, np.uint8)
    img[40:80, 40:80] = rng.integers(0, 255, (40, 40))
    pos, desc = dense_sift(img, step=5, patch_px=16, min_contrast=5)
    assert len(pos) > 0
    assert np.all((pos >= 40 - 8) & (pos <= 80 + 8))
    np.testing.assert_allclose(np.linalg.norm(desc, axis=1), 1.0, atol=1e-5)
    all_pos, _ = dense_sift(img, step=5, patch_px=16, min_contrast=0)
    assert len(all_pos) > len(pos)  # without the mask, low-contrast patches near the edge come back


def test_contrast_mask_values():
    """A flat patch has std 0 (masked), a half-black half-white patch has std ~127 (kept)."""
    img = np.zeros((50, 100), np.uint8)
    img[:, 75:] = 255
    m = contrast_mask(img, np.array([[20, 25], [75, 25]], np.float32), 9, 50)
    assert m.tolist() == [False, True]


def test_rootsift_unit_norm_and_colour_dims():
    """RootSIFT descriptors are unit L2 norm; colour adds 8 dims whose scale follows the weight."""
    rng = np.random.default_rng(1)
    img = rng.integers(0, 255, (64, 64, 3)).astype(np.uint8)
    _, d = describe(img, 8, 16, 0, 0.0, root=True)
    np.testing.assert_allclose(np.linalg.norm(d, axis=1), 1.0, atol=1e-5)
    pos, d2 = describe(img, 8, 16, 0, 2.0, root=True)
    assert d2.shape == (len(pos), 136)
    red = np.zeros((32, 32, 3), np.uint8)
    red[:] = (0, 0, 255)
    c = colour_features(red, np.array([[16, 16]], np.float32), 16, 1.0)
    assert c.shape == (1, 8) and c[0, 0] > 0.3  # a* is strongly positive for red


def test_cached_mesh_describes_like_explicit_positions():
    """The mesh path (keypoints made once per image size) gives the descriptors of the same positions passed in,
    on a second frame of that size too (the cached keypoints are not changed by describing)."""
    rng = np.random.default_rng(2)
    for _ in range(2):
        img = rng.integers(0, 255, (90, 70)).astype(np.uint8)
        img[:, :30] = 128  # a flat stretch the contrast mask drops
        pos, desc = dense_sift(img, step=6, patch_px=24, min_contrast=6, root=True)
        mesh = grid_positions(img.shape, 6, border=12)
        ref_pos, ref_desc = dense_sift(img, step=6, patch_px=24, min_contrast=6, positions=mesh, root=True)
        assert 0 < len(pos) < len(mesh)
        np.testing.assert_array_equal(pos, ref_pos)
        np.testing.assert_array_equal(desc, ref_desc)


def test_frame_contrast_floor_drops_sensor_noise_keeps_texture():
    """At the default frame_min_contrast, a flat patch under the brightest sensor noise (read 2 + shot 0.25
    sqrt(235): sigma 4.3 grey levels, the simulator's camera) is never described, nor texture as weak as the
    noise; texture of three times the noise is."""
    from retailmap.recognition.params import RecognitionParams

    p = RecognitionParams()
    rng = np.random.default_rng(3)
    sigma = float(np.sqrt(2.0**2 + 0.25**2 * 235))
    noise = sigma * rng.standard_normal((240, 320))
    flat = np.clip(235 + noise, 0, 255).astype(np.uint8)
    assert len(dense_sift(flat, p.frame_step_px, p.patch_px, p.frame_min_contrast)[0]) == 0
    cells = np.kron(rng.integers(0, 2, (30, 40)), np.ones((8, 8)))  # 0 / 1 squares: standard deviation 1/2
    for signal, share in ((1.0, (0.0, 0.1)), (3.0, (0.9, 1.0))):
        img = np.clip(180 + 2 * signal * sigma * cells + noise, 0, 255).astype(np.uint8)
        kept = len(dense_sift(img, p.frame_step_px, p.patch_px, p.frame_min_contrast)[0])
        every = len(dense_sift(img, p.frame_step_px, p.patch_px, 0.0)[0])
        assert share[0] <= kept / every <= share[1], (signal, kept, every)
