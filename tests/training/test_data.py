"""DepthDataset: shapes, nearest-neighbour depth, masks, seeded augmentation, bad folders."""

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from synthgen import open_dataset  # noqa: E402

from training.data.dataset import DepthDataset, epoch_batches  # noqa: E402
from training.data.resize import resize_sample  # noqa: E402
from training.data.sample import DepthSample  # noqa: E402
from training.data.synthgen import SynthgenSource  # noqa: E402
from training.encoding import DepthEncoding  # noqa: E402
from synthgen.errors import UsageError  # noqa: E402


def test_items(fake_data):
    src = SynthgenSource(fake_data)
    assert len(src) == 4 and src.roi_max_depth == 20.0
    enc = DepthEncoding("linear", src.roi_max_depth)
    item = DepthDataset(src, 32, enc)[0]
    assert item["rgb"].shape == (3, 32, 32) and item["rgb"].dtype == torch.float32
    assert -1.0 <= item["rgb"].min() and item["rgb"].max() <= 1.0
    assert item["depth"].shape == item["mask"].shape == item["depth_m"].shape == (1, 32, 32)
    assert set(item["mask"].unique().tolist()) <= {0.0, 1.0}
    m = item["mask"].bool()
    # sky and beyond-ROI pixels are out of the mask and encode to +1
    dm = item["depth_m"]
    assert torch.isinf(dm).any() and not m[torch.isinf(dm)].any()
    assert (dm[m] <= 20.0).all() and (item["depth"][~m] == 1.0).all()
    torch.testing.assert_close(enc.decode(item["depth"][m]), dm[m])


def test_nearest_resize_never_invents_depth(fake_data8):
    frame = open_dataset(fake_data8).frames()[0]
    s = DepthSample(frame.rgb, frame.depth, frame.roi > 0, frame.key)
    for mode in ("squash", "crop"):
        r = resize_sample(s, 32, mode)
        assert r.depth.shape == (32, 32) and r.rgb.shape == (32, 32, 3)
        assert set(np.unique(r.depth)) <= set(np.unique(s.depth))  # only copied values (incl. +inf)
        assert np.isinf(r.depth).any()
        assert not (r.valid & ~np.isfinite(r.depth)).any()


def test_augmentation_is_seeded(fake_data):
    src = SynthgenSource(fake_data)
    enc = DepthEncoding("linear", 20.0)
    ds = DepthDataset(src, 64, enc, flip_horizontal=True, augment=True, seed=3)
    a, b = ds[(5, 2)], ds[(5, 2)]
    torch.testing.assert_close(a["rgb"], b["rgb"], rtol=0, atol=0)
    plain = DepthDataset(src, 64, enc)[2]["rgb"]
    flipped = [not torch.equal(ds[(e, 2)]["rgb"], plain) for e in range(12)]
    assert any(flipped) and not all(flipped)
    for e in range(12):  # a flip is a flip of RGB, depth and mask together
        it = ds[(e, 2)]
        if not torch.equal(it["rgb"], plain):
            torch.testing.assert_close(it["rgb"], plain.flip(-1))


def test_epoch_batches_deterministic():
    a = epoch_batches(10, 4, seed=1, epoch=2)
    assert a == epoch_batches(10, 4, seed=1, epoch=2) and [len(b) for b in a] == [4, 4, 2]
    assert sorted(i for b in a for _, i in b) == list(range(10))
    assert a != epoch_batches(10, 4, seed=1, epoch=3)


def test_bad_folders(tmp_path):
    with pytest.raises(UsageError, match="no such directory"):
        SynthgenSource(tmp_path / "nope")
    with pytest.raises(UsageError, match="not a synthgen dataset"):
        SynthgenSource(tmp_path)
    from synthgen.dataset import format as fmt

    fmt.write_json(tmp_path / fmt.DATASET_FILE, fmt.dataset_header({}, 20.0))
    with pytest.raises(UsageError, match="no completed frame"):
        SynthgenSource(tmp_path)


