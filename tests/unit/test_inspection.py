"""synthgen inspect and the colourization helpers, on fake datasets (no Blender)."""

import cv2
import numpy as np
import pytest

from synthgen.tools import colorize
from synthgen.cli import main
from synthgen.dataset import open_dataset
from synthgen.tools.inspect import DepthStats, inspect_dataset
from synthgen.testing import write_fake_dataset


@pytest.fixture
def dataset(tmp_path):
    """3 sequences at 12:00 (day), 20:30 (twilight), 23:00 (night), 2 frames each, 40x30."""
    return write_fake_dataset(tmp_path / "ds", sequences=3, frames=2, width=40, height=30, people=3,
                              visible_fraction=True)


def test_inspect_writes_pictures_and_statistics(dataset, tmp_path):
    result = inspect_dataset(dataset, out=tmp_path / "insp", samples=4)
    names = sorted(p.name for p in result.files)
    assert names == ["cameras.png", "contact_sheet.png", "depth_histogram.png", "people.png", "world.json",
                     "world.png"]
    for p in (p for p in result.files if p.suffix == ".png"):
        img = cv2.imread(str(p), cv2.IMREAD_COLOR)
        assert img is not None and img.shape[0] > 100 and img.shape[1] > 300
    sheet = cv2.imread(str(tmp_path / "insp" / "contact_sheet.png"))
    assert sheet.shape[1] == 5 * 320 + 6 * 4                     # 40 px frames are shown 8x as 320 px tiles
    assert sheet.shape[0] > 4 * 240                              # 4 sample rows, plus titles and legends
    assert result.frames == 6 and result.sequences == 3 and result.resolution == (40, 30)
    assert result.periods == {"day": 2, "twilight": 2, "night": 2}
    assert list(result.depth) == ["day", "twilight", "night"]
    assert result.visible_measure == "visible_fraction"
    np.testing.assert_array_equal(result.people_per_frame, [4] * 6)
    np.testing.assert_array_equal(result.visible_per_frame, [3] * 6)

    # exact sky / ROI counts and percentiles within the histogram's resolution
    ds = open_dataset(dataset)
    depths = np.stack([f.depth for f in ds])
    finite = depths[np.isfinite(depths)]
    total = result.all_depth
    assert total.sky == int((~np.isfinite(depths)).sum()) and total.pixels == depths.size
    assert total.beyond_roi == int((finite > 200).sum())
    for q, v in total.percentiles((5, 50, 95)).items():
        assert v == pytest.approx(np.percentile(finite, q), rel=0.03)
    table = result.table()
    for text in ("6 in 3 sequences", "40x30", "day 2, twilight 2, night 2", "sky fraction", "ROI <= 200 m"):
        assert text in table


def test_inspect_cli_default_out_max_frames_and_visible_pixels(tmp_path, capsys):
    root = write_fake_dataset(tmp_path / "ds", sequences=2, frames=2, width=32, height=24)   # no visible_fraction
    assert main(["inspect", str(root), "--samples", "2", "--max-frames", "3", "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "statistics on 3" in out and "people/frame" in out
    assert "visible_pixels  median" in out                    # the fallback without visible_fraction
    assert (root / "inspect" / "depth_histogram.png").is_file()
    assert main(["inspect", str(root), "--samples", "0"]) == 2
    assert main(["inspect", str(tmp_path / "missing"), "--quiet"]) == 2


def test_depth_stats_percentiles():
    s = DepthStats()
    d = np.geomspace(1, 1000, 10000).astype(np.float32).reshape(100, 100)
    d[0, :10] = np.inf
    s.add(d, 200.0)
    assert s.sky == 10 and s.pixels == 10000 and s.beyond_roi == int((d[np.isfinite(d)] > 200).sum())
    p = s.percentiles((50,))[50]
    assert p == pytest.approx(np.percentile(d[np.isfinite(d)], 50), rel=0.02)


def test_colorize_helpers():
    depth = np.array([[1.0, 10.0, 100.0, np.inf]], np.float32)
    rgb = colorize.colorize_depth(depth, 1.0, 100.0)
    assert rgb.shape == (1, 4, 3) and rgb.dtype == np.uint8
    assert rgb[0, 3].tolist() == [0, 0, 0]                         # sky black
    lut = colorize.turbo_lut()
    assert rgb[0, 0].tolist() == lut[0].tolist() and rgb[0, 2].tolist() == lut[255].tolist()
    assert rgb[0, 1].tolist() == lut[128].tolist()                 # log scale: 10 m is mid-way
    inst = np.array([[0, 5, 5, 300]], np.uint16)
    ci = colorize.colorize_instance(inst)
    assert ci[0, 0].tolist() == [0, 0, 0] and ci[0, 1].tolist() == ci[0, 2].tolist()
    assert ci[0, 1].tolist() != ci[0, 3].tolist() and tuple(ci[0, 3]) == colorize.instance_color(300)
    sem = colorize.colorize_semantic(np.array([[0, 2, 200]], np.uint8))
    assert sem[0, 1].tolist() == list(colorize.SEMANTIC_PALETTE[2])
    assert sem[0, 2].tolist() == list(colorize.UNKNOWN_COLOR)
    legend = colorize.semantic_legend(300)
    assert legend.shape[1] == 300 and legend.shape[0] % 22 == 0 and legend.shape[0] >= 44   # wraps
    over = colorize.roi_overlay(np.full((4, 4, 3), 100, np.uint8), np.eye(4, dtype=np.uint8) * 255,
                                boxes=[[0, 0, 2, 2]])
    assert over[0, 1].tolist() == [0, 255, 0] and over[3, 3].tolist() == [100, 100, 100]
    assert over[2, 1].tolist() != [100, 100, 100]                # outside the ROI: tinted
