"""The issue's check: an anny crowd renders to a dataset that verifies, with joints inside boxes."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np

from synthgen.core.labels import COCO_KEYPOINTS


def test_anny_render_verifies_and_visible_joints_lie_in_their_box(anny_ready, tmp_path):
    out = tmp_path / "ds"
    cmd = [sys.executable, "-m", "synthgen", "render", "--people", "anny", "--crowd", "60", "--hours", "day",
           "--sequences", "2", "--frames", "3", "--resolution", "320x240", "--samples", "4", "--seed", "11",
           "--out", str(out), "--quiet"]
    subprocess.run(cmd, check=True, capture_output=True)
    subprocess.run([sys.executable, "-m", "synthgen", "verify", str(out)], check=True, capture_output=True)
    checked, heights = 0, []
    for meta_path in sorted(out.glob("sequences/*/meta/*.json")):
        meta = json.loads(meta_path.read_text())
        for p in meta["people"]:
            heights.append(p["height"])
            assert p["body"]["model"] == "anny"
            if p["visible_pixels"] < 200:
                continue
            x0, y0, x1, y1 = p["bbox"]
            ax0, ay0, ax1, ay1 = p["bbox_amodal"]
            assert ax0 <= x0 and ay0 <= y0 and ax1 >= x1 and ay1 >= y1
            for name in COCO_KEYPOINTS:
                u, v, flag = p["joints_2d"][name]
                if flag == "visible":
                    checked += 1
                    assert x0 - 0.5 <= u <= x1 - 0.5 and y0 - 0.5 <= v <= y1 - 0.5, (meta_path, p["id"], name)
    assert checked > 0
    assert min(heights) < 1.3 and max(heights) > 1.85
    scene = json.loads((out / "sequences/0000/scene.json").read_text())
    assert all("body" in p for p in scene["people"])
