"""Weather in Cycles: it changes the image only (labels are byte-identical), fog is depth-consistent."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from synthgen.backends import RenderSettings, get_backend
from synthgen.backends.weather_post import ray_range
from synthgen.core.camera import Camera
from synthgen.core.geometry import MeshPart
from synthgen.scene.model import Environment
from synthgen.scene.weather import Weather, sample_weather
from synthgen.testing import bare_scene, box_person, quad

W, H = 64, 48


def scene_parts() -> list[MeshPart]:
    ground = quad([[-150, -150, 0], [150, -150, 0], [150, 150, 0], [-150, 150, 0]], "ground", (0.3, 0.3, 0.3))
    far = quad([[90, -60, 0], [90, 60, 0], [90, 60, 25], [90, -60, 25]], "building", (0.7, 0.6, 0.5))
    return [MeshPart(ground.mesh, "ground", "asphalt"), MeshPart(far.mesh, "building", "facade")]


def render(weather: Weather, elevation: float = 40.0, samples: int = 2):
    camera = Camera(W, H, 70.0, np.array([0.0, 0.0, 3.0]), yaw_deg=0.0, pitch_deg=6.0)
    people = [box_person(7, (8.0, 0.5, 0.9), (0.5, 0.6, 1.8))]
    backend = get_backend("cycles")(RenderSettings(W, H, samples))
    try:
        scene = replace(bare_scene(camera, elevation), seed=3, weather=weather)
        backend.build(scene, Environment(scene_parts(), [], []), people)
        return backend.render(people), camera
    finally:
        backend.close()


@pytest.fixture(scope="module")
def by_kind():
    return {kind: render(sample_weather(kind, 3, 0))[0] for kind in ("clear", "fog", "rain")}


def test_weather_never_changes_depth_instance_or_semantic(by_kind):
    clear = by_kind["clear"]
    for kind in ("fog", "rain"):
        other = by_kind[kind]
        assert other.depth.tobytes() == clear.depth.tobytes(), kind
        assert other.instance.tobytes() == clear.instance.tobytes(), kind
        assert other.semantic.tobytes() == clear.semantic.tobytes(), kind
        assert not np.array_equal(other.rgb, clear.rgb), kind
    assert np.isinf(clear.depth).any() and (clear.instance == 7).any()


def test_fog_attenuates_far_pixels_more_than_near_ones():
    # same cloud deck and lighting; only the air differs
    deck = Weather("overcast", cloud_cover=1.0)
    (plain, camera), (foggy, _) = render(deck), render(replace(deck, kind="fog", fog_density=0.03))
    np.testing.assert_array_equal(plain.depth, foggy.depth)
    change = np.abs(foggy.rgb.astype(float) - plain.rgb).mean(axis=2)
    r = ray_range(plain.depth, camera.K)
    near, far = r < 15, np.isfinite(r) & (r > 40)
    assert near.sum() > 50 and far.sum() > 50
    assert change[far].mean() >= 2.0 * change[near].mean() > 0


def test_rain_is_deterministic_and_wets_the_ground_at_night():
    rain = Weather("rain", cloud_cover=1.0, rain_rate=0.8, wetness=0.9, puddles=0.3)
    a, _ = render(rain, elevation=-15.0, samples=1)
    b, _ = render(rain, elevation=-15.0, samples=1)
    np.testing.assert_array_equal(a.rgb, b.rgb)     # streaks from the seed and the pose
    dry, _ = render(Weather("overcast", cloud_cover=1.0), elevation=-15.0, samples=1)
    assert not np.array_equal(a.rgb, dry.rgb)
    np.testing.assert_array_equal(a.semantic, dry.semantic)


def test_raster_backend_gets_the_same_air_and_keeps_its_labels():
    from synthgen.testing import gl_unavailable

    if gl_unavailable():
        pytest.skip(gl_unavailable())
    camera = Camera(W, H, 70.0, np.array([0.0, 0.0, 3.0]), yaw_deg=0.0, pitch_deg=6.0)
    people = [box_person(7, (8.0, 0.5, 0.9), (0.5, 0.6, 1.8))]
    results = {}
    for kind in ("clear", "fog", "rain"):
        backend = get_backend("raster")(RenderSettings(W, H))
        try:
            scene = replace(bare_scene(camera), seed=3, weather=sample_weather(kind, 3, 0))
            backend.build(scene, Environment(scene_parts(), [], []), people)
            results[kind] = backend.render(people)
        finally:
            backend.close()
    for kind in ("fog", "rain"):
        for name in ("depth", "instance", "semantic"):
            assert getattr(results[kind], name).tobytes() == getattr(results["clear"], name).tobytes(), (kind, name)
        assert not np.array_equal(results[kind].rgb, results["clear"].rgb), kind
