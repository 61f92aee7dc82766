"""World statistics of ``synthgen inspect`` (sky / ROI / far field, depth, preset and weather mix)
on fake datasets with known fractions (no Blender)."""

import json

import cv2
import numpy as np
import pytest

from synthgen.cli import main
from synthgen.dataset import format as fmt
from synthgen.testing import write_fake_dataset, write_frame, write_header
from synthgen.tools.inspect import inspect_dataset
from synthgen.tools.world_stats import WorldStats, frame_preset, frame_weather

W, H = 20, 10     # 200 pixels a frame: 2 pixels = 1 %


def _depth(sky: int, far: int, near: float = 10.0, far_m: float = 350.0) -> np.ndarray:
    """A W x H frame whose first ``sky`` pixels are sky, the next ``far`` at ``far_m``, the rest at ``near``."""
    d = np.full(W * H, near, np.float32)
    d[:sky] = np.inf
    d[sky:sky + far] = far_m
    return d.reshape(H, W)


#: (sky px, beyond-ROI px, preset, weather in meta) of the 5 frames of the fake dataset
FRAMES = [(40, 0, "festival_entrance", None),                              # 20 % sky, no far field
          (2, 20, "festival_entrance", None),                              # 1 % sky (counts), 10 % far
          (1, 1, "plaza", {"kind": "fog", "fog_density": 0.02}),           # 0.5 % each: neither counts
          (0, 60, "street", {"kind": "rain", "rain_rate": 0.5}),           # 30 % far
          (0, 0, "street", {"kind": "clear"})]


@pytest.fixture
def world_dataset(tmp_path):
    root = tmp_path / "ds"
    write_header(root, W, H)
    for f, (sky, far, preset, weather) in enumerate(FRAMES):
        meta = write_frame(root, 0, f, _depth(sky, far), np.zeros((H, W), np.uint16))
        meta["scene"] = preset
        if weather is not None:
            meta["weather"] = weather
        fmt.write_json(fmt.pass_path(root, 0, f, "meta"), meta)
    return root


def test_fractions_frame_shares_and_mixes_are_exact(world_dataset, tmp_path):
    result = inspect_dataset(world_dataset, out=tmp_path / "insp", samples=2)
    w = result.world
    pixels = len(FRAMES) * W * H
    sky, far = sum(f[0] for f in FRAMES), sum(f[1] for f in FRAMES)
    assert (w.frames, w.pixels) == (5, pixels)
    assert (w.sky, w.beyond_roi, w.roi) == (sky, far, pixels - sky - far)
    assert w.fraction("sky") == pytest.approx(43 / 1000)
    assert w.fraction("beyond_roi") == pytest.approx(81 / 1000)
    assert w.fraction("roi") + w.fraction("sky") + w.fraction("beyond_roi") == pytest.approx(1.0)
    assert (w.frames_with_sky, w.frames_with_beyond) == (2, 2)          # frames 0, 1 and 1, 3
    assert w.frame_share("sky") == pytest.approx(0.4) and w.frame_share("beyond_roi") == pytest.approx(0.4)
    assert w.sky_per_frame == pytest.approx([0.2, 0.01, 0.005, 0.0, 0.0])
    assert w.presets == {"festival_entrance": 2, "plaza": 1, "street": 2}
    assert w.weather == {"clear": 3, "fog": 1, "rain": 1}             # absent weather is clear

    names = sorted(p.name for p in result.files)
    assert {"world.png", "world.json"} <= set(names)
    img = cv2.imread(str(tmp_path / "insp" / "world.png"))
    assert img is not None and img.shape[1] >= 1000 and img.shape[0] >= 300
    saved = json.loads((tmp_path / "insp" / "world.json").read_text())
    assert saved["fractions"]["sky"] == pytest.approx(0.043)
    assert saved["frame_shares"]["beyond_roi"] == {"share": 0.4, "frames": 2, "target": 0.2}
    assert saved["weather"] == {"clear": 3, "fog": 1, "rain": 1}
    assert saved["roi_max_depth"] == 200.0

    table = result.table()
    assert "sky 4.30%, ROI 87.60%, finite beyond 200 m 8.10%" in table
    assert "40.0% of frames (2/5) have >= 1% sky (issue #13 target >= 40%)" in table
    assert "40.0% of frames (2/5) have >= 1% finite depth > 200 m (issue #13 target >= 20%)" in table
    assert "festival_entrance 2 (40%), street 2 (40%), plaza 1 (20%)" in table
    assert "clear 3 (60%), fog 1 (20%), rain 1 (20%)" in table


