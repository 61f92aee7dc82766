"""Real-data loaders: NYU .mat layout and splits, depth encodings of pair folders, nyu2_mini."""

import cv2
import numpy as np
import pytest

torch = pytest.importorskip("torch")

from training.data.dataset import DepthDataset  # noqa: E402
from training.encoding import DepthEncoding  # noqa: E402
from synthgen.errors import DataError, UsageError  # noqa: E402
from training.data.decode import decode_depth  # noqa: E402
from training.data.nyu_mat import NyuMatSource  # noqa: E402
from training.data.nyu_mini import NyuMiniSource  # noqa: E402
from training.data.pairs import PairSource  # noqa: E402
from training.data.registry import detect_kind, open_source  # noqa: E402

H, W, N = 6, 8, 5


def _nyu_arrays():
    rng = np.random.default_rng(0)
    rgb = rng.integers(0, 256, (N, H, W, 3), dtype=np.uint8)
    depth = rng.uniform(0.5, 9.5, (N, H, W)).astype(np.float32)
    depth[1, 0, 0] = 0.0  # a missing measurement
    return rgb, depth


def _write_nyu_mat(path, rgb, depth, train=(1, 3, 4), test=(2, 5)):
    h5py = pytest.importorskip("h5py")
    with h5py.File(path, "w") as f:  # the documented layout: images (N, 3, W, H), depths (N, W, H)
        f["images"] = rgb.transpose(0, 3, 2, 1)
        f["depths"] = depth.transpose(0, 2, 1).astype(np.float64)
    with h5py.File(path.with_name("splits.mat"), "w") as f:  # MATLAB column vectors, 1-based
        f["trainNdxs"] = np.asarray(train, dtype=np.float64)[None]
        f["testNdxs"] = np.asarray(test, dtype=np.float64)[None]


def test_nyu_mat_round_trip_and_splits(tmp_path):
    rgb, depth = _nyu_arrays()
    mat = tmp_path / "nyu_depth_v2_labeled.mat"
    _write_nyu_mat(mat, rgb, depth)
    assert detect_kind(mat) == "nyu-mat"
    every = NyuMatSource(mat, "all")
    assert len(every) == N
    for i in range(N):
        s = every.load(i)
        assert s.rgb.shape == (H, W, 3) and s.rgb.dtype == np.uint8 and s.depth.shape == (H, W)
        np.testing.assert_array_equal(s.rgb, rgb[i])
        np.testing.assert_allclose(s.depth, depth[i], rtol=1e-6)
        assert s.key == f"nyu/{i + 1:04d}"
    assert not every.load(1).valid[0, 0] and every.load(1).valid.sum() == H * W - 1
    train, test = open_source(mat, "auto", "train"), open_source(mat, "nyu-mat", "test")
    assert [train.load(i).key for i in range(len(train))] == ["nyu/0001", "nyu/0003", "nyu/0004"]
    assert [test.load(i).key for i in range(len(test))] == ["nyu/0002", "nyu/0005"]
    np.testing.assert_array_equal(test.load(1).rgb, rgb[4])  # 1-based index 5 -> array row 4


def test_nyu_mat_errors(tmp_path):
    rgb, depth = _nyu_arrays()
    mat = tmp_path / "a.mat"
    _write_nyu_mat(mat, rgb, depth, train=(0, 1))
    with pytest.raises(DataError, match="1-based"):
        NyuMatSource(mat, "train")
    (tmp_path / "splits.mat").unlink()
    with pytest.raises(UsageError, match="splits.mat"):
        NyuMatSource(mat, "test")
    bad = tmp_path / "b.mat"
    bad.write_bytes(b"MATLAB 5.0 MAT-file")
    with pytest.raises(DataError, match="HDF5"):
        NyuMatSource(bad)


