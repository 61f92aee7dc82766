"""The ``--camera cctv`` camera model (:mod:`synthgen.render.cameras`): sampling, each effect, and bad preset ranges."""

from __future__ import annotations

import json
import tomllib
from dataclasses import replace

import numpy as np
import pytest

from synthgen.cli import main
from synthgen.core.camera import Camera
from synthgen.errors import UsageError
from synthgen.render.cameras import cctv, compression, sampling
from synthgen.render.cameras import effects as fx
from synthgen.render.cameras.lens import render_size
from synthgen.scene.catalog import preset_path
from synthgen.scene.presets import parse_preset
from synthgen.scene.schema import CameraEffectsRanges

W, H = 64, 48
CAMERA = Camera(W, H, 70.0, np.array([0.0, 0.0, 6.0]), 0.0, 30.0)


def effects(seed: int = 3, frames: int = 1, elevation: float = 40.0, **ranges) -> sampling.CameraEffects:
    r = replace(CameraEffectsRanges(), **ranges)
    return sampling.sample_camera_effects(r, CAMERA, seed=seed, sun_elevation=elevation, indoor=False, frames=frames,
                                    canvas=render_size(W, H, r.barrel, r.tangential))


def test_sampling_is_its_own_deterministic_stream_and_recorded():
    a, b = effects(3), effects(3)
    assert a == b and effects(4) != a
    d = a.to_dict()
    json.dumps(d)
    assert d["lens"]["dist"] == list(a.dist) and d["motion_blur"] is False
    assert d["compression"] == {"codec": "jpeg", "quality": a.jpeg_quality, "encoder": "OpenCV imencode"}
    assert effects(3, frames=5).codec == "h264" and effects(3, frames=5).gop == effects(3, frames=5).gop_frames
    # the stream is np.random.default_rng([seed, 7]): the scene's own streams are untouched
    assert a.barrel == pytest.approx(np.random.default_rng([3, sampling.EFFECTS_STREAM]).uniform(0.01, 0.06))
    lo, hi = CameraEffectsRanges().barrel
    assert lo <= a.barrel <= hi and a.dist[0] < 0 and a.dist[1] == a.dist[4] == 0.0


def test_zero_ranges_give_no_distortion():
    e = effects(barrel=(0.0, 0.0), tangential=(0.0, 0.0))
    assert e.dist == (0.0, 0.0, 0.0, 0.0, 0.0) and e.render_size == (W, H)


def test_srgb_round_trip():
    values = np.arange(256, dtype=np.uint8)
    np.testing.assert_array_equal(fx.linear_to_srgb(fx.srgb_to_linear(values)), values)


def test_noise_grows_as_light_falls():
    flat = np.full((H, W, 3), 60, dtype=np.uint8)
    spread = {}
    for elevation in (40.0, -3.0, -20.0):
        e = effects(elevation=elevation, downscale=(1.0, 1.0), jpeg_quality=(100.0, 100.0), vignetting=(0.0, 0.0),
                    barrel=(0.0, 0.0), tangential=(0.0, 0.0), chromatic_aberration_px=(0.0, 0.0))
        camera = cctv.CctvCamera(e, CAMERA, seed=3)
        out, state = camera.rgb(flat, 0)
        spread[elevation] = out.astype(float).std()
        assert state["sensor"]["gain"] == pytest.approx(e.light_gain * 2 ** state["exposure"]["log2_gain"])
    assert spread[40.0] < spread[-3.0] < spread[-20.0]
    assert sampling.light_gain(40.0) == 1.0 and sampling.light_gain(-20.0) > sampling.light_gain(-3.0) > sampling.light_gain(5.0)


def test_sensor_noise_variance_follows_the_model():
    rng = np.random.default_rng(0)
    linear = np.full((200, 200, 3), 0.2, dtype=np.float32)
    noisy = fx.sensor_noise(linear, gain=8.0, full_well_e=4000.0, read_noise_e=3.0, rng=rng)
    want = np.sqrt(0.2 * 8.0 / 4000.0 + (3.0 * 8.0 / 4000.0) ** 2)
    assert noisy.std() == pytest.approx(want, rel=0.02) and noisy.mean() == pytest.approx(0.2, abs=1e-3)


def test_auto_exposure_lags_behind_a_change_of_light():
    e = fx.auto_exposure(None, 0.1, 0.1, 0.5)
    assert e == pytest.approx(0.0)
    steps = [e]
    for _ in range(6):                                   # the scene gets 4x darker
        steps.append(fx.auto_exposure(steps[-1], 0.025, 0.1, 0.5))
    assert all(a < b for a, b in zip(steps, steps[1:])) and steps[1] == pytest.approx(1.0)
    assert steps[-1] == pytest.approx(2.0, abs=0.05)
    assert fx.auto_exposure(None, 1e-9, 0.1, 0.5) == fx.EXPOSURE_LIMITS[1]


def test_white_balance_removes_part_of_a_warm_cast():
    sodium = np.array([0.3, 0.15, 0.05])
    r, b = fx.white_balance(None, sodium, strength=0.5, tint=0.0, speed=0.3)
    assert r < 0 < b                                     # cools it down ...
    after = sodium * np.exp([r, 0.0, b])
    assert after[0] > after[2]                           # ... but it stays warm
    neutral = fx.white_balance(None, np.array([0.2, 0.2, 0.2]), 0.5, 0.03, 0.3)
    assert neutral == pytest.approx((0.03, -0.03))


