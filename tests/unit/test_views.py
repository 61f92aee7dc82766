"""``--views N``: several cameras of one scene build, and the CCTV camera distribution."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from synthgen.core.camera import Camera, draw_hfov
from synthgen.core.polygons import sample_in_polygon
from synthgen.errors import UsageError
from synthgen.render.config import RenderConfig
from synthgen.scene.model import Scene, view_seed
from synthgen.scene.presets import load_scene
from synthgen.scene.sampling import choose_camera, sample_scene
from synthgen.scene.views import MIN_AXIS_ANGLE_DEG, MIN_CENTRE_DISTANCE_M, build_views, near_duplicate
from synthgen.tools.camera_stats import CameraStats

OUTDOOR = ("festival_entrance", "plaza", "station_square", "street")


@pytest.fixture(scope="module")
def build():
    preset = load_scene("plaza")[0]["plaza"]
    scene = sample_scene(preset, seed=11, crowd=20, hours=(12.0, 12.0), width=160, height=120)
    return scene, build_views(scene, 4, build=3)


def test_views_share_the_build_and_differ_in_camera(build):
    scene, views = build
    assert [v.view for v in views] == [0, 1, 2, 3] and {v.build for v in views} == {3}
    assert views[0].camera is scene.camera   # view 0 is the camera --views 1 draws
    for v in views:
        assert v.seed == scene.seed and v.people is scene.people and v.frames is scene.frames
        assert v.hour == scene.hour and v.weather == scene.weather
    for i in range(4):
        for j in range(i):
            assert not near_duplicate(views[i].camera, views[j].camera), (i, j)
            assert views[i].camera.to_dict() != views[j].camera.to_dict()


def test_views_are_deterministic_and_keep_given_cameras(build):
    scene, views = build
    again = build_views(scene, 4, build=3)
    assert [v.camera.to_dict() for v in again] == [v.camera.to_dict() for v in views]
    kept = build_views(scene, 4, build=3, cameras={2: views[0].camera}, fresh=False)
    assert kept[2].camera is views[0].camera and kept[1].camera.to_dict() == views[1].camera.to_dict()


def test_one_view_is_the_scene_itself(build):
    scene, _ = build
    assert build_views(scene, 1, build=0) == [scene]
    assert "build" not in scene.to_dict() and "view" not in scene.to_dict()


def test_view_scene_json_round_trips(build):
    _, views = build
    data = views[2].to_dict()
    assert data["build"] == 3 and data["view"] == 2
    back = Scene.from_dict(data)
    assert back.build == 3 and back.view == 2 and back.camera.to_dict() == views[2].camera.to_dict()
    assert back.to_dict() == data


def test_camera_effects_seed_per_view(build):
    scene, views = build
    assert views[0].camera_seed == scene.seed == view_seed(scene.seed, 0)
    assert len({v.camera_seed for v in views}) == 4


def test_near_duplicate_criterion():
    a = Camera(160, 120, 60.0, np.array([0.0, 0.0, 8.0]), 30.0, 20.0, 0.0)
    moved = dataclasses.replace(a, position=np.array([MIN_CENTRE_DISTANCE_M * 0.9, 0.0, 8.0]))
    turned = dataclasses.replace(a, yaw_deg=30.0 + MIN_AXIS_ANGLE_DEG * 1.2)
    far = dataclasses.replace(a, position=np.array([MIN_CENTRE_DISTANCE_M * 1.1, 0.0, 8.0]))
    assert near_duplicate(a, a) and near_duplicate(a, moved)
    assert not near_duplicate(a, turned) and not near_duplicate(a, far)
    assert near_duplicate(a, dataclasses.replace(a, hfov_deg=30.0))   # a zoom of the same view is a duplicate


def test_views_flag_is_validated():
    RenderConfig(views=8).validate()
    for bad in (0, -1, 257):
        with pytest.raises(UsageError, match="--views"):
            RenderConfig(views=bad).validate()
    with pytest.raises(UsageError, match="--views 100 x --frames 1000"):
        RenderConfig(sequences=100000, views=100, frames=1000).validate()
    assert "views" not in RenderConfig().to_dict() and RenderConfig(views=4).to_dict()["views"] == 4


def test_hfov_draw_takes_one_number_and_follows_the_core():
    plain = {"hfov_deg": (20.0, 100.0)}
    a, b = np.random.default_rng(5), np.random.default_rng(5)
    assert draw_hfov(plain, a) == b.uniform(20.0, 100.0)   # no core: the uniform draw it always was
    weighted = {"hfov_deg": (20.0, 100.0), "hfov_core_deg": (30.0, 70.0), "hfov_core_share": 0.65}
    a, b = np.random.default_rng(5), np.random.default_rng(5)
    draw_hfov(weighted, a)
    b.uniform()
    assert a.uniform() == b.uniform()                      # one draw: the stream after it does not shift
    rng = np.random.default_rng(0)
    v = np.array([draw_hfov(weighted, rng) for _ in range(20000)])
    assert 20.0 <= v.min() and v.max() <= 100.0
    assert abs(np.mean((v >= 30) & (v <= 70)) - 0.65) < 0.015
    assert abs(np.mean(v < 30) - 0.35 * 10 / 40) < 0.01


def test_outdoor_presets_span_the_cctv_distribution():
    """64 cameras of the outdoor presets, drawn as a render draws them (no environment: the
    lens and mount height do not depend on it) span HFOV 25-85 deg and heights 3-20 m."""
    stats = CameraStats()
    for k, name in enumerate(OUTDOOR):
        preset = load_scene(name)[0][name]
        cam = preset.camera
        assert cam.hfov_deg == (20.0, 100.0) and cam.hfov_core_deg == (30.0, 70.0)
        assert cam.height_m == (3.0, 25.0) and cam.pitch_deg == (5.0, 65.0)
        rng = np.random.default_rng(k)
        for i in range(16):
            people = sample_in_polygon(np.asarray(cam.target, dtype=float), 30, rng)
            camera = choose_camera(cam, 160, 120, people, [], rng, extent=tuple(preset.ground.size))
            stats.add({"camera": camera.to_dict(), "build": 16 * k + i})
    assert stats.views == 64
    lo, hi = stats.span("hfov_deg")
    assert lo <= 25.0 and hi >= 85.0, (lo, hi)
    lo, hi = stats.span("height_m")
    assert lo <= 3.0 and hi >= 20.0, (lo, hi)
    lo, hi = stats.span("pitch_deg")
    assert hi <= 65.0


def _fake_views_dataset(root, builds: int, views: int):
    import json

    from synthgen.testing import write_fake_dataset

    write_fake_dataset(root, sequences=builds * views, frames=1)
    header = json.loads((root / "dataset.json").read_text())
    header["config"]["views"] = views
    (root / "dataset.json").write_text(json.dumps(header))
    return root


def test_open_dataset_splits_by_build(tmp_path):
    from synthgen import open_dataset

    ds = open_dataset(_fake_views_dataset(tmp_path / "ds", builds=5, views=2))
    assert ds.views == 2 and ds.builds == [0, 1, 2, 3, 4] and ds.build_of(7) == 3
    train, test = ds.split_by_build(0.2, seed=0)
    assert len(test) == 2 and sorted(train + test) == list(range(10))
    assert {s // 2 for s in train}.isdisjoint({s // 2 for s in test})   # both views of a build on one side
    assert ds.split_by_build(0.2, seed=0) == (train, test)
    assert open_dataset(_fake_views_dataset(tmp_path / "one", builds=3, views=1)).builds == [0, 1, 2]


def test_view_scene_json_text_is_write_json(build):
    import json

    from synthgen.dataset import format as fmt
    from synthgen.render.job import _scene_texts

    _, views = build
    texts = _scene_texts(views + [build[0]])
    for view, text in zip(views + [build[0]], texts):
        assert text == json.dumps(view.to_dict(), indent=1, allow_nan=False, default=fmt.json_default) + "\n"
