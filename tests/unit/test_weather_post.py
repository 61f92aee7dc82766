"""Fog and rain on the image (synthgen.backends.weather_post): numpy only, no renderer."""

from __future__ import annotations

import numpy as np
import pytest

from synthgen.backends import weather_post as wp
from synthgen.core.camera import intrinsics
from synthgen.scene.weather import Weather, sample_weather

W, H = 160, 120
K = intrinsics(W, H, 120.0)


def ramp_depth() -> np.ndarray:
    """Planar depth growing from 2 m (bottom) to 100 m, sky in the top rows."""
    depth = np.tile(np.geomspace(100.0, 2.0, H)[:, None], (1, W)).astype(np.float32)
    depth[:15] = np.inf
    return depth


def test_srgb_round_trip_is_exact():
    values = np.arange(256, dtype=np.uint8)
    np.testing.assert_array_equal(wp.linear_to_srgb(wp.srgb_to_linear(values)), values)


def test_ray_range_is_longer_than_planar_depth_off_axis():
    depth = np.full((H, W), 10.0, dtype=np.float32)
    depth[0, 0] = 1e10   # Cycles' no-hit value
    r = wp.ray_range(depth, K)
    assert np.isinf(r[0, 0])
    cy, cx = int(K[1, 2]), int(K[0, 2])
    assert r[cy, cx] == pytest.approx(10.0 * np.sqrt(1 + ((cx - K[0, 2]) / K[0, 0]) ** 2 + ((cy - K[1, 2]) / K[1, 1]) ** 2))
    assert r[H - 1, W - 1] > r[cy, cx] * 1.2


def test_fog_follows_koschmieder_and_sky_becomes_airlight():
    linear = np.full((H, W, 3), 0.2, dtype=np.float32)
    range_m = wp.ray_range(ramp_depth(), K)
    air = np.array([0.6, 0.6, 0.6], dtype=np.float32)
    out = wp.fog(linear, range_m, 0.02, air)
    t = np.exp(-0.02 * range_m)
    finite = np.isfinite(range_m)
    np.testing.assert_allclose(out[finite][:, 0], 0.2 * t[finite] + 0.6 * (1 - t[finite]), rtol=1e-5)
    np.testing.assert_allclose(out[~finite], 0.6, rtol=1e-6)


def test_fog_changes_far_pixels_at_least_twice_as_much_as_near_ones():
    rgb = np.random.default_rng(0).integers(20, 120, (H, W, 3)).astype(np.uint8)
    depth = ramp_depth()
    weather = sample_weather("fog", 7, 0)
    out = wp.apply_weather(rgb, depth, K, weather, 40.0, seed=7)
    change = np.abs(out.astype(float) - rgb).mean(axis=2)
    r = wp.ray_range(depth, K)
    far, near = change[(r > 40) & np.isfinite(r)].mean(), change[r < 15].mean()
    assert far >= 2.0 * near > 0


@pytest.mark.parametrize("kind", ["clear", "overcast"])
def test_clear_and_overcast_leave_the_image_alone(kind):
    rgb = np.random.default_rng(1).integers(0, 255, (H, W, 3)).astype(np.uint8)
    weather = sample_weather(kind, 3, 1)
    assert not wp.needs_weather(weather)
    assert wp.apply_weather(rgb, ramp_depth(), K, weather, 40.0, seed=3) is rgb


def test_rain_streaks_are_deterministic_per_frame_and_hidden_behind_near_surfaces():
    depth = ramp_depth()
    r = wp.ray_range(depth, K)
    a = wp.rain_streaks((H, W), K, r, 0.8, seed=5, key=11)
    np.testing.assert_array_equal(a, wp.rain_streaks((H, W), K, r, 0.8, seed=5, key=11))
    assert not np.array_equal(a, wp.rain_streaks((H, W), K, r, 0.8, seed=5, key=12))   # next frame
    assert 0.0 < a.max() <= 0.8 and (a > 0.02).mean() > 0.01
    # a wall 1 m away hides every layer
    wall = wp.rain_streaks((H, W), K, np.full((H, W), 1.0), 0.8, seed=5, key=11)
    assert wall.max() == 0.0
    # heavier rain: more streaks
    light = wp.rain_streaks((H, W), K, r, 0.2, seed=5, key=11)
    assert (light > 0.02).mean() < (a > 0.02).mean()


def test_rain_streaks_are_slanted_the_same_way_all_sequence():
    r = np.full((H, W), np.inf)

    def slant(key):
        a = wp.rain_streaks((H, W), K, r, 1.0, seed=9, key=key).astype(float)
        gy, gx = np.gradient(a)
        return np.sum(gx * gy)   # sign of the structure tensor's off-diagonal: the streaks' lean

    assert np.sign(slant(1)) == np.sign(slant(2))


def test_rain_changes_rgb_only_where_it_falls_and_keeps_dtype():
    rgb = np.full((H, W, 3), 60, dtype=np.uint8)
    weather = Weather("rain", cloud_cover=1.0, rain_rate=0.7, wetness=0.8, puddles=0.2)
    out = wp.apply_weather(rgb, ramp_depth(), K, weather, 30.0, seed=2, key=3)
    assert out.dtype == np.uint8 and out.shape == rgb.shape
    changed = (out != rgb).any(axis=2)
    assert 0.005 < changed.mean() < 0.5


def test_airlight_darkens_from_day_to_night():
    weather = Weather("fog", cloud_cover=1.0, fog_density=0.02)
    day, dusk, night = (wp.airlight(e, weather).mean() for e in (40.0, 0.0, -15.0))
    assert day > dusk > night > 0


def test_frame_key_depends_on_the_pose():
    a = [np.zeros((4, 3)), np.ones((5, 3))]
    assert wp.frame_key(a) == wp.frame_key([x.copy() for x in a])
    assert wp.frame_key(a) != wp.frame_key([a[0], a[1] + 0.01])
