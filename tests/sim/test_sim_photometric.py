"""Photometric effects: noise statistics, motion blur along x growing with speed, JPEG, exposure walk."""

from __future__ import annotations

import itertools
import math

import cv2
import numpy as np
import pytest

from retailmap.errors import ConfigError
from retailmap.sim.photometric import (
    PhotometricParams,
    apply_photometric,
    blur_length_px,
    exposure_walk,
    motion_blur,
)

PLAIN = PhotometricParams(vignetting=0.0, read_noise=0.0, shot_noise=0.0, jpeg_quality=0)


def texture(seed: int = 0) -> np.ndarray:
    """A random, detailed test image (blocks of 2 px): plenty of high-frequency energy on both axes."""
    rng = np.random.default_rng(seed)
    small = rng.integers(0, 256, size=(120, 160, 3), dtype=np.uint8)
    return np.asarray(cv2.resize(small, (320, 240), interpolation=cv2.INTER_NEAREST))


def hf_energy(img: np.ndarray, axis: int) -> float:
    g = img.astype(np.float64).mean(axis=2)
    return float((np.diff(g, axis=axis) ** 2).mean())


def test_noise_has_the_stated_mean_and_sigma() -> None:
    """On a flat grey frame, noise is zero-mean with sigma sqrt(read^2 + shot^2 I)."""
    p = PhotometricParams(vignetting=0.0, read_noise=3.0, shot_noise=0.4, jpeg_quality=0)
    flat = np.full((200, 300, 3), 100, np.uint8)
    out = apply_photometric(flat, 1, 0.0, 0.0, p).astype(np.float64)
    assert abs(out.mean() - 100) < 0.1
    assert out.std() == pytest.approx(math.sqrt(9 + 0.16 * 100), rel=0.03)


def test_blur_length_is_proportional_to_speed_and_cancels_when_orbiting() -> None:
    """L = |f (v/d + omega)| T: doubles with speed; zero when orbiting a point at depth d (omega = -v/d)."""
    one = blur_length_px(0.5, 0.0, 554.3, 0.61, 0.008)
    assert one == pytest.approx(554.3 * 0.5 / 0.61 * 0.008)
    assert blur_length_px(1.0, 0.0, 554.3, 0.61, 0.008) == pytest.approx(2 * one)
    assert blur_length_px(0.5, -0.5 / 0.61, 554.3, 0.61, 0.008) == pytest.approx(0.0, abs=1e-12)
    assert blur_length_px(0.0, 0.4, 554.3, 0.61, 0.008) == pytest.approx(554.3 * 0.4 * 0.008)


def test_motion_blur_removes_horizontal_detail_more_with_speed() -> None:
    """High-frequency energy along x falls monotonically with speed; detail along y (horizontal stripes) stays."""
    img = texture()
    p = PhotometricParams(vignetting=0.0, read_noise=0.0, shot_noise=0.0, jpeg_quality=0, exposure_s=0.01)
    ex = []
    for v in (0.0, 0.2, 0.5, 1.0, 1.4):
        out = apply_photometric(img, 0, v, 0.0, p, focal_px=554.3, depth_m=0.61)
        ex.append(hf_energy(out, axis=1))
    assert all(a > b for a, b in itertools.pairwise(ex))
    assert ex[-1] < 0.35 * ex[0]
    stripes = np.ascontiguousarray(np.broadcast_to(img[:, :1], img.shape))
    fast = apply_photometric(stripes, 0, 1.4, 0.0, p, focal_px=554.3, depth_m=0.61)
    assert hf_energy(fast, axis=0) == pytest.approx(hf_energy(stripes, axis=0), rel=0.01)
    assert np.array_equal(apply_photometric(img, 0, 0.0, 0.0, p), img)  # standing still: no blur


def test_blur_kernel_keeps_the_mean() -> None:
    """A blur of fractional length is a normalized kernel: the image mean is unchanged."""
    img = texture().astype(np.float32)
    out = motion_blur(img, 4.3)
    assert float(out.mean()) == pytest.approx(float(img.mean()), rel=1e-3)
    assert motion_blur(img, 0.3) is img


def test_jpeg_quality_trades_size_for_fidelity() -> None:
    """Lower JPEG quality gives a larger error against the input; quality 0 leaves the frame untouched."""
    img = texture()
    errs = []
    for q in (30, 60, 95):
        p = PhotometricParams(vignetting=0.0, read_noise=0.0, shot_noise=0.0, jpeg_quality=q)
        out = apply_photometric(img, 0, 0.0, 0.0, p)
        errs.append(float(np.abs(out.astype(int) - img).mean()))
    assert errs[0] > errs[1] > errs[2] > 0
    sizes = [len(cv2.imencode(".jpg", img, [cv2.IMWRITE_JPEG_QUALITY, q])[1]) for q in (30, 60, 95)]
    assert sizes[0] < sizes[1] < sizes[2]
    assert np.array_equal(apply_photometric(img, 0, 0.0, 0.0, PLAIN), img)


def test_gain_and_vignetting_scale_brightness() -> None:
    """Gain scales the image; vignetting darkens the corners, not the centre."""
    flat = np.full((240, 320, 3), 100, np.uint8)
    bright = apply_photometric(flat, 0, 0.0, 0.0, PLAIN, gain=1.2)
    assert abs(float(bright.mean()) - 120) < 0.6
    vig = apply_photometric(flat, 0, 0.0, 0.0, PhotometricParams(read_noise=0, shot_noise=0, jpeg_quality=0))
    assert vig[120, 160, 0] >= 99 and vig[0, 0, 0] < 90


def test_photometric_is_seeded() -> None:
    """The same seed gives the same output; another seed gives another noise pattern."""
    img = texture()
    p = PhotometricParams()
    assert np.array_equal(apply_photometric(img, 5, 0.5, 0.1, p), apply_photometric(img, 5, 0.5, 0.1, p))
    assert not np.array_equal(apply_photometric(img, 5, 0.5, 0.1, p), apply_photometric(img, 6, 0.5, 0.1, p))


def test_exposure_walk_is_slow_bounded_and_seeded() -> None:
    """Gains start at 1, move by small steps, stay within the limits and repeat for a seed."""
    p = PhotometricParams(gain_step=0.03)
    a = np.array(list(itertools.islice(exposure_walk(p, 3), 2000)))
    b = np.array(list(itertools.islice(exposure_walk(p, 3), 2000)))
    assert a[0] == 1.0
    assert np.array_equal(a, b)
    assert a.min() >= p.gain_limits[0] - 1e-12 and a.max() <= p.gain_limits[1] + 1e-12
    assert np.abs(np.diff(np.log(a))).max() < 6 * p.gain_step + 0.05
    assert a.std() > 0.02  # it does drift


def test_bad_params_are_rejected() -> None:
    """Out-of-range photometric parameters raise ConfigError."""
    with pytest.raises(ConfigError):
        PhotometricParams(jpeg_quality=101)
    with pytest.raises(ConfigError):
        PhotometricParams(gain_limits=(1.1, 1.3))
    with pytest.raises(ConfigError):
        PhotometricParams(vignetting=1.0)
