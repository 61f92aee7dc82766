"""The CCTV image effects, one function each (numpy and OpenCV only; RGB only, never labels).

In the order light takes through a camera (:class:`synthgen.render.cameras.cctv.CctvCamera`
applies them): vignetting, auto-exposure, sensor noise, white balance, sRGB encoding,
and resampling to a smaller stream and back.  The lens is
:mod:`synthgen.render.cameras.lens`, compression :mod:`synthgen.render.cameras.compression`.
"""

from __future__ import annotations

import math

import numpy as np

#: Rec. 709 luminance weights of linear RGB.
LUMA = np.array([0.2126, 0.7152, 0.0722], dtype=np.float32)
#: Auto-exposure gain limits, log2.
EXPOSURE_LIMITS = (-3.0, 4.0)
#: White-balance gain limits, natural log.
WB_LIMIT = math.log(2.0)

_DECODE = np.where(np.arange(256) / 255.0 <= 0.04045, np.arange(256) / 255.0 / 12.92,
                   ((np.arange(256) / 255.0 + 0.055) / 1.055) ** 2.4).astype(np.float32)
_LEVELS = 4096
_ENCODE = np.round(255.0 * np.where(np.linspace(0, 1, _LEVELS + 1) <= 0.0031308,
                                    np.linspace(0, 1, _LEVELS + 1) * 12.92,
                                    1.055 * np.linspace(0, 1, _LEVELS + 1) ** (1 / 2.4) - 0.055)).astype(np.uint8)


def srgb_to_linear(rgb: np.ndarray) -> np.ndarray:
    """(..., 3) uint8 sRGB -> float32 linear light in [0, 1]."""
    return _DECODE[np.asarray(rgb, dtype=np.uint8)]


def linear_to_srgb(linear: np.ndarray) -> np.ndarray:
    """float linear light (clipped to [0, 1]) -> uint8 sRGB (4096-level table)."""
    idx = np.clip(np.asarray(linear, dtype=np.float32) * _LEVELS + 0.5, 0, _LEVELS).astype(np.intp)
    return _ENCODE[idx]


def vignetting_map(width: int, height: int, K: np.ndarray, strength: float) -> np.ndarray:
    """(H, W) float32 light falloff ``1 - strength * (r / r_corner)^2`` about the principal point."""
    u, v = np.meshgrid(np.arange(width, dtype=np.float64), np.arange(height, dtype=np.float64))
    r2 = ((u - K[0, 2]) ** 2 + (v - K[1, 2]) ** 2) / (width * width / 4.0 + height * height / 4.0)
    return (1.0 - strength * r2).astype(np.float32)


def mean_luminance(linear: np.ndarray) -> float:
    """Mean Rec. 709 luminance of (H, W, 3) linear RGB (what the auto-exposure meters)."""
    return float(np.asarray(linear, dtype=np.float32).reshape(-1, 3).mean(axis=0) @ LUMA)


def auto_exposure(previous: float | None, meter: float, target: float, speed: float) -> float:
    """The next exposure, log2 gain: a share ``speed`` of the way to ``target / meter``.

    ``previous`` None (a sequence's first frame) starts converged.  Limited to
    :data:`EXPOSURE_LIMITS`.
    """
    goal = float(np.clip(math.log2(target / max(meter, 1e-5)), *EXPOSURE_LIMITS))
    return goal if previous is None else float(previous + speed * (goal - previous))


def white_balance(previous: tuple[float, float] | None, means: np.ndarray, strength: float, tint: float,
                  speed: float) -> tuple[float, float]:
    """The next white balance: natural-log gains (red, blue) relative to green.

    Grey world along the warm/cool axis only (as a camera moves along the
    colour temperature of light): the red/blue imbalance of the channel means
    is removed by the share ``strength`` (a camera removes only part of a
    cast, so sodium-lit night frames stay warm), and the camera's ``tint``
    added; a share ``speed`` of the way from ``previous`` (None: start
    converged).  Limited to +-log 2.
    """
    r, _, b = (max(float(m), 1e-6) for m in means)
    warm = 0.5 * math.log(r / b)
    goal = (float(np.clip(-strength * warm + tint, -WB_LIMIT, WB_LIMIT)),
            float(np.clip(strength * warm - tint, -WB_LIMIT, WB_LIMIT)))
    if previous is None:
        return goal
    return (previous[0] + speed * (goal[0] - previous[0]), previous[1] + speed * (goal[1] - previous[1]))


def sensor_noise(linear: np.ndarray, gain: float, full_well_e: float, read_noise_e: float,
                 rng: np.random.Generator) -> np.ndarray:
    """Shot and read noise on (H, W, 3) float32 linear RGB (full scale = 1) at sensor ``gain``.

    A value ``y`` collected ``y * full_well_e / gain`` electrons; Poisson shot
    noise and Gaussian read noise (``read_noise_e`` electrons rms) give, in
    output units, ``sigma^2 = y * gain / full_well_e + (read_noise_e * gain / full_well_e)^2``
    (Gaussian approximation).  The higher the gain (less light), the noisier.
    """
    linear = np.asarray(linear, dtype=np.float32)
    scale = np.float32(gain / full_well_e)
    sigma = np.sqrt(np.maximum(linear, 0.0) * scale + np.float32(read_noise_e * gain / full_well_e) ** 2)
    return linear + sigma * rng.standard_normal(linear.shape, dtype=np.float32)


def downscale(rgb: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """(H, W, 3) uint8 -> ``size`` (width, height) by area averaging (a smaller sensor or stream)."""
    import cv2

    if (rgb.shape[1], rgb.shape[0]) == tuple(size):
        return rgb
    return cv2.resize(rgb, tuple(size), interpolation=cv2.INTER_AREA)


def upscale(rgb: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """(h, w, 3) uint8 -> ``size`` (width, height), bilinear (what a cheap viewer or NVR does)."""
    import cv2

    if (rgb.shape[1], rgb.shape[0]) == tuple(size):
        return rgb
    return cv2.resize(rgb, tuple(size), interpolation=cv2.INTER_LINEAR)


