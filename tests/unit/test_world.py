"""Issue #13, the scene side: the far field, camera mounts, dense crowds, new presets,
``--scene`` mixes and ``--weather`` plumbing."""

from __future__ import annotations

import collections
import dataclasses
from pathlib import Path

import numpy as np
import pytest

from synthgen.assets.props import build_far_field
from synthgen.cli import main
from synthgen.core.camera import MOUNT_DEFAULTS, Camera
from synthgen.errors import UsageError
from synthgen.render.config import RenderConfig
from synthgen.render.job import RenderJob
from synthgen.scene.catalog import INDOOR_MIX_WEIGHT, available_presets, scene_mix
from synthgen.scene.crowd import FreeSpace, place_crowd
from synthgen.scene.model import Scene, build_environment
from synthgen.scene.presets import load_preset, load_scene, parse_preset, pick_preset
from synthgen.scene.sampling import choose_camera, sample_scene
from synthgen.scene.schema import CameraRanges, parse
from synthgen.scene.weather import Weather

OUTDOOR = ("festival_entrance", "plaza", "street", "station_square")


def _hits(origins: np.ndarray, dirs: np.ndarray, vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Distance along each ray to the nearest triangle (inf: no hit); Moller-Trumbore, vectorised."""
    tri = vertices[faces]
    e1, e2 = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    out = np.full(len(dirs), np.inf)
    for i, (o, d) in enumerate(zip(origins, dirs)):
        p = np.cross(d, e2)
        det = np.einsum("ij,ij->i", e1, p)
        ok = np.abs(det) > 1e-12
        inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
        s = o - tri[:, 0]
        u = np.einsum("ij,ij->i", s, p) * inv
        q = np.cross(s, e1)
        v = (q @ d) * inv
        t = np.einsum("ij,ij->i", e2, q) * inv
        hit = ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 1e-6)
        if hit.any():
            out[i] = t[hit].min()
    return out


@pytest.fixture(scope="module")
def far_field():
    preset = load_preset("festival_entrance")
    far = dataclasses.asdict(preset.far_field)
    parts = build_far_field(preset.ground.size, np.random.default_rng([3, 6]), **far)
    return preset, parts


def test_far_field_is_cheap_merged_and_labelled(far_field):
    _, parts = far_field
    keys = [(p.semantic, p.material) for p in parts]
    assert len(keys) == len(set(keys)), "one part per (semantic, material)"
    assert ("ground", "grass") in keys and ("vegetation", "foliage") in keys and ("building", "facade") in keys
    assert sum(len(p.mesh.faces) for p in parts) < 20000
    extent = max(float(np.abs(np.asarray(p.mesh.vertices)[:, :2]).max()) for p in parts)
    assert 2000.0 <= extent <= 3000.0


def test_far_field_gives_finite_depth_beyond_the_roi_and_no_world_edge(far_field):
    """Rays from a low camera at the venue, all round: those just below the horizon hit the
    terrain beyond 200 m (finite, outside the ROI), and no level or descending ray from up to
    12 m escapes past the rim (no visible world edge)."""
    _, parts = far_field
    vertices = np.concatenate([np.asarray(p.mesh.vertices) for p in parts])
    faces, offset = [], 0
    for p in parts:
        faces.append(np.asarray(p.mesh.faces) + offset)
        offset += len(p.mesh.vertices)
    faces = np.concatenate(faces)
    az = np.radians(np.arange(0, 360, 15))
    for height, elevation in ((3.0, -0.3), (3.0, 0.0), (12.0, 0.0), (12.0, -0.02)):
        el = np.radians(elevation)
        dirs = np.stack([np.cos(az) * np.cos(el), np.sin(az) * np.cos(el), np.full(len(az), np.sin(el))], 1)
        origins = np.tile([0.0, 30.0, height], (len(az), 1))
        dist = _hits(origins, dirs, vertices, faces)
        assert np.isfinite(dist).all(), (height, elevation, np.degrees(az[~np.isfinite(dist)]))
        assert (dist > 200.0).all(), (height, elevation, dist.min())
    # looking north, the town skyline stands above the horizon
    el = np.radians(np.linspace(0.2, 1.0, 5))
    dirs = np.stack([np.zeros(5), np.cos(el), np.sin(el)], 1)
    dist = _hits(np.tile([0.0, 30.0, 3.0], (5, 1)), dirs, vertices, faces)
    assert np.isfinite(dist).any() and (dist[np.isfinite(dist)] > 200.0).all()


def test_far_field_continues_the_ground_without_a_seam():
    preset = load_preset("plaza")
    env = build_environment(preset, 5)
    v = np.concatenate([np.asarray(p.mesh.vertices) for p in env.parts if p.semantic == "ground"])
    v = v[v[:, 2] == 0.0]   # the grid and the ring (path patches lie 1 cm above)
    half = np.asarray(preset.ground.size) / 2
    border = (np.isclose(np.abs(v[:, 0]), half[0]) & (np.abs(v[:, 1]) <= half[1])) | \
        (np.isclose(np.abs(v[:, 1]), half[1]) & (np.abs(v[:, 0]) <= half[0]))
    # the ground grid's border vertices appear twice: once in the grid, once as the ring's inner edge
    _, counts = np.unique(np.round(v[border, :2], 6), axis=0, return_counts=True)
    assert (counts >= 2).all()


def test_environment_without_far_field_is_unchanged():
    preset = load_preset("plaza")
    bare = dataclasses.replace(preset, far_field=None)
    with_far, without = build_environment(preset, 2), build_environment(bare, 2)
    near = {(p.semantic, p.material): len(p.mesh.faces) for p in without.parts}
    far = {(p.semantic, p.material): len(p.mesh.faces) for p in with_far.parts}
    assert all(far[k] >= n for k, n in near.items()) and sum(far.values()) > sum(near.values())
    assert len(with_far.footprints) == len(without.footprints)


# ---------------------------------------------------------------- camera mounts

def _ranges(mounts: dict | None) -> CameraRanges:
    table = {"target": [[-5.0, -5.0], [5.0, -5.0], [5.0, 5.0], [-5.0, 5.0]], "height_m": [5.0, 10.0],
             "pitch_deg": [20.0, 40.0], "hfov_deg": [50.0, 80.0], "azimuth_deg": [0.0, 360.0]}
    return parse(CameraRanges, {**table, **({"mounts": mounts} if mounts is not None else {})}, "test", "camera")


def test_camera_mounts_follow_the_preset_weights():
    corners = np.array([[x, y, dx, dy, 12.0] for x, y, dx, dy in
                        ((20, 20, -0.7, -0.7), (-20, 20, 0.7, -0.7), (20, -20, -0.7, 0.7), (-20, -20, 0.7, 0.7))])
    weights = {"mast": 1.0, "pole": 2.0, "corner": 1.0, "handheld": 4.0}
    rng = np.random.default_rng(0)
    cams = [choose_camera(_ranges(weights), 64, 48, np.empty((0, 2)), [], rng, corners=corners,
                          extent=(200.0, 200.0)) for _ in range(800)]
    counts = collections.Counter(c.mount for c in cams)
    total = sum(weights.values())
    for mount, w in weights.items():
        assert abs(counts[mount] / len(cams) - w / total) < 0.05, (mount, counts)
    for cam in cams:
        if cam.mount == "mast":
            assert 5.0 <= cam.position[2] <= 10.0
        else:
            lo, hi = MOUNT_DEFAULTS[cam.mount]["height_m"]
            plo, phi = MOUNT_DEFAULTS[cam.mount]["pitch_deg"]
            assert lo <= cam.position[2] <= hi and plo <= cam.pitch_deg <= phi, cam
        if cam.mount == "corner":
            assert np.min(np.hypot(*(corners[:, :2] - cam.position[:2]).T)) < 0.6


def test_no_mounts_table_keeps_the_mast_camera():
    ranges = _ranges(None)
    rng = np.random.default_rng(1)
    assert {choose_camera(ranges, 64, 48, np.empty((0, 2)), [], rng).mount for _ in range(20)} == {"mast"}


def test_every_shipped_outdoor_preset_mixes_level_cameras():
    for name in OUTDOOR:
        mounts = load_preset(name).camera.mounts
        assert mounts is not None and mounts.pole + mounts.handheld > 0, name


# ---------------------------------------------------------------- dense crowds

def test_packed_fraction_fills_the_stage_front():
    preset = load_preset("festival_entrance")
    free = FreeSpace([np.asarray(w.polygon, float) for w in preset.walkable],
                     build_environment(dataclasses.replace(preset, far_field=None), 0).footprints, tuple(preset.ground.size))
    radii = np.full(400, 0.25)
    slots = place_crowd(radii, free, preset.goals, np.random.default_rng(0), queue_fraction=0.0,
                        cluster_fraction=0.6, packed_fraction=0.5)
    stage = np.array([0.0, 41.5])
    near = sum(np.hypot(*(s.position - stage)) < 12.0 for s in slots)
    assert near >= 200           # the 200 packed people (and some clusters) stand within 12 m of the stage
    p = np.array([s.position for s in slots])
    d = np.hypot(*(p[:, None] - p[None]).transpose(2, 0, 1)) + np.eye(len(p)) * 9
    assert d.min() >= 2 * 0.25   # and still never interpenetrate


# ---------------------------------------------------------------- presets and mixes

@pytest.mark.parametrize("name", ["street", "station_square"])
def test_new_presets_load_validate_and_sample(name):
    preset = load_preset(name)
    assert name in available_presets() and not preset.indoor
    parse_preset(preset.to_dict(), name)
    assert preset.far_field.radius_m >= 1000
    scene = sample_scene(preset, seed=3, crowd=60, hours=(12.0, 12.0), width=64, height=48)
    assert len(scene.people) == 60 and scene.preset.name == name
    env = scene.geometry()
    mats = {p.material for p in env.parts}
    assert {"asphalt", "glass", "facade"} <= mats
    assert len(env.corners) > 0


def test_street_has_shop_fronts():
    preset = load_preset("street")
    assert sum(1 for p in preset.props if p["kind"] == "building" and p.get("shops")) >= 10
    env = build_environment(preset, 1)
    assert ("tent", "canvas") in {(p.semantic, p.material) for p in env.parts}      # awnings
    assert ("prop", "emissive") in {(p.semantic, p.material) for p in env.parts}    # lit signs


def test_scene_mix_syntax():
    mix = scene_mix("mix")
    assert set(mix) == set(available_presets()) and mix["indoor_room"] == INDOOR_MIX_WEIGHT
    assert all(mix[n] == 1.0 for n in OUTDOOR)
    assert scene_mix("plaza:2,street:1") == {"plaza": 2.0, "street": 1.0}
    assert scene_mix("plaza,street") == {"plaza": 1.0, "street": 1.0}
    assert scene_mix("plaza") is None
    for bad, word in (("plaza:2,nowhere", "unknown preset 'nowhere'"), ("plaza:x", "positive number"),
                      ("plaza:-1", "positive number"), ("plaza,plaza", "twice"), ("plaza,,street", "empty"),
                      ("nowhere", "unknown preset")):
        with pytest.raises(UsageError, match=word) as info:
            scene_mix(bad)
        assert "\n" not in str(info.value) and "--scene" in str(info.value)


def test_mix_draws_one_preset_per_sequence_by_weight():
    weights = {"plaza": 3.0, "street": 1.0}
    picks = [pick_preset(weights, 21, s) for s in range(2000)]
    assert abs(picks.count("plaza") / 2000 - 0.75) < 0.04
    assert picks == [pick_preset(weights, 21, s) for s in range(2000)]
    presets, w = load_scene("mix")
    assert w is not None and set(presets) == set(w)
    config = RenderConfig(scene="mix", seed=21, crowd=5, resolution=(32, 24))
    job = RenderJob(Path("/nonexistent"), config, next(iter(presets.values())), 5, (12.0, 12.0), frozenset(),
                    presets, w)
    names = {job.preset_of(s).name for s in range(16)}
    assert len(names) >= 3


def test_bad_weather_and_unknown_mix_preset_exit_2_writing_nothing(tmp_path, capsys):
    for args in (["--weather", "snow"], ["--scene", "plaza:2,nowhere"], ["--scene", "plaza:lots"],
                 ["--scene", "mix,plaza"]):
        out = tmp_path / "out"
        code = main(["render", "--out", str(out), "--sequences", "1", "--resolution", "16x12", *args])
        err = capsys.readouterr().err.strip()
        assert code == 2, args
        assert len(err.splitlines()) == 1 and args[0] in err and args[1].split(",")[-1].split(":")[0] in err, err
        assert not out.exists()


def test_weather_config_validation_and_record():
    with pytest.raises(UsageError, match="--weather"):
        RenderConfig(weather="drizzle").validate()
    assert "weather" not in RenderConfig().to_dict()
    assert RenderConfig(weather="mix").to_dict()["weather"] == "mix"


def _job(weather: str, scene: str = "festival_entrance", crowd: int = 25) -> RenderJob:
    presets, weights = load_scene(scene)
    # primitive people: unit tests need no anny install (the weather draw is the same for any body model)
    config = RenderConfig(scene=scene, weather=weather, seed=9, crowd=crowd, resolution=(64, 48), people="primitive")
    return RenderJob(Path("/nonexistent"), config, next(iter(presets.values())), crowd, (12.0, 12.0), frozenset(),
                     presets if weights else None, weights)


def test_weather_changes_nothing_but_the_weather():
    for seq in (0, 1):
        clear, fog = _job("clear").scene(seq), _job("fog").scene(seq)
        assert clear.weather.kind == "clear" and fog.weather.kind == "fog" and fog.weather.fog_density > 0
        a, b = clear.to_dict(), fog.to_dict()
        a.pop("weather", None)
        b.pop("weather", None)
        assert a == b
        assert Scene.from_dict(fog.to_dict()).weather.to_dict() == fog.weather.to_dict()


def test_weather_mix_is_drawn_per_sequence_and_indoor_stays_clear():
    kinds = {_job("mix").scene(s).weather.kind for s in range(6)}
    assert len(kinds) >= 2
    indoor = _job("rain", "indoor_room", crowd=4).scene(0)
    assert indoor.weather.kind == "clear" and indoor.weather.rain_rate == 0


# ---------------------------------------------------------------- preset errors

def _table(**changes) -> dict:
    table = load_preset("plaza").to_dict()
    return {**table, **changes}


@pytest.mark.parametrize("change, word", [
    ({"far_field": {"terrain": "lava"}}, "far_field.terrain"),
    ({"far_field": {"radius_m": 50.0}}, "far_field.radius_m"),
    ({"far_field": {"hills": 3}}, "unknown key 'hills'"),
    ({"camera": {"target": [[0, 0], [1, 0], [1, 1]], "mounts": {"mast": 0.0}}}, "camera.mounts"),
    ({"camera": {"target": [[0, 0], [1, 0], [1, 1]], "mounts": {"drone": 1.0}}}, "unknown key 'drone'"),
    ({"camera": {"target": [[0, 0], [1, 0], [1, 1]], "pole": {"height_m": [3.0, 1.0]}}}, "camera.pole.height_m"),
    ({"crowd": {"packed_fraction": 1.5}}, "crowd.packed_fraction"),
    ({"ground": {"material": "snow"}}, "ground.material"),
])
def test_bad_preset_keys_are_one_line_errors(change, word):
    with pytest.raises(UsageError, match=word.replace(".", r"\.")) as info:
        parse_preset(_table(**change), "preset x.toml")
    assert "\n" not in str(info.value)


def test_corner_mounts_need_buildings():
    table = _table()
    table["props"] = [p for p in table["props"] if p["kind"] != "building"]
    table["camera"] = {**table["camera"], "mounts": {"corner": 1.0}}
    with pytest.raises(UsageError, match="camera.mounts.corner"):
        parse_preset(table, "preset x.toml")


def test_camera_dict_round_trip_keeps_the_mount():
    cam = Camera(64, 48, 60.0, np.array([1.0, 2.0, 3.0]), 10.0, 2.0, 0.5, "pole")
    back = Camera.from_dict(cam.to_dict())
    assert back.mount == "pole" and dataclasses.asdict(back)["hfov_deg"] == 60.0
    old = {k: v for k, v in cam.to_dict().items() if k != "mount"}
    assert Camera.from_dict(old).mount == "mast"


def test_overlapping_ground_patches_stack_in_order_so_the_later_one_is_seen():
    # the plaza's lawn beds lie on its paved square: coplanar patches would z-fight
    from synthgen.scene.model import PATCH_LIFT, PATCH_STEP, build_ground

    ground = load_preset("plaza").ground
    parts = build_ground(ground, np.random.default_rng(0))[1:]
    assert [p.material for p in parts] == [patch.material for patch in ground.paths]
    heights = [float(np.unique(np.asarray(p.mesh.vertices)[:, 2]).item()) for p in parts]
    assert heights == pytest.approx([PATCH_LIFT + PATCH_STEP * k for k in range(len(parts))])
    assert "grass" in [p.material for p in parts[1:]]   # a lawn drawn over the paving


def test_every_shipped_outdoor_preset_has_lawn_or_verge():
    # issue 22: lawns and verges wherever a real site would have them
    for name in ("festival_entrance", "park", "plaza", "station_square", "street"):
        preset = load_preset(name)
        materials = {preset.ground.material} | {patch.material for patch in preset.ground.paths}
        assert materials & {"grass", "grass_worn"}, name
