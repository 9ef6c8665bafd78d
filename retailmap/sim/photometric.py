"""Photometric realism of the simulated camera: exposure drift, vignetting, motion blur, sensor noise, JPEG.

Notes
-----
Applied in the order light takes: exposure gain and vignetting scale the irradiance, motion blur integrates it
over the exposure time, the sensor adds noise, the camera compresses the frame.

- **Exposure**: auto-exposure hunts slowly; its log gain is a mean-reverting random walk (AR(1)),
  ``log g_{k+1} = (1 - r) log g_k + s e_k`` with ``e_k ~ N(0, 1)`` per frame (:func:`exposure_walk`).
- **Vignetting**: brightness falls off as ``1 - a rho^2`` with ``rho`` the distance from the image centre over the
  half-diagonal.
- **Motion blur**: for a side-facing camera driving forward at ``v`` past a shelf at depth ``d`` while turning at
  ``omega`` (CCW positive), the image moves along image x at ``f (v / d + omega)`` pixels per second (translation
  and rotation both sweep the scene toward +x; orbiting a corner at ``omega = -v / d`` keeps the centre still).
  Over the exposure time ``T`` this is a linear box kernel of length ``L = |f (v / d + omega)| T`` pixels along x.
- **Noise**: Gaussian with variance ``sigma_read^2 + k_shot^2 I`` (read noise plus a shot-noise term growing with
  the intensity ``I`` in 8-bit units).
  Drawing fresh normals costs more than the rest of the frame's effects together, so each frame reads its
  samples from a fixed bank of ``NOISE_BANK`` frames' worth of N(0, 1) samples at an offset (and sign) drawn
  from ``rng``: still Gaussian per pixel and independent between neighbours, reproducible, and different from
  frame to frame.
- **JPEG**: encode and decode at the camera's quality.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from functools import lru_cache

import cv2
import numpy as np
import numpy.typing as npt

from ..camera import DEFAULT_HFOV
from ..config import check

Image = npt.NDArray[np.uint8]
#: The noise bank holds this many frames' worth of samples.
NOISE_BANK = 4


@dataclass(frozen=True, slots=True)
class PhotometricParams:
    """Camera effects (see the module notes).

    Attributes
    ----------
    exposure_s
        Exposure time (s): sets the motion blur length.
    gain_step, gain_revert, gain_limits
        Per-frame log-gain step sigma, mean reversion fraction per frame, and the ``(min, max)`` gain.
    vignetting
        Brightness lost at the image corners (fraction).
    read_noise, shot_noise
        Sensor noise: read noise sigma (8-bit units) and shot-noise coefficient (sigma ``= k sqrt(I)``).
    jpeg_quality
        JPEG quality 1-100; 0 turns compression off.
    blur_depth_m
        Depth assumed for the blur when the caller does not give the scene's depth (the paper's 2 ft offset).
    """

    exposure_s: float = 0.008
    gain_step: float = 0.015
    gain_revert: float = 0.05
    gain_limits: tuple[float, float] = (0.7, 1.35)
    vignetting: float = 0.18
    read_noise: float = 2.0
    shot_noise: float = 0.25
    jpeg_quality: int = 85
    blur_depth_m: float = 0.61

    def __post_init__(self) -> None:
        object.__setattr__(self, "gain_limits", tuple(self.gain_limits))
        check(self.exposure_s >= 0, f"exposure_s must be >= 0, got {self.exposure_s}")
        check(self.gain_step >= 0 and 0 <= self.gain_revert <= 1, "gain_step must be >= 0, gain_revert in [0, 1]")
        lo, hi = self.gain_limits
        check(0 < lo <= 1 <= hi, f"gain_limits must satisfy 0 < min <= 1 <= max, got {self.gain_limits}")
        check(0 <= self.vignetting < 1, f"vignetting must be in [0, 1), got {self.vignetting}")
        check(self.read_noise >= 0 and self.shot_noise >= 0, "noise levels must be >= 0")
        check(0 <= self.jpeg_quality <= 100, f"jpeg_quality must be in 0-100, got {self.jpeg_quality}")
        check(self.blur_depth_m > 0, f"blur_depth_m must be positive, got {self.blur_depth_m}")


def exposure_walk(params: PhotometricParams, rng: np.random.Generator | int | None = None) -> Iterator[float]:
    """Endless per-frame exposure gains: a mean-reverting random walk of the log gain, starting at 1."""
    gen = np.random.default_rng(rng)
    lo, hi = math.log(params.gain_limits[0]), math.log(params.gain_limits[1])
    log_g = 0.0
    while True:
        yield math.exp(log_g)
        log_g = min(hi, max(lo, (1.0 - params.gain_revert) * log_g + params.gain_step * float(gen.standard_normal())))


@lru_cache(maxsize=8)
def _vignette(height: int, width: int, strength: float) -> npt.NDArray[np.float32]:
    yy, xx = np.mgrid[0:height, 0:width].astype(np.float32)
    cy, cx = (height - 1) / 2, (width - 1) / 2
    rho2 = ((xx - cx) ** 2 + (yy - cy) ** 2) / (cx**2 + cy**2)
    out = np.asarray((1.0 - strength * rho2)[..., None], dtype=np.float32)
    out.setflags(write=False)
    return out


@lru_cache(maxsize=4)
def _noise_bank(size: int) -> npt.NDArray[np.float32]:
    bank = np.random.default_rng(0x5EED).standard_normal(NOISE_BANK * size, dtype=np.float32)
    bank.setflags(write=False)
    return bank


def sensor_noise(shape: tuple[int, ...], rng: np.random.Generator) -> npt.NDArray[np.float32]:
    """``shape`` standard normal samples: a random window (and sign) of the fixed bank (see the module notes)."""
    size = math.prod(shape)
    bank = _noise_bank(size)
    start = int(rng.integers(0, len(bank) - size + 1))
    sign = np.float32(1.0 if rng.random() < 0.5 else -1.0)
    return np.asarray(sign * bank[start : start + size].reshape(shape), dtype=np.float32)


def blur_length_px(speed_mps: float, yaw_rate: float, focal_px: float, depth_m: float, exposure_s: float) -> float:
    """Motion blur length along image x (pixels): ``|f (v / d + omega)| T`` (see the module notes)."""
    return abs(focal_px * (speed_mps / depth_m + yaw_rate)) * exposure_s


def motion_blur(image: npt.NDArray[np.float32], length_px: float) -> npt.NDArray[np.float32]:
    """Box blur along image x over ``length_px`` pixels (fractional ends weighted); no-op below half a pixel."""
    if length_px < 0.5:
        return image
    n = math.ceil(length_px)
    n += 1 - n % 2  # odd taps, centred
    kernel = np.ones(n, np.float32)
    if n > 2:  # n - 2 full taps and two partial ones: the weights sum to length_px
        kernel[0] = kernel[-1] = (length_px - (n - 2)) / 2
    kernel /= kernel.sum()
    return np.asarray(cv2.filter2D(image, -1, kernel[None, :], borderType=cv2.BORDER_REFLECT), dtype=np.float32)


def apply_photometric(
    image: Image,
    rng: np.random.Generator | int | None,
    speed_mps: float,
    yaw_rate: float,
    params: PhotometricParams,
    *,
    focal_px: float | None = None,
    depth_m: float | None = None,
    gain: float = 1.0,
) -> Image:
    """Apply exposure gain, vignetting, motion blur, sensor noise and JPEG compression to a frame.

    Parameters
    ----------
    image
        ``(H, W, 3) uint8`` BGR frame as the optics deliver it.
    rng
        Seed or generator of the noise (same seed, same output).
    speed_mps, yaw_rate
        Robot speed (m/s) and yaw rate (rad/s, CCW positive) during the exposure.
    params
        The effects.
    focal_px
        Horizontal focal length (pixels); default that of a 60 deg camera of this width.
    depth_m
        Depth of the scene at the image centre (m); default ``params.blur_depth_m``.
    gain
        Exposure gain of this frame (see :func:`exposure_walk`).

    Returns
    -------
    numpy.ndarray
        ``(H, W, 3) uint8`` BGR frame.
    """
    gen = np.random.default_rng(rng)
    h, w = image.shape[:2]
    f = focal_px if focal_px is not None else (w / 2) / math.tan(DEFAULT_HFOV / 2)
    d = depth_m if depth_m is not None else params.blur_depth_m
    img = image.astype(np.float32) * np.float32(gain)
    if params.vignetting > 0:
        img *= _vignette(h, w, params.vignetting)
    img = motion_blur(img, blur_length_px(speed_mps, yaw_rate, f, d, params.exposure_s))
    np.clip(img, 0.0, 255.0, out=img)
    if params.read_noise > 0 or params.shot_noise > 0:
        sigma = np.sqrt(params.read_noise**2 + params.shot_noise**2 * img)
        img += sigma * sensor_noise(img.shape, gen)
    out = np.clip(img + 0.5, 0.0, 255.0).astype(np.uint8)
    if params.jpeg_quality > 0:
        ok, buf = cv2.imencode(".jpg", out, [cv2.IMWRITE_JPEG_QUALITY, params.jpeg_quality])
        if ok:
            out = np.asarray(cv2.imdecode(buf, cv2.IMREAD_COLOR), dtype=np.uint8)
    return np.asarray(out, dtype=np.uint8)