def test_depth_encodings_decode_to_metres(tmp_path):
    raw = np.array([[0, 1000, 5000], [256, 65535, 2500]], dtype=np.uint16)
    np.testing.assert_allclose(decode_depth(raw, "mm"), [[0, 1.0, 5.0], [0.256, 65.535, 2.5]], rtol=1e-6)
    np.testing.assert_allclose(decode_depth(raw, "tum"), [[0, 0.2, 1.0], [0.0512, 13.107, 0.5]], rtol=1e-6)
    np.testing.assert_allclose(decode_depth(raw, "kitti"), [[0, 1000 / 256, 5000 / 256], [1.0, 65535 / 256,
                                                            2500 / 256]], rtol=1e-6)
    f = decode_depth(np.array([[1.5, np.nan], [np.inf, -1.0]], np.float32), "float")
    np.testing.assert_array_equal(f, [[1.5, 0.0], [0.0, 0.0]])  # non-finite / negative -> 0 = invalid
    with pytest.raises(UsageError, match="integer"):
        decode_depth(np.ones((2, 2), np.float32), "mm")

    from synthgen.dataset.format import write_depth_exr

    rgb = np.full((4, 6, 3), 100, np.uint8)
    cases = {"mm": (np.uint16(2500), 2.5), "tum": (np.uint16(5000), 1.0), "kitti": (np.uint16(512), 2.0)}
    for fmt, (value, metres) in cases.items():
        d = tmp_path / fmt
        d.mkdir()
        cv2.imwrite(str(d / "image_0.png"), rgb)
        img = np.full((4, 6), value, np.uint16)
        img[0, 0] = 0
        cv2.imwrite(str(d / "depth_0.png"), img)
        s = PairSource(d, depth_format=fmt).load(0)
        assert s.depth[1, 1] == pytest.approx(metres) and s.depth.dtype == np.float32
        assert not s.valid[0, 0] and s.valid.sum() == 23
    d = tmp_path / "float"  # rgb/X.png + depth/X.{npy,exr} layout
    (d / "rgb").mkdir(parents=True)
    (d / "depth").mkdir()
    for name in ("a", "b"):
        cv2.imwrite(str(d / "rgb" / f"{name}.png"), rgb)
    np.save(d / "depth" / "a.npy", np.full((4, 6), 3.25, np.float32))
    write_depth_exr(d / "depth" / "b.exr", np.full((4, 6), 7.5, np.float32))
    npy = PairSource(d, "rgb/{id}.png", "depth/{id}.npy", "float")
    exr = PairSource(d, "rgb/{id}.png", "depth/{id}.exr", "float")
    assert len(npy) == len(exr) == 1 and npy.load(0).key == "a" and exr.load(0).key == "b"
    assert npy.load(0).depth[2, 2] == pytest.approx(3.25) and exr.load(0).depth[2, 2] == pytest.approx(7.5)
    with pytest.raises(UsageError, match="floats"):
        PairSource(d, "rgb/{id}.png", "depth/{id}.npy", "mm").load(0)
    with pytest.raises(UsageError, match="no RGB/depth pairs"):
        PairSource(tmp_path / "float" / "rgb")


def test_resize_keeps_metres_and_invalid_out(tmp_path):
    rgb = np.zeros((30, 40, 3), np.uint8)
    depth = np.tile(np.linspace(1000, 9000, 40, dtype=np.uint16), (30, 1))
    depth[:, :5] = 0  # invalid band
    cv2.imwrite(str(tmp_path / "image_0.png"), rgb)
    cv2.imwrite(str(tmp_path / "depth_0.png"), depth)
    src = PairSource(tmp_path)
    item = DepthDataset(src, 32, DepthEncoding("linear", 10.0), resize_mode="squash")[0]
    dm, mask = item["depth_m"][0].numpy(), item["mask"][0].numpy() > 0
    orig = set(np.round(src.load(0).depth.ravel(), 4))
    assert set(np.round(dm.ravel(), 4)) <= orig  # nearest: only original metres, nothing averaged
    assert (dm[~mask] == 0).all() and (dm[mask] > 0).all() and (~mask).any()


def test_nyu2_mini(nyu_mini):
    assert detect_kind(nyu_mini) == "nyu-mini"
    every = open_source(nyu_mini, "nyu-mini", "all")
    assert len(every) == 10
    train, test = nyu_mini_fixed(nyu_mini)
    assert [train.load(i).key for i in range(len(train))] == ["0", "1", "2", "3", "4", "5"]
    assert [test.load(i).key for i in range(len(test))] == ["6", "7", "8", "9"]
    lo, hi = [], []
    for i in range(len(every)):
        s = every.load(i)
        assert s.rgb.shape == (480, 640, 3) and s.rgb.dtype == np.uint8 and s.depth.shape == (480, 640)
        assert s.valid.all() and 0.7 <= s.depth.min() and s.depth.max() <= 10.0
        lo.append(s.depth.min())
        hi.append(s.depth.max())
    assert min(lo) < 1.0 and max(hi) > 9.0  # metres (not mm, not 8-bit truncated)


def nyu_mini_fixed(root):
    return NyuMiniSource(root, "train"), NyuMiniSource(root, "test")


# ----------------------------------------------------------------------------- nyu_v2_labeled, outdoor_lidar

def _real_samples(name):
    from pathlib import Path

    root = Path(__file__).resolve().parents[2].parent / "shared" / "real-samples" / name
    if not root.is_dir():
        pytest.skip(f"real samples not found at {root} (../shared/real-samples/{name})")
    return root


