"""synthgen.torch: FrameDataset items (shapes, dtypes, units), filters, and a DataLoader with collate_frames."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from torch.utils.data import DataLoader  # noqa: E402

import synthgen  # noqa: E402
from synthgen.errors import UsageError  # noqa: E402
from synthgen.testing import write_fake_dataset  # noqa: E402
from synthgen.torch import PASSES, FrameDataset, collate_frames  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
W, H = 32, 24


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    # 3 sequences x 2 frames; hours 12.0 / 20.5 / 23.0; 2 visible people + 1 invisible per frame
    return write_fake_dataset(tmp_path_factory.mktemp("torch") / "data", sequences=3, frames=2, width=W, height=H)


def test_item_layout_matches_the_numpy_reader(data):
    ds = FrameDataset(data)
    assert len(ds) == 6
    item = ds[0]
    frame = synthgen.open_dataset(data).frames()[0]
    expect = {"rgb": ((3, H, W), torch.float32), "depth": ((1, H, W), torch.float32),
              "instance": ((H, W), torch.int64), "semantic": ((H, W), torch.int64),
              "sky": ((1, H, W), torch.bool), "roi": ((1, H, W), torch.bool),
              "K": ((3, 3), torch.float32), "world_to_camera": ((4, 4), torch.float32)}
    for name, (shape, dtype) in expect.items():
        assert tuple(item[name].shape) == shape and item[name].dtype == dtype, name
    np.testing.assert_allclose(item["rgb"].numpy().transpose(1, 2, 0) * 255.0, frame.rgb, atol=1e-3)
    assert 0.0 <= item["rgb"].min() and item["rgb"].max() <= 1.0
    np.testing.assert_array_equal(item["depth"][0].numpy(), frame.depth)  # metres, +inf sky kept
    assert torch.isinf(item["depth"]).any()
    assert torch.equal(item["sky"], ~torch.isfinite(item["depth"]))
    np.testing.assert_array_equal(item["roi"][0].numpy(), frame.roi > 0)
    np.testing.assert_array_equal(item["instance"].numpy(), frame.instance)
    np.testing.assert_array_equal(item["semantic"].numpy(), frame.semantic)
    np.testing.assert_allclose(item["K"].numpy(), frame.K, rtol=1e-6)
    np.testing.assert_allclose(item["world_to_camera"].numpy(), frame.world_to_camera)
    assert item["people"] == frame.meta["people"] and len(item["people"]) == 3
    assert item["key"] == (0, 0) and ds[5]["key"] == (2, 1)
    assert not ds.frames[0]._cache  # the adapter does not keep the arrays it read cached


def test_filters_passes_and_transform(data):
    assert [it["key"] for it in FrameDataset(data, sequences=1)] == [(1, 0), (1, 1)]
    assert [it["key"][0] for it in FrameDataset(data, sequences=[0, 2])] == [0, 0, 2, 2]
    assert {it["key"][0] for it in FrameDataset(data, hours=(20.0, 23.5))} == {1, 2}
    assert {it["key"][0] for it in FrameDataset(data, hours=(22.0, 13.0))} == {0, 2}  # wraps midnight
    assert len(FrameDataset(data, min_people=2)) == 6 and len(FrameDataset(data, min_people=3)) == 0
    opened = synthgen.open_dataset(data)
    ds = FrameDataset(opened, passes=("depth",), transform=lambda it: {**it, "depth": it["depth"].clamp(max=50.0)})
    item = ds[0]
    assert set(item) == {"depth", "K", "world_to_camera", "people", "key"} and item["depth"].max() == 50.0
    with pytest.raises(UsageError, match="'normals'"):
        FrameDataset(data, passes=("rgb", "normals"))
    assert set(PASSES) == {"rgb", "depth", "instance", "semantic", "sky", "roi"}


def test_dataloader_with_collate_frames(data):
    loader = DataLoader(FrameDataset(data), batch_size=4, shuffle=False, collate_fn=collate_frames)
    batches = list(loader)
    assert [len(b["key"]) for b in batches] == [4, 2]
    b = batches[0]
    assert b["rgb"].shape == (4, 3, H, W) and b["rgb"].dtype == torch.float32
    assert b["depth"].shape == (4, 1, H, W) and b["sky"].shape == (4, 1, H, W) and b["roi"].dtype == torch.bool
    assert b["instance"].shape == (4, H, W) and b["semantic"].dtype == torch.int64
    assert b["K"].shape == (4, 3, 3) and b["world_to_camera"].shape == (4, 4, 4)
    assert isinstance(b["people"], list) and len(b["people"]) == 4
    assert all(isinstance(p, list) and {"id", "bbox"} <= set(p[0]) for p in b["people"])
    assert b["key"] == [(0, 0), (0, 1), (1, 0), (1, 1)]


def test_dataloader_workers(data):
    loader = DataLoader(FrameDataset(data, passes=("rgb",)), batch_size=3, num_workers=2,
                        collate_fn=collate_frames)
    assert sorted(k for b in loader for k in b["key"]) == [(s, f) for s in range(3) for f in range(2)]


def test_import_synthgen_does_not_import_torch():
    code = "import sys, synthgen; assert 'torch' not in sys.modules and 'synthgen.torch' not in sys.modules"
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
