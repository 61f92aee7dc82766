"""A rendered walking-crowd sequence: stable ids, static background, joints inside boxes."""

from __future__ import annotations

import numpy as np
import pytest

from synthgen import open_dataset
from synthgen.render.config import RenderConfig
from synthgen.render.pipeline import render_dataset

FRAMES = 30


@pytest.fixture(scope="module")
def sequence(tmp_path_factory):
    out = tmp_path_factory.mktemp("seq") / "ds"
    render_dataset(RenderConfig(out=str(out), crowd=50, hours="day", sequences=1, frames=FRAMES,
                                resolution=(96, 72), samples=1, seed=3), progress=False)
    return open_dataset(out).frames()


def test_ids_stable_and_camera_static(sequence):
    assert len(sequence) == FRAMES
    ids = [sorted(p["id"] for p in f.meta["people"]) for f in sequence]
    assert all(i == ids[0] for i in ids)
    assert all(f.meta["world_to_camera"] == sequence[0].meta["world_to_camera"] for f in sequence)
    assert all(f.meta["K"] == sequence[0].meta["K"] for f in sequence)


def test_static_background_depth_is_identical(sequence):
    background = np.ones(sequence[0].depth.shape, dtype=bool)
    for f in sequence:
        background &= f.instance == 0
    # pixels no person ever covers, away from any person's edge (shadows don't change depth)
    from scipy import ndimage

    anyone = ~background
    background &= ~ndimage.binary_dilation(anyone, iterations=1)
    assert background.mean() > 0.5
    first = sequence[0].depth[background]
    for f in sequence[1:]:
        np.testing.assert_array_equal(f.depth[background], first)


def test_visible_joints_inside_their_bbox(sequence):
    checked = 0
    for f in sequence:
        for p in f.meta["people"]:
            if p["bbox"] is None:
                assert all(flag != "visible" for _, _, flag in p["joints_2d"].values())
                continue
            x0, y0, x1, y1 = p["bbox"]
            for name, (u, v, flag) in p["joints_2d"].items():
                if flag == "visible":
                    col, row = int(np.floor(u + 0.5)), int(np.floor(v + 0.5))
                    assert x0 <= col < x1 and y0 <= row < y1, (f.key, p["id"], name)
                    assert f.instance[row, col] == p["id"]
                    checked += 1
            assert len(p["joints_3d"]) >= 17 and set(p["joints_3d"]) == set(p["joints_2d"])
    assert checked > 50


def test_velocity_and_visibility_annotations(sequence):
    dt = 1.0 / 10.0
    for a, b in zip(sequence, sequence[1:]):
        pa = {p["id"]: np.array(p["position"]) for p in a.meta["people"]}
        for p in b.meta["people"]:
            assert np.linalg.norm(np.array(p["position"]) - pa[p["id"]]) <= 2.5 * dt + 1e-9
            assert 0.0 <= p["visible_fraction"] <= 1.0
            assert isinstance(p["truncated"], bool)
