"""``--camera cctv`` end to end with the raster backend (fast): the same scene as ``clean``, labels that
follow the saved lens model, distorted annotations, RGB-only sensor effects, resume, verify, inspect."""

from __future__ import annotations

import json

import cv2
import numpy as np
import pytest

from synthgen import open_dataset
from synthgen.dataset import format as fmt
from synthgen.dataset.verify import verify_dataset
from synthgen.render.annotate import TORSO_CENTRE_HEIGHT
from synthgen.render.config import RenderConfig
from synthgen.render.pipeline import render_dataset
from synthgen.scene.catalog import preset_path
from synthgen.tools.inspect import inspect_dataset

# primitive people: these tests are about the lens and the labels, and person_geometry builds primitive bodies
CONFIG = dict(crowd=40, hours="day", frames=3, sequences=2, resolution=(160, 120), seed=3, backend="raster",
              people="primitive")
LABELS = ("depth", "instance", "semantic", "sky", "roi")


def _render(root, name, **kw):
    out = root / name
    render_dataset(RenderConfig(out=str(out), **{**CONFIG, **kw}), progress=False)
    return open_dataset(out)


def _preset(root, table: str):
    path = root / "festival_cctv.toml"
    path.write_text(preset_path("festival_entrance").read_text() + "\n[camera_effects]\n" + table + "\n")
    return str(path)


@pytest.fixture(scope="module")
def pair(tmp_path_factory):
    root = tmp_path_factory.mktemp("cctv")
    return _render(root, "clean"), _render(root, "cctv", camera="cctv")


def _frames(pair):
    clean, cctv = pair
    return list(zip(clean.frames(), cctv.frames()))


def _sources(meta):
    """For each distorted pixel, the pinhole pixel it sees: cv2.undistortPoints(pixel, K, dist, P=K)."""
    K, dist = np.array(meta["K"]), np.array(meta["dist"])
    w, h = meta["width"], meta["height"]
    u, v = np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64))
    seen = cv2.undistortPoints(np.stack([u.ravel(), v.ravel()], 1)[:, None], K, dist, P=K)[:, 0]
    col, row = np.floor(seen[:, 0] + 0.5).astype(int), np.floor(seen[:, 1] + 0.5).astype(int)
    inside = (col >= 0) & (col < w) & (row >= 0) & (row < h)
    return np.clip(col, 0, w - 1).reshape(h, w), np.clip(row, 0, h - 1).reshape(h, w), inside.reshape(h, w)


def test_same_scene_under_both_cameras(pair):
    clean, cctv = pair
    for a, b in _frames(pair):
        assert a.meta["K"] == b.meta["K"] and a.meta["world_to_camera"] == b.meta["world_to_camera"]
        assert a.meta["camera"] == b.meta["camera"]
        assert [p["position"] for p in a.meta["people"]] == [p["position"] for p in b.meta["people"]]
    for seq in clean.sequences:
        assert (fmt.sequence_dir(clean.root, seq) / "scene.json").read_bytes() == \
               (fmt.sequence_dir(cctv.root, seq) / "scene.json").read_bytes()
    assert "camera" not in clean.header["config"] and cctv.header["config"]["camera"] == "cctv"


def test_effects_are_recorded_and_the_rgb_differs(pair):
    for a, b in _frames(pair):
        assert "dist" not in a.meta and "camera_effects" not in a.meta
        fx = b.meta["camera_effects"]
        assert b.meta["dist"] == fx["lens"]["dist"] and b.meta["dist"][0] < 0
        assert fx["compression"]["codec"] == "h264" and fx["motion_blur"] is False
        for key in ("lens", "chromatic_aberration_px", "vignetting", "sensor", "exposure", "white_balance",
                    "resample", "compression", "shutter_s", "frame"):
            assert key in fx, key
        assert np.abs(a.rgb.astype(int) - b.rgb.astype(int)).mean() > 5
    clean, cctv = pair
    # the first frame of every sequence keeps its pinhole view for inspection
    preview = fmt.read_png(fmt.pinhole_preview_path(cctv.root, 0, 0), "uint8")
    assert preview.shape == (120, 160, 3)


def test_labels_follow_the_lens(pair):
    ious, rel = [], []
    for a, b in _frames(pair):
        col, row, inside = _sources(b.meta)
        inst_src, depth_src = a.instance[row, col], a.depth[row, col]
        for p in b.meta["people"]:
            mine, theirs = (b.instance == p["id"]) & inside, (inst_src == p["id"]) & inside
            if theirs.sum() >= 20:
                ious.append((mine & theirs).sum() / (mine | theirs).sum())
        both = inside & np.isfinite(b.depth) & np.isfinite(depth_src)
        rel.append(np.abs(b.depth[both] - depth_src[both]) / depth_src[both])
        assert (~np.isfinite(b.depth[inside]) == ~np.isfinite(depth_src[inside])).mean() > 0.98
        assert (b.semantic[inside] == a.semantic[row, col][inside]).mean() > 0.95
    assert len(ious) >= 5 and np.median(ious) >= 0.9, ious
    assert np.median(np.concatenate(rel)) <= 0.01