def test_synthgen_source_splits_by_build(tmp_path):
    import json

    from synthgen.testing import write_fake_dataset

    root = write_fake_dataset(tmp_path / "ds", sequences=10, frames=1)
    header = json.loads((root / "dataset.json").read_text())
    header["config"]["views"] = 2
    (root / "dataset.json").write_text(json.dumps(header))
    train, test = SynthgenSource(root, "train"), SynthgenSource(root, "test")
    assert len(train) == 8 and len(test) == 2
    builds = lambda src: {f.sequence // 2 for f in src.frames}   # noqa: E731
    assert builds(train).isdisjoint(builds(test))
    assert len(SynthgenSource(root)) == 10


def test_subsample_views_takes_whole_sequences(fake_data8):
    from synthgen.errors import UsageError
    from training.data.subset import subsample_views
    from training.data.synthgen import SynthgenSource

    src = SynthgenSource(fake_data8)
    groups = {src.group(i) for i in range(len(src))}
    assert groups == {"sequence 0", "sequence 1"}  # no build in meta: a sequence is a group
    sub = subsample_views(src, 4)
    assert len(sub) == 4 and sub.n_groups == 1 and len({src.group(i) for i in sub.indices}) == 1
    assert sub.intrinsics(0) == src.intrinsics(sub.indices[0])
    assert subsample_views(src, 5).n_groups == 2 and len(subsample_views(src, 5)) == 5
    assert subsample_views(src, 4).indices == sub.indices  # seeded
    with pytest.raises(UsageError, match="--views 9: the pre-training set"):
        subsample_views(src, 9)


def _with_presets(root, preset_of_sequence):
    """Rewrite each frame's meta ``scene`` (the fake writer records ``fake``)."""
    import json
    from pathlib import Path

    for path in sorted(Path(root).glob("sequences/*/meta/*.json")):
        meta = json.loads(path.read_text())
        meta["scene"] = preset_of_sequence(meta["sequence"])
        path.write_text(json.dumps(meta))
    return root


def test_hold_out_preset_leaves_out_its_builds_before_views(tmp_path):
    from synthgen.testing import write_fake_dataset
    from training.data.subset import subsample_views
    from training.data.synthgen import SynthgenSource
    from training.experiment.plan import _hold_out

    root = _with_presets(write_fake_dataset(tmp_path / "ds", sequences=6, frames=2),
                         lambda s: "park" if s % 3 == 0 else "plaza")
    synth = {"outdoor": SynthgenSource(root)}
    assert _hold_out(synth, "park") == {"preset": "park", "removed": {"outdoor": 4}}
    kept = synth["outdoor"]
    assert len(kept) == 8 and kept.n_groups == 4
    assert {kept.preset(i) for i in range(len(kept))} == {"plaza"}
    assert {kept.group(i) for i in range(len(kept))} == {"sequence 1", "sequence 2", "sequence 4", "sequence 5"}
    assert subsample_views(kept, 4).n_groups == 2          # --views cuts what the hold-out left
    from training.experiment.report import _render_configs  # the report still finds the render config
    assert _render_configs(subsample_views(kept, 4)) == _render_configs(SynthgenSource(root)) != [{}]
    with pytest.raises(UsageError, match="--hold-out-preset street: no pre-training frame uses it "
                                         r"\(presets there: park, plaza\)"):
        _hold_out({"outdoor": SynthgenSource(root)}, "street")
    only_park = _with_presets(write_fake_dataset(tmp_path / "park", sequences=2, frames=1), lambda s: "park")
    with pytest.raises(UsageError, match="every frame of the outdoor pre-training set is park"):
        _hold_out({"outdoor": SynthgenSource(only_park)}, "park")
    assert _hold_out({"outdoor": SynthgenSource(root)}, None) is None
