"""Weather on the finished RGB: fog (Koschmieder's law on the rendered depth) and rain streaks.

numpy only (no bpy), so every backend applies the same air to its image: the
Cycles backend to its path-traced RGB (with the depth of the same render), the
raster backend to its preview shading.  Nothing here touches a label pass: the
functions take depth and return only a new RGB.

The image model works in linear light: the 8-bit sRGB image is decoded to
linear display values, the air is added there, and the result is encoded back
(the Cycles image is AgX tone mapped before this, so "linear" is display-linear,
not scene-linear radiance; for the thin fogs and the streaks here the
difference is a slight change of contrast in the bright parts).

Fog
    Each pixel's light travels the range ``r`` (metres along the ray, not planar
    z) through air of extinction coefficient ``beta`` (``Weather.fog_density``):
    ``I = I0 * t + A * (1 - t)`` with ``t = exp(-beta * r)``.  The sky
    (``r = inf``) becomes the airlight ``A`` (:func:`airlight`: the colour of
    the sky's light scattered by the fog at this hour).
Rain
    Thin, slanted, motion-blurred streaks (the drops' fall over a 1/60 s
    exposure), in a few depth layers in front of the camera; a layer is hidden
    behind surfaces nearer than it.  Their density follows ``rain_rate``, their
    slant is drawn once per sequence (the wind) and their positions per frame,
    both from the scene seed and :func:`frame_key` (deterministic, resumable).
"""

from __future__ import annotations

import zlib
from typing import Iterable

import numpy as np

from synthgen.scene.weather import Weather

#: Depth at and above which a pixel counts as sky (Cycles writes 1e10 where nothing is hit).
SKY_DEPTH = 1e9

#: Rain layers: distance from the camera (m), relative streak count, opacity.
RAIN_LAYERS: tuple[tuple[float, float, float], ...] = ((1.5, 0.12, 0.22), (3.0, 0.25, 0.26),
                                                       (6.0, 0.5, 0.24), (12.0, 1.0, 0.18))
#: Streaks per layer weight at rain_rate 1 per 320x240 pixels.
RAIN_STREAKS = 900
#: Fall speed (m/s) times exposure (s): the streak's length in metres.
STREAK_METRES = 9.0 / 60.0


def srgb_to_linear(rgb: np.ndarray) -> np.ndarray:
    """uint8 sRGB (or floats 0..1) to float32 linear 0..1."""
    c = np.asarray(rgb, dtype=np.float32)
    if np.asarray(rgb).dtype == np.uint8:
        c = c / 255.0
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4).astype(np.float32)


def linear_to_srgb(linear: np.ndarray) -> np.ndarray:
    """float linear 0..1 (clipped) to uint8 sRGB, rounded."""
    c = np.clip(np.asarray(linear, dtype=np.float32), 0.0, 1.0)
    c = np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1.0 / 2.4) - 0.055)
    return np.clip(np.rint(c * 255.0), 0, 255).astype(np.uint8)


def ray_range(depth: np.ndarray, K: np.ndarray) -> np.ndarray:
    """Distance along each pixel's ray (metres) from planar depth; sky (inf or >= 1e9) is inf."""
    depth = np.asarray(depth, dtype=np.float64)
    h, w = depth.shape
    x = (np.arange(w) - K[0, 2]) / K[0, 0]
    y = (np.arange(h) - K[1, 2]) / K[1, 1]
    stretch = np.sqrt(1.0 + x[None, :] ** 2 + y[:, None] ** 2)
    sky = ~np.isfinite(depth) | (depth >= SKY_DEPTH)
    return np.where(sky, np.inf, depth * stretch)


def airlight(sun_elevation: float, weather: Weather) -> np.ndarray:
    """(3,) linear display colour of the fog's scattered light at this sun elevation.

    Day: a bright neutral grey; twilight: darker and blue; night: the orange-grey of
    light pollution (the CCTV exposure already brightens night frames).  Rain clouds
    make it darker.
    """
    e = float(sun_elevation)
    day, dusk, night = np.array([0.62, 0.64, 0.66]), np.array([0.16, 0.18, 0.24]), np.array([0.030, 0.024, 0.018])
    if e >= 2.0:
        colour = dusk + (day - dusk) * float(np.clip((e - 2.0) / 10.0, 0.0, 1.0))
    else:
        colour = night + (dusk - night) * float(np.clip((e + 10.0) / 12.0, 0.0, 1.0))
    if weather.rain_rate > 0:
        colour = colour * (1.0 - 0.3 * float(weather.rain_rate))
    return colour.astype(np.float32)


def fog(linear: np.ndarray, range_m: np.ndarray, density: float, air: np.ndarray) -> np.ndarray:
    """Koschmieder: ``linear * t + air * (1 - t)``, ``t = exp(-density * range)`` (sky: t = 0)."""
    if density <= 0:
        return linear
    t = np.exp(-float(density) * np.where(np.isfinite(range_m), range_m, np.inf)).astype(np.float32)[..., None]
    return linear * t + np.asarray(air, dtype=np.float32) * (1.0 - t)


