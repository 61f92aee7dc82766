"""``--camera cctv`` with Cycles (one tiny render): labels follow the saved lens, annotations are the
distorted ones, the scene is the clean one, and ``synthgen verify`` passes."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from synthgen import open_dataset
from synthgen.dataset.verify import verify_dataset
from synthgen.render.annotate import TORSO_CENTRE_HEIGHT
from synthgen.render.config import RenderConfig
from synthgen.render.pipeline import render_dataset

CONFIG = dict(crowd=30, hours="day", frames=2, sequences=1, resolution=(160, 120), samples=2, seed=7)


@pytest.fixture(scope="module")
def pair(tmp_path_factory):
    root = tmp_path_factory.mktemp("cctv_cycles")
    out = {}
    for camera in ("clean", "cctv"):
        render_dataset(RenderConfig(out=str(root / camera), camera=camera, **CONFIG), progress=False)
        out[camera] = open_dataset(root / camera)
    return out["clean"], out["cctv"]


def test_cctv_labels_follow_the_lens_and_the_boxes(pair):
    clean, cctv = pair
    ious, rel, checked = [], [], 0
    for a, b in zip(clean.frames(), cctv.frames()):
        m = b.meta
        assert m["K"] == a.meta["K"] and m["world_to_camera"] == a.meta["world_to_camera"]
        K, dist, T = np.array(m["K"]), np.array(m["dist"]), np.array(m["world_to_camera"])
        w, h = m["width"], m["height"]
        u, v = np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64))
        seen = cv2.undistortPoints(np.stack([u.ravel(), v.ravel()], 1)[:, None], K, dist, P=K)[:, 0]
        col, row = np.floor(seen[:, 0] + 0.5).astype(int), np.floor(seen[:, 1] + 0.5).astype(int)
        inside = ((col >= 0) & (col < w) & (row >= 0) & (row < h)).reshape(h, w)
        col, row = np.clip(col, 0, w - 1).reshape(h, w), np.clip(row, 0, h - 1).reshape(h, w)
        source_ids, source_depth = a.instance[row, col], a.depth[row, col]
        for p in m["people"]:
            mine, theirs = (b.instance == p["id"]) & inside, (source_ids == p["id"]) & inside
            if theirs.sum() >= 20:
                ious.append((mine & theirs).sum() / (mine | theirs).sum())
            if p["bbox"] is None or p["visible_pixels"] < 20:
                continue
            torso = np.array(p["position"]) + [0, 0, TORSO_CENTRE_HEIGHT * p["height"]]
            (tu, tv), = cv2.projectPoints((T[:3, :3] @ torso + T[:3, 3])[None], np.zeros(3), np.zeros(3),
                                          K, dist)[0][:, 0]
            c, r = int(np.floor(tu + 0.5)), int(np.floor(tv + 0.5))
            if 0 <= c < w and 0 <= r < h:
                x0, y0, x1, y1 = p["bbox"]
                assert x0 <= c < x1 and y0 <= r < y1, p["id"]
                checked += 1
        both = inside & np.isfinite(b.depth) & np.isfinite(source_depth)
        rel.append(np.abs(b.depth[both] - source_depth[both]) / source_depth[both])
        assert np.abs(a.rgb.astype(int) - b.rgb.astype(int)).mean() > 5
    assert len(ious) >= 5 and np.median(ious) >= 0.9, ious
    assert np.median(np.concatenate(rel)) <= 0.01
    assert checked >= 5
    report = verify_dataset(cctv.root, workers=1)
    assert report.ok, report.format()