def test_depth_percentiles_match_numpy_within_the_bin_width(tmp_path):
    rng = np.random.default_rng(3)
    stats = WorldStats(200.0)
    depths = []
    for _ in range(4):
        d = np.exp(rng.uniform(np.log(2.0), np.log(3000.0), (30, 40))).astype(np.float32)
        d[:3] = np.inf
        stats.add(d, None, {})
        depths.append(d)
    finite = np.concatenate([d[np.isfinite(d)] for d in depths])
    pct = stats.percentiles()
    assert list(pct) == [5, 25, 50, 75, 95]
    for q, v in pct.items():
        assert v == pytest.approx(np.percentile(finite, q), rel=0.02)
    assert stats.beyond_roi == int((finite > 200).sum())


def test_the_stored_roi_mask_is_what_counts(tmp_path):
    stats = WorldStats(200.0)
    depth = _depth(0, 0)
    roi = np.zeros((H, W), np.uint8)
    roi[:, :5] = 255
    stats.add(depth, roi, {})
    assert stats.roi == 5 * H and stats.fraction("roi") == pytest.approx(0.25)
    stats.add(depth, None, {})                                          # no mask: finite depth <= roi_max_depth
    assert stats.roi == 5 * H + W * H


def test_roi_max_depth_comes_from_the_dataset(tmp_path):
    root = tmp_path / "ds"
    write_header(root, W, H, roi_max_depth=50.0)
    write_frame(root, 0, 0, _depth(0, 0, near=10.0), np.zeros((H, W), np.uint16), roi_max_depth=50.0)
    write_frame(root, 0, 1, _depth(0, 100, near=10.0, far_m=80.0), np.zeros((H, W), np.uint16),
                roi_max_depth=50.0)
    w = inspect_dataset(root, out=tmp_path / "insp", samples=1).world
    assert w.roi_max_depth == 50.0 and w.beyond_roi == 100 and w.roi == 300
    assert w.presets == {"fake": 2} and w.weather == {"clear": 2}


def test_meta_keys():
    assert frame_preset({"scene": "plaza"}) == "plaza"
    assert frame_preset({"preset": {"name": "street"}}) == "street"
    assert frame_preset({}) == "?"
    assert frame_weather({}) == "clear" and frame_weather({"weather": None}) == "clear"
    assert frame_weather({"weather": {"kind": "fog"}}) == "fog"
    assert frame_weather({"weather": "rain"}) == "rain"


def test_empty_stats_are_undefined_not_zero():
    stats = WorldStats(200.0)
    d = stats.to_dict()
    assert d["fractions"]["sky"] is None and d["depth_percentiles_m"]["p50"] is None
    assert stats.table_rows() == []
    json.dumps(d, allow_nan=False)


def test_cli_prints_the_world_rows(tmp_path, capsys):
    root = write_fake_dataset(tmp_path / "ds", sequences=2, frames=2, width=32, height=24)
    assert main(["inspect", str(root), "--samples", "2", "--quiet"]) == 0
    out = capsys.readouterr().out
    for text in ("world pixels", "sky frames", "far frames", "presets", "fake 4 (100%)",
                 "clear 4 (100%)", "world.png", "world.json"):
        assert text in out
    assert (root / "inspect" / "world.png").is_file()