def frame_key(arrays: Iterable[np.ndarray]) -> int:
    """A 32-bit key of one frame's people (their posed vertices), for per-frame random draws.

    The same frame always gives the same key (a resumed render draws the same streaks),
    and frames with moving people differ.
    """
    crc = 0
    for a in arrays:
        crc = zlib.crc32(np.ascontiguousarray(a, dtype=np.float32).data, crc)
    return crc


def _box_blur(image: np.ndarray, radius: int) -> np.ndarray:
    """Mean over a (2r+1)^2 window (edges clamped), by integral images."""
    h, w = image.shape[:2]
    pad = np.pad(image, ((radius + 1, radius), (radius + 1, radius), (0, 0)), mode="edge").astype(np.float64)
    s = pad.cumsum(0).cumsum(1)
    k = 2 * radius + 1
    out = s[k:k + h, k:k + w] - s[:h, k:k + w] - s[k:k + h, :w] + s[:h, :w]
    return (out / (k * k)).astype(np.float32)


def rain_streaks(shape: tuple[int, int], K: np.ndarray, range_m: np.ndarray, rate: float, seed: int,
                 key: int) -> np.ndarray:
    """(H, W) float32 streak opacity 0..1 of one frame's rain (see the module docstring).

    ``seed`` fixes the sequence's wind (the slant), ``key`` the frame's drops.
    """
    h, w = shape
    alpha = np.zeros(h * w, dtype=np.float64)
    if rate <= 0:
        return alpha.reshape(h, w).astype(np.float32)
    wind = np.random.default_rng([int(seed) & 0xFFFFFFFF, 44])
    slant = float(np.clip(wind.normal(0.0, 0.18), -0.45, 0.45))   # dx/dy of the fall in the image
    rng = np.random.default_rng([int(seed) & 0xFFFFFFFF, 43, int(key) & 0xFFFFFFFF])
    focal = float(K[1, 1])
    for distance, weight, opacity in RAIN_LAYERS:
        n = int(round(RAIN_STREAKS * weight * rate * h * w / (320 * 240)))
        if n == 0:
            continue
        length = STREAK_METRES * focal / distance * rng.uniform(0.7, 1.3, n)   # pixels
        x0 = rng.uniform(-0.5 * h * abs(slant), w + 0.5 * h * abs(slant), n)
        y0 = rng.uniform(-length, h, n)
        steps = np.maximum(2, np.ceil(length * 2.0).astype(int))   # samples every half pixel
        idx = np.repeat(np.arange(n), steps)
        t = (np.arange(idx.size) - np.repeat(np.cumsum(steps) - steps, steps)) / np.repeat(steps - 1, steps)
        dy = length[idx] * t
        xs, ys = x0[idx] + slant * dy, y0[idx] + dy
        value = opacity * np.sqrt(np.sin(np.pi * t)) / 2.0   # tapered ends; two samples per pixel
        value = value * rng.uniform(0.5, 1.0, n)[idx]
        layer = np.zeros(h * w, dtype=np.float64)
        fx, fy = np.floor(xs).astype(int), np.floor(ys).astype(int)
        ax, ay = xs - fx, ys - fy
        for ox, oy, wgt in ((0, 0, (1 - ax) * (1 - ay)), (1, 0, ax * (1 - ay)), (0, 1, (1 - ax) * ay), (1, 1, ax * ay)):
            px, py = fx + ox, fy + oy
            ok = (px >= 0) & (px < w) & (py >= 0) & (py < h)
            layer += np.bincount(py[ok] * w + px[ok], weights=(value * wgt)[ok], minlength=h * w)
        layer *= (range_m > distance).ravel()   # hidden behind nearer surfaces
        alpha = alpha + layer * (1.0 - alpha)
    return np.clip(alpha, 0.0, 0.8).reshape(h, w).astype(np.float32)


def apply_weather(rgb: np.ndarray, depth: np.ndarray, K: np.ndarray, weather: Weather, sun_elevation: float,
                  seed: int, key: int = 0) -> np.ndarray:
    """The frame's RGB under ``weather``'s air: fog, then rain streaks (uint8 in, uint8 out).

    ``depth`` is planar camera z (inf or >= 1e9 = sky); ``K`` the intrinsics of the
    image.  Clear and overcast weather (no fog, no rain) return ``rgb`` unchanged.
    """
    if weather.fog_density <= 0 and weather.rain_rate <= 0:
        return rgb
    range_m = ray_range(depth, K)
    linear = srgb_to_linear(rgb)
    air = airlight(sun_elevation, weather)
    linear = fog(linear, range_m, weather.fog_density, air)
    if weather.rain_rate > 0:
        alpha = rain_streaks(linear.shape[:2], K, range_m, weather.rain_rate, seed, key)[..., None]
        # drops refract the light around them: a streak is a brighter, blurred copy of its surroundings
        surround = _box_blur(linear, max(2, linear.shape[0] // 24))
        streak = np.maximum(1.6 * surround + 0.05 * air, 1.2 * air)
        linear = linear * (1.0 - alpha) + streak * alpha
    return linear_to_srgb(linear)


def needs_weather(weather: Weather) -> bool:
    """Whether :func:`apply_weather` changes an image (fog or rain)."""
    return weather.fog_density > 0 or weather.rain_rate > 0