def test_annotations_are_the_distorted_ones(pair):
    checked = 0
    for _, b in _frames(pair):
        K, dist, T = np.array(b.meta["K"]), np.array(b.meta["dist"]), np.array(b.meta["world_to_camera"])
        for p in b.meta["people"]:
            if p["bbox"] is None or p["visible_pixels"] < 20:
                continue
            x0, y0, x1, y1 = p["bbox"]
            torso = np.array(p["position"]) + [0, 0, TORSO_CENTRE_HEIGHT * p["height"]]
            cam = T[:3, :3] @ torso + T[:3, 3]
            (u, v), = cv2.projectPoints(cam[None], np.zeros(3), np.zeros(3), K, dist)[0][:, 0]
            col, row = int(np.floor(u + 0.5)), int(np.floor(v + 0.5))
            if not (0 <= col < b.meta["width"] and 0 <= row < b.meta["height"]):
                continue
            assert x0 <= col < x1 and y0 <= row < y1, p["id"]
            for name, (ju, jv, flag) in p["joints_2d"].items():
                if flag == "visible":
                    assert b.instance[int(np.floor(jv + 0.5)), int(np.floor(ju + 0.5))] == p["id"], name
            assert 0 < p["visible_fraction"] <= 1.0
            checked += 1
    assert checked >= 5


def test_verify_and_inspect_a_cctv_dataset(pair, tmp_path):
    _, cctv = pair
    report = verify_dataset(cctv.root, workers=1)
    assert report.ok, report.format()
    result = inspect_dataset(cctv.root, out=tmp_path / "inspect", samples=2)
    sheet = tmp_path / "inspect" / "camera_effects.png"
    assert sheet in result.files and fmt.read_png(sheet, "uint8").shape[1] > 3 * 160


def test_zero_distortion_keeps_the_labels_byte_identical(tmp_path):
    preset = _preset(tmp_path, "barrel = [0.0, 0.0]\ntangential = [0.0, 0.0]")
    kw = dict(scene=preset, sequences=1, frames=2)
    clean, cctv = _render(tmp_path, "clean", **kw), _render(tmp_path, "cctv", camera="cctv", **kw)
    for a, b in zip(clean.frames(), cctv.frames()):
        for name in LABELS:
            assert a.path(name).read_bytes() == b.path(name).read_bytes(), name
        assert a.meta["people"] == b.meta["people"]
        assert b.meta["dist"] == [0.0] * 5
        assert not np.array_equal(a.rgb, b.rgb)        # noise, exposure and compression touch the RGB only


def test_resume_is_byte_identical(tmp_path):
    # keyframes every 2 frames: resuming at frame 3 restarts the stream at 2 from frame 1's recorded state
    preset = _preset(tmp_path, "gop_frames = [2.0, 2.0]")
    kw = dict(scene=preset, sequences=1, frames=4, camera="cctv")
    whole = _render(tmp_path, "whole", **kw)
    part = tmp_path / "part"
    render_dataset(RenderConfig(out=str(part), **{**CONFIG, **kw}), progress=False)
    entries = [e for e in fmt.read_manifest(part) if e["frame"] < 1 or e["frame"] == 2]
    fmt.rewrite_manifest(part, entries)            # frames 1 and 3 "lost"
    render_dataset(RenderConfig(out=str(part), resume=True, **{**CONFIG, **kw}), progress=False)
    for f in range(4):
        for name in ("rgb", "meta", *LABELS):
            assert fmt.pass_path(part, 0, f, name).read_bytes() == whole.frames()[f].path(name).read_bytes(), (f, name)
    keyframes = [json.loads(fr.path("meta").read_text())["camera_effects"]["frame"]["compression"]["keyframe"]
                 for fr in whole.frames()]
    assert keyframes == [True, False, True, False]


def test_labels_are_never_blended(tmp_path):
    from dataclasses import replace
    from pathlib import Path

    from synthgen.render.cameras import get_camera_model
    from synthgen.render.job import RenderJob, make_backend
    from synthgen.scene.model import person_geometry
    from synthgen.scene.presets import load_preset

    config = RenderConfig(out=str(tmp_path / "unused"), camera="cctv", **CONFIG)
    job = RenderJob(Path(config.out), config, load_preset(config.scene), 40, config.hour_range(), frozenset())
    scene = job.scene(1)
    camera = get_camera_model("cctv").sequence(scene, job.canvas(), config.frames)
    backend = make_backend(config)
    try:
        people = [person_geometry(p, s) for p, s in zip(scene.people, scene.frames[0])]
        backend.build(replace(scene, camera=camera.lens.render_camera(scene.camera)), scene.geometry(), people)
        rendered = backend.render(people)
    finally:
        backend.close()
    assert rendered.depth.shape == camera.effects.render_size[::-1]            # the wider pinhole render
    frame = camera.process(rendered, 0)
    camera.close()
    assert frame.depth.shape == (120, 160) and frame.rgb.shape == (120, 160, 3)
    for name in ("depth", "instance", "semantic"):
        out, src = getattr(frame, name), getattr(rendered, name)
        assert out.dtype == src.dtype
        assert set(np.unique(out).tolist()) <= set(np.unique(src).tolist()), name   # copied, never blended
