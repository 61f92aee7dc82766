"""Motion blur under ``--camera cctv`` (Cycles): the RGB is blurred over the shutter around the frame
instant, the labels are the frame instant's, the same bytes as without blur, and meta records it."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from synthgen import open_dataset
from synthgen.backends import RenderSettings, get_backend
from synthgen.core.camera import Camera
from synthgen.render.config import RenderConfig
from synthgen.render.pipeline import render_dataset
from synthgen.scene.catalog import preset_path
from synthgen.scene.model import Environment
from synthgen.testing import bare_scene, box_person, ground, wall

W, H = 160, 120
LABELS = ("depth", "instance", "semantic", "sky", "roi")


def _people(frame: int) -> list:
    # person 1 crosses the view at 10 m/s (0.5 m per frame at 20 fps), person 2 stands
    return [box_person(1, (8.0, -1.0 + 0.5 * frame, 1.0), (0.5, 0.5, 2.0)),
            box_person(2, (9.0, 2.0, 1.0), (0.5, 0.5, 2.0))]


def _velocities(people: list) -> list:
    return [np.tile([0.0, 10.0, 0.0], (len(people[0].vertices), 1)), np.zeros((len(people[1].vertices), 3))]


@pytest.fixture(scope="module")
def boxes():
    """Two frames of the box scene, rendered sharp and with a 50 ms shutter."""
    camera = Camera(W, H, 60.0, np.array([0.0, 0.0, 1.5]), yaw_deg=0.0, pitch_deg=0.0)
    out = {}
    for mode in ("sharp", "blur"):
        backend = get_backend("cycles")(RenderSettings(W, H, 4))
        try:
            backend.build(bare_scene(camera), Environment([ground(), wall(20.0)], [], []), _people(0))
            if mode == "blur":
                backend.set_motion_blur(0.05, 20.0)
            out[mode] = [backend.render(_people(f), _velocities(_people(f)) if mode == "blur" else None)
                         for f in range(2)]
        finally:
            backend.close()
    return out["sharp"], out["blur"]


def test_labels_are_the_frame_instant_byte_for_byte(boxes):
    for sharp, blurred in zip(*boxes):
        for name in ("depth", "instance", "semantic"):
            assert getattr(sharp, name).tobytes() == getattr(blurred, name).tobytes(), name


def test_rgb_is_blurred_along_the_path_around_the_frame_instant(boxes):
    for sharp, blurred in zip(*boxes):
        diff = np.abs(sharp.rgb.astype(int) - blurred.rgb.astype(int)).sum(-1)
        moving, still = sharp.instance == 1, sharp.instance == 2
        near = lambda m: cv2.dilate(m.astype(np.uint8), np.ones((15, 15), np.uint8)) > 0  # noqa: E731
        background = ~near(moving) & ~near(still)
        assert diff[near(moving)].mean() > 5 * max(diff[near(still) & ~near(moving)].mean(), 1.0)
        assert diff[background].mean() < 1.0
        # 10 m/s x 50 ms = 0.5 m, about 4 px each way at 8 m: the person smears out on both sides
        rows = np.nonzero(moving.any(axis=1))[0]
        cols = np.nonzero(moving.any(axis=0))[0]
        band = diff[rows[len(rows) // 4]:rows[3 * len(rows) // 4]]
        left, right = band[:, cols[0] - 4:cols[0]].mean(), band[:, cols[-1] + 1:cols[-1] + 5].mean()
        assert left > 20 and right > 20 and 0.5 < left / right < 2.0, (left, right)
        # the sharp red edge becomes a ramp: more columns between the box's and the wall's colour
        def ramp(rgb):
            red = rgb[rows[len(rows) // 2], :, 0].astype(int) - rgb[rows[len(rows) // 2], :, 1]
            return int(((red > 0.2 * red.max()) & (red < 0.8 * red.max())).sum())

        assert ramp(blurred.rgb) >= ramp(sharp.rgb) + 4


@pytest.fixture(scope="module")
def pair(tmp_path_factory):
    """A 2-frame walking crowd, clean and cctv (no lens distortion, a 100 ms shutter)."""
    root = tmp_path_factory.mktemp("motion_blur")
    preset = root / "festival_blur.toml"
    preset.write_text(preset_path("festival_entrance").read_text()
                      + "\n[camera_effects]\nbarrel = [0.0, 0.0]\ntangential = [0.0, 0.0]\nshutter_s = [0.1, 0.1]\n")
    config = dict(crowd=30, hours="day", frames=2, sequences=1, resolution=(96, 72), samples=2, seed=7,
                  scene=str(preset))
    out = {}
    for camera in ("clean", "cctv"):
        render_dataset(RenderConfig(out=str(root / camera), camera=camera, **config), progress=False)
        out[camera] = open_dataset(root / camera)
    return out["clean"], out["cctv"]


def test_blurred_cctv_labels_are_byte_identical_to_clean(pair):
    clean, cctv = pair
    moving = 0
    for a, b in zip(clean.frames(), cctv.frames()):
        for name in LABELS:
            assert a.path(name).read_bytes() == b.path(name).read_bytes(), name
        assert a.meta["people"] == b.meta["people"]
        moving += sum(1 for p in b.meta["people"] if np.linalg.norm(p["velocity"]) > 0.5 and p["bbox"] is not None)
    assert moving > 0   # people were walking in view


def test_meta_records_the_shutter_and_the_blur(pair):
    clean, cctv = pair
    for a, b in zip(clean.frames(), cctv.frames()):
        assert "camera_effects" not in a.meta
        fx = b.meta["camera_effects"]
        assert fx["motion_blur"] is True and fx["motion_blur_kind"] == "deformation"
        assert fx["shutter_s"] == pytest.approx(0.1)


def test_resume_of_a_blurred_sequence_is_byte_identical(tmp_path):
    from synthgen.dataset import format as fmt

    preset = tmp_path / "festival_blur.toml"
    preset.write_text(preset_path("festival_entrance").read_text()
                      + "\n[camera_effects]\ngop_frames = [2.0, 2.0]\nshutter_s = [0.1, 0.1]\n")
    config = dict(crowd=20, hours="day", frames=3, sequences=1, resolution=(96, 72), samples=2, seed=5,
                  scene=str(preset), camera="cctv")
    render_dataset(RenderConfig(out=str(tmp_path / "whole"), **config), progress=False)
    part = tmp_path / "part"
    render_dataset(RenderConfig(out=str(part), **config), progress=False)
    fmt.rewrite_manifest(part, [e for e in fmt.read_manifest(part) if e["frame"] != 1])   # frame 1 "lost"
    # resuming re-renders frame 0 unwritten (its keyframe) and then frame 1, each with its own velocities
    render_dataset(RenderConfig(out=str(part), resume=True, **config), progress=False)
    whole, resumed = open_dataset(tmp_path / "whole").frames(), open_dataset(part).frames()
    for a, b in zip(whole, resumed):
        for name in LABELS:
            assert a.path(name).read_bytes() == b.path(name).read_bytes(), (a.index, name)
        # Cycles' RGB of a resumed frame can differ from an uninterrupted render's in the last float
        # bits (so can the exposure meter in meta): also so without blur, before compression hides it
        assert np.abs(a.rgb.astype(int) - b.rgb.astype(int)).mean() < 0.5, a.index
        ma, mb = dict(a.meta), dict(b.meta)
        ma["camera_effects"], mb["camera_effects"] = ({k: v for k, v in m["camera_effects"].items() if k != "frame"}
                                                      for m in (ma, mb))
        assert ma == mb, a.index
    assert whole[1].meta["camera_effects"]["motion_blur"] is True