def test_vignetting_darkens_the_corners():
    v = fx.vignetting_map(W, H, CAMERA.K, 0.3)
    assert v[H // 2, W // 2] > 0.99 and v[0, 0] == pytest.approx(0.7, abs=0.02) and v.dtype == np.float32


def test_jpeg_and_h264_change_the_image_deterministically():
    rng = np.random.default_rng(0)
    frames = [np.clip(rng.normal(120, 40, (H, W, 3)), 0, 255).astype(np.uint8) for _ in range(6)]
    jpeg = compression.jpeg_roundtrip(frames[0], 40)
    assert jpeg.shape == frames[0].shape and np.abs(jpeg.astype(int) - frames[0]).mean() > 3
    np.testing.assert_array_equal(jpeg, compression.jpeg_roundtrip(frames[0], 40))

    def run(items, start):
        stream = compression.H264Stream(W, H, qp=30, gop=3)
        return [stream.roundtrip(f, start + i) for i, f in enumerate(items)]

    whole = run(frames, 0)
    assert [k for _, k in whole] == [True, False, False, True, False, False]
    assert np.abs(whole[1][0].astype(int) - frames[1]).mean() > 3
    # a stream restarted at a keyframe decodes byte-identically (constant quantiser): what --resume relies on
    for (a, _), (b, _) in zip(whole[3:], run(frames[3:], 3)):
        np.testing.assert_array_equal(a, b)


def test_a_camera_resumed_from_the_recorded_state_is_byte_identical():
    rng = np.random.default_rng(2)
    frames = [np.clip(rng.normal(90 + 10 * i, 30, (H, W, 3)), 0, 255).astype(np.uint8) for i in range(5)]
    e = effects(frames=5, gop_frames=(2.0, 2.0), barrel=(0.0, 0.0), tangential=(0.0, 0.0))
    camera = cctv.CctvCamera(e, CAMERA, seed=3)
    outs = [camera.rgb(f, i) for i, f in enumerate(frames)]
    again = cctv.CctvCamera(e, CAMERA, seed=3)
    meta = {"camera_effects": {"frame": outs[1][1]}}
    again.restart(2, cctv.EffectsState.from_meta(json.loads(json.dumps(meta))))
    for i in range(2, 5):
        out, state = again.rgb(frames[i], i)
        np.testing.assert_array_equal(out, outs[i][0])
        assert state == outs[i][1]
    with pytest.raises(ValueError):
        again.restart(3, cctv.EffectsState())
    with pytest.raises(ValueError):
        again.rgb(frames[0], 0)


def _preset_with(tmp_path, table: str):
    text = preset_path("festival_entrance").read_text() + "\n[camera_effects]\n" + table + "\n"
    path = tmp_path / "cctv.toml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("table,key", [
    ("barrel = [0.1, 0.6]", "camera_effects.barrel"),
    ("barrel = [0.05, 0.01]", "camera_effects.barrel"),
    ("jpeg_quality = [0, 50]", "camera_effects.jpeg_quality"),
    ("downscale = [0.5, 1.5]", "camera_effects.downscale"),
    ("read_noise_e = 'low'", "camera_effects.read_noise_e"),
    ("codec = 'mpeg2'", "camera_effects.codec"),
    ("sharpen = [0, 1]", "camera_effects: unknown key 'sharpen'"),
])
def test_bad_ranges_in_a_preset_exit_2_naming_the_key(tmp_path, capsys, table, key):
    path = _preset_with(tmp_path, table)
    with pytest.raises(UsageError, match=key.split(":")[0]):
        parse_preset(tomllib.loads(path.read_text()), f"preset {path}")
    out = tmp_path / "out"
    code = main(["render", "--scene", str(path), "--camera", "cctv", "--out", str(out), "--quiet"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and key in err[0], err
    assert not out.exists()


def test_unknown_camera_exits_2(tmp_path, capsys):
    code = main(["render", "--camera", "fisheye", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "--camera" in err[0]


def test_a_valid_camera_effects_table_parses(tmp_path):
    path = _preset_with(tmp_path, "barrel = [0.0, 0.0]\ntangential = [0.0, 0.0]\ncodec = 'jpeg'")
    preset = parse_preset(tomllib.loads(path.read_text()), "preset")
    assert preset.camera_effects.barrel == (0.0, 0.0) and preset.camera_effects.codec == "jpeg"
    assert preset.camera_effects.vignetting == CameraEffectsRanges().vignetting


def test_camera_models_come_from_the_registry(capsys):
    from synthgen.render import cameras
    from synthgen.render.cameras.cctv import CctvModel
    from synthgen.render.cameras.clean import CleanCamera

    assert cameras.camera_names()[:2] == ("clean", "cctv") and cameras.DEFAULT_CAMERA == "clean"
    assert isinstance(cameras.get_camera_model("clean"), CleanCamera)
    assert isinstance(cameras.get_camera_model("cctv"), CctvModel)
    with pytest.raises(UsageError, match="--camera 'fisheye': must be one of clean, cctv"):
        cameras.get_camera_model("fisheye")
    with pytest.raises(SystemExit):
        main(["render", "--help"])
    assert "camera model: clean, cctv" in " ".join(capsys.readouterr().out.split())
