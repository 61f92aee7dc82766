"""End-to-end: ``synthgen render`` writes the documented layout with consistent ground truth."""

from __future__ import annotations

import json

import numpy as np
import pytest

from synthgen.dataset import format as fmt
from synthgen import open_dataset
from synthgen.render.annotate import TORSO_CENTRE_HEIGHT, instance_boxes
from synthgen.core.camera import pixel_index, project
from synthgen.render.config import RenderConfig
from synthgen.render.pipeline import render_dataset

CONFIG = dict(crowd=30, hours="day", frames=2, sequences=1, resolution=(160, 120), samples=2, seed=7)


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    out = tmp_path_factory.mktemp("render") / "ds"
    summary = render_dataset(RenderConfig(out=str(out), **CONFIG), progress=False)
    assert summary.rendered == 2
    return open_dataset(out)


def test_layout_and_manifest(dataset):
    root = dataset.root
    header = json.loads((root / "dataset.json").read_text())
    assert header["format_version"] == fmt.FORMAT_VERSION
    assert header["config"]["crowd"] == 30 and header["roi_max_depth"] == 200.0
    assert header["class_map"]["0"] == "sky" and header["class_map"]["2"] == "person"
    lines = (root / "manifest.jsonl").read_text().splitlines()
    assert [(json.loads(l)["sequence"], json.loads(l)["frame"]) for l in lines] == [(0, 0), (0, 1)]
    assert (root / "sequences/0000/scene.json").is_file()
    for frame in dataset.frames():
        for name in (*fmt.PASSES, "meta"):
            assert frame.path(name).is_file(), frame.path(name)
        assert frame.rgb.shape == (120, 160, 3) and frame.rgb.dtype == np.uint8
        assert frame.depth.dtype == np.float32 and frame.instance.dtype == np.uint16
        assert frame.semantic.dtype == np.uint8
    assert not list(root.rglob(".*.tmp*")), "temporary files left behind"


def test_sky_and_roi_follow_depth(dataset):
    for frame in dataset.frames():
        depth = frame.depth
        assert not np.isnan(depth).any()
        np.testing.assert_array_equal(frame.sky == 255, ~np.isfinite(depth))
        np.testing.assert_array_equal(frame.roi == 255, np.isfinite(depth) & (depth <= dataset.roi_max_depth))
        assert (frame.sky == 255).any(), "this camera sees the sky"
        np.testing.assert_array_equal(frame.semantic[~np.isfinite(depth)], 0)
        assert (frame.semantic[frame.instance > 0] == 2).all()


def test_people_annotations_match_the_passes(dataset):
    checked = 0
    for frame in dataset.frames():
        meta = frame.meta
        K, T = frame.K, frame.world_to_camera
        people = meta["people"]
        assert len(people) == 30 and sorted(p["id"] for p in people) == list(range(1, 31))
        boxes = instance_boxes(frame.instance)
        assert set(boxes) <= {p["id"] for p in people}
        for person in people:
            box = boxes.get(person["id"])
            assert person["bbox"] == (box[0] if box else None)
            assert person["visible_pixels"] == (box[1] if box else 0)
            assert person["position"][2] == 0.0
            if person["bbox"] is None:
                continue
            assert 0 < person["visible_fraction"] <= 1.0
            x0, y0, x1, y1 = person["bbox"]
            for name, (u, v, flag) in person["joints_2d"].items():
                if flag == "visible":
                    assert x0 <= u + 0.5 < x1 + 1 and y0 <= v + 0.5 < y1 + 1, (person["id"], name)
            torso = np.array(person["position"]) + [0, 0, TORSO_CENTRE_HEIGHT * person["height"]]
            uv, z = project(torso[None], K, T)
            col, row = pixel_index(uv)[0]
            inside_image = 0 <= col < frame.meta["width"] and 0 <= row < frame.meta["height"]
            if person["visible_pixels"] < 20 or not inside_image:
                continue   # a hand or a head peeking out, or cut off by the image border
            assert x0 <= col < x1 and y0 <= row < y1, person["id"]
            if frame.instance[row, col] == person["id"]:
                # the surface is in front of the torso centre by at most the body's half depth,
                # plus the pixel footprint at that distance
                assert abs(frame.depth[row, col] - z[0]) < 0.3 + 2 * z[0] / K[0, 0], person["id"]
                checked += 1
    assert checked >= 5


def test_same_seed_gives_identical_ground_truth(dataset, tmp_path):
    out = tmp_path / "again"
    render_dataset(RenderConfig(out=str(out), **CONFIG), progress=False)
    for frame in range(CONFIG["frames"]):
        for name in ("depth", "instance", "semantic", "meta"):
            a = fmt.pass_path(dataset.root, 0, frame, name).read_bytes()
            b = fmt.pass_path(out, 0, frame, name).read_bytes()
            assert a == b, (frame, name)
    assert (dataset.root / "sequences/0000/scene.json").read_bytes() == (out / "sequences/0000/scene.json").read_bytes()


def test_scene_json_round_trips(dataset):
    from synthgen.scene.model import Scene

    data = json.loads((dataset.root / "sequences/0000/scene.json").read_text())
    assert Scene.from_dict(data).to_dict() == data


def test_scene_json_re_renders_identically(dataset):
    """The saved scene model alone rebuilds the same triangles: same depth and ids, bit for bit."""
    from synthgen.backends import RenderSettings, get_backend
    from synthgen.scene.model import Scene, people_geometry

    scene = Scene.from_dict(json.loads((dataset.root / "sequences/0000/scene.json").read_text()))
    people = people_geometry(scene, 1)   # primitive or anny bodies alike
    backend = get_backend("cycles")(RenderSettings(160, 120, samples=1))
    try:
        backend.build(scene, scene.geometry(), people)
        result = backend.render(people)
    finally:
        backend.close()
    frame = dataset.frames()[1]
    np.testing.assert_array_equal(result.depth, frame.depth)
    np.testing.assert_array_equal(result.instance, frame.instance)
    np.testing.assert_array_equal(result.semantic, frame.semantic)