def test_nyu_labeled_split_orientation_and_bias(tmp_path):
    from training.data.nyu_labeled import NYU_LABELED_BIAS_M, NyuLabeledSource
    from training.data.overlap import check_no_overlap

    root = _real_samples("nyu_v2_labeled")
    assert detect_kind(root) == "nyu-labeled"
    train, test = open_source(root, "auto", "train"), open_source(root, "nyu-labeled", "test")
    assert len(train) == 795 and len(test) == 654 and not (train.nyu_indices & test.nyu_indices)
    assert [test.load(i).key for i in range(3)] == ["nyu/0001", "nyu/0002", "nyu/0009"]  # 0-based 0, 1, 8
    s = test.load(0)
    assert s.rgb.shape == (480, 640, 3) and s.depth.shape == (480, 640) and s.valid.all()
    assert s.depth.max() <= 10.0 and s.depth.min() > 0.7
    raw = NyuLabeledSource(root, "test", bias_correction=False).load(0)
    below = raw.depth < 10.0 - NYU_LABELED_BIAS_M
    np.testing.assert_allclose((s.depth - raw.depth)[below], NYU_LABELED_BIAS_M, atol=1e-5)
    # flipped back: matches nyu2_mini (the official orientation, uint16 mm) image for image
    mini = _real_samples("nyu2_mini")
    for k in (0, 2):  # nyu2_mini image_0 = NYU 0, image_2 = NYU 8
        m = NyuMiniSource(mini, "all").load(k)
        t = test.load(k)
        assert np.abs(t.rgb.astype(float) - m.rgb).mean() < 4.0
        assert abs(float(np.mean(t.depth - m.depth))) < 0.01  # unbiased after the +19.6 mm correction
        assert np.abs(t.rgb[:, ::-1].astype(float) - m.rgb).mean() > 10.0  # the stored mirror image does not match
    with pytest.raises(UsageError, match="share 4 NYU frame"):
        check_no_overlap(NyuMiniSource(mini, "test"), test)
    check_no_overlap(train, test)
    check_no_overlap(train, NyuMiniSource(mini, "all"))


def test_lidar_sparse_and_split():
    from training.data.lidar import LidarSource

    root = _real_samples("outdoor_lidar")
    assert detect_kind(root) == "lidar"
    every = open_source(root, "auto", None)
    train, test = LidarSource(root, "train"), LidarSource(root, "test")
    assert len(every) == 30 and len(train) == 9 and len(test) == 21
    assert {p[0] for p in train.pairs}.isdisjoint(p[0] for p in test.pairs)
    s = every.load(0)
    assert s.key == "ddad_s01_cam01_0" and s.rgb.shape == (608, 968, 3)
    assert 0.005 < s.valid.mean() < 0.02 and (s.depth[~s.valid] == 0).all()
    assert 5.0 <= s.depth[s.valid].min() and s.depth.max() < 230.0  # metres (1/256 m), see its README
    k = every.load(len(every) - 1)
    assert k.key.startswith("kitti_") and k.rgb.shape == (375, 1242, 3) and 0.15 < k.valid.mean() < 0.25
    assert every.intrinsics(0)[0] > 0 and every.default_max_depth == 80.0


def test_nyu_labeled_and_lidar_layouts(tmp_path):
    """Detection and loading on tiny look-alike folders (no real data needed)."""
    import json

    from training.data.lidar import LidarSource
    from training.data.nyu_labeled import NyuLabeledSource

    nyu = tmp_path / "nyu"
    nyu.mkdir()
    rgb = np.zeros((4, 6, 3), np.uint8)
    rgb[:, 0] = 255  # a white left column -> right column after the flip back
    for i in range(3):
        cv2.imwrite(str(nyu / f"image_{i}.jpg"), rgb, [cv2.IMWRITE_JPEG_QUALITY, 100])
        d = np.full((4, 6), 1000 + i, np.uint16)
        d[0, 0] = 10000
        cv2.imwrite(str(nyu / f"depth_{i}.png"), d)
    (nyu / "train.txt").write_text("0\n2\n")
    (nyu / "test.txt").write_text("1\n")
    assert detect_kind(nyu) == "nyu-labeled"
    src = NyuLabeledSource(nyu, "train")
    s = src.load(1)
    assert s.key == "nyu/0003" and s.rgb[:, -1].mean() > 200 and s.rgb[:, 0].mean() < 50
    assert s.depth[0, -1] == pytest.approx(10.0) and s.depth[1, 1] == pytest.approx(1.002 + 0.0196)
    with pytest.raises(UsageError, match="split"):
        NyuLabeledSource(nyu, "val")
    lid = tmp_path / "lidar"
    lid.mkdir()
    cv2.imwrite(str(lid / "x_rgb.png"), rgb)
    d = np.zeros((4, 6), np.uint16)
    d[2, 3] = 256 * 12
    cv2.imwrite(str(lid / "x_depth.png"), d)
    (lid / "intrinsics.json").write_text(json.dumps({"x": [5.0, 5.0, 2.5, 1.5]}))
    assert detect_kind(lid) == "lidar"
    s = LidarSource(lid).load(0)
    assert s.valid.sum() == 1 and s.depth[2, 3] == 12.0
    with pytest.raises(UsageError, match="no train pairs"):
        LidarSource(lid, "train")
