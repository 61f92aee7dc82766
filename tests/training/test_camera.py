"""The canonical camera: exact round trip, one canonical target for one image whatever the lens, inference."""

import math

import numpy as np
import pytest

from synthgen.errors import UsageError
from training.camera import (DEFAULT_HFOV_DEG, default_canonical_focal, focal_from_hfov, from_canonical,
                             hfov_intrinsics, input_focal, parse_intrinsics, to_canonical)
from training.data.sample import DepthSample


def test_round_trip_is_exact():
    rng = np.random.default_rng(0)
    d = (rng.random((97, 131)) * 250 + 0.3).astype(np.float32)
    d[0, :5] = np.inf
    for f, fc in ((55.4, 110.85), (1000.0, 3.3), (97.0, 97.0), (123.456, 77.7)):
        back = from_canonical(to_canonical(d, f, fc), f, fc).astype(np.float32)
        assert np.array_equal(back, d)  # bit for bit, +inf included
    np.testing.assert_allclose(to_canonical(d, 50.0, 100.0), d.astype(np.float64) * 2.0, rtol=1e-7)


def test_input_focal_and_defaults():
    assert input_focal(500.0, 640, 480, 128) == pytest.approx(100.0)
    assert input_focal(500.0, 640, 480, 128, "crop") == pytest.approx(500.0 * 128 / 480)
    # an unknown camera is the canonical one: a 60 degree lens gives the default canonical focal at any size
    for w in (160, 640, 1920):
        assert input_focal(focal_from_hfov(w, DEFAULT_HFOV_DEG), w, w * 3 // 4, 128) == \
            pytest.approx(default_canonical_focal(128))
    assert default_canonical_focal(128) == pytest.approx(64 / math.tan(math.radians(30)))


def test_intrinsics_parsing_errors_name_the_flag():
    K = parse_intrinsics("500,510,319.5,239.5")
    assert K[0, 0] == 500 and K[1, 1] == 510 and K[2, 2] == 1
    with pytest.raises(UsageError, match="--K 1,2: expected"):
        parse_intrinsics("1,2")
    with pytest.raises(UsageError, match="--hfov 200"):
        hfov_intrinsics(64, 48, 200)


def _plane_depth(width, height, f, normal, c):
    """Z of the plane ``normal . X = c`` through each pixel centre of a pinhole (cx, cy at the centre)."""
    u, v = np.meshgrid(np.arange(width) + 0.5 - width / 2, np.arange(height) + 0.5 - height / 2)
    n = np.asarray(normal, dtype=np.float64)
    return (c / (n[0] * u / f + n[1] * v / f + n[2])).astype(np.float32)


class _PlaneSource:
    """One frame of a tilted plane (a ground seen by an elevated camera) with its K."""

    kind, root = "pairs", "."

    def __init__(self, depth, f):
        self.depth, self.f = depth, f
        h, w = depth.shape
        self.rgb = np.full((h, w, 3), 128, np.uint8)

    def __len__(self):
        return 1

    def load(self, index):
        return DepthSample(self.rgb, self.depth, np.isfinite(self.depth), "plane")

    def intrinsics(self, index):
        h, w = self.depth.shape
        return self.f, self.f, w / 2, h / 2


def test_two_fields_of_view_give_the_same_canonical_targets():
    """The same pixels behind a 90 and a 30 degree lens: the narrow lens sees a scene stretched along z
    by f30 / f90 (u = f X / Z is unchanged), so its metric depth is that much larger everywhere - and
    the canonical targets agree.  Each depth map comes from the plane equation on its own."""
    torch = pytest.importorskip("torch")
    from training.data.dataset import DepthDataset
    from training.encoding import DepthEncoding

    w, h, S = 64, 48, 32
    normal, c = (0.1, 0.3, 1.0), 5.0  # a tilted plane in front of the camera, 3.7-7.7 m away
    f90, f30 = focal_from_hfov(w, 90.0), focal_from_hfov(w, 30.0)
    d90 = _plane_depth(w, h, f90, normal, c)
    s = f30 / f90
    d30 = _plane_depth(w, h, f30, (normal[0], normal[1], normal[2] / s), c)
    np.testing.assert_allclose(d30, d90 * s, rtol=1e-5)  # same image, 3.7x the metres
    # the same 30 degree camera at twice the resolution, facing a wall (constant depth, so the
    # pixel centres the resize picks do not matter): the same canonical targets too
    wall, wall_hi = _plane_depth(w, h, f30, (0, 0, 1), 12.0), _plane_depth(2 * w, 2 * h, 2 * f30, (0, 0, 1), 12.0)
    enc = DepthEncoding("log", 250.0, 0.3)
    fc = default_canonical_focal(S)
    targets = []
    assert d90.min() > 3 and d90.max() < 8
    for depth, f in ((d90, f90), (d30, f30), (wall, f30), (wall_hi, 2 * f30)):
        item = DepthDataset(_PlaneSource(depth, f), S, enc, canonical_focal=fc)[0]
        targets.append(item["depth_m"][0].numpy())
    metric = DepthDataset(_PlaneSource(d30, f30), S, enc)[0]["depth_m"][0].numpy()
    assert not np.allclose(metric, targets[0], rtol=0.1)  # metric targets differ by the lens ...
    np.testing.assert_allclose(targets[1], targets[0], rtol=1e-5)  # ... canonical ones do not
    np.testing.assert_array_equal(targets[3], targets[2])
    np.testing.assert_allclose(targets[2], 12.0 * fc / input_focal(f30, w, h, S), rtol=1e-6)
    assert torch.is_tensor(item["depth"])


def test_camera_aware_checkpoint_inverts_with_the_image_k(fake_data8, tmp_path, capsys):
    pytest.importorskip("torch")
    import cv2

    from training.cli import main
    from training.config import load_config
    from training.data.registry import open_source
    from training.eval.inference import Predictor
    from training.model.checkpoints import read_checkpoint
    from training.train import train

    cfg = load_config("tiny", size=32, ngf=4, ndf=4, n_layers_d=2, batch_size=2, n_epochs=1, n_epochs_decay=0,
                      save_epoch_freq=0, n_grid_samples=1, camera_aware=True, depth_encoding="log",
                      min_depth=0.3, max_depth=250.0)
    ckpt = train(cfg, open_source(fake_data8), tmp_path / "run", progress=False).checkpoint
    cam = read_checkpoint(ckpt)["camera"]
    assert cam["aware"] is True and cam["canonical_focal"] == pytest.approx(default_canonical_focal(32))
    p = Predictor(ckpt)
    rgb = np.random.default_rng(1).integers(0, 255, (48, 64, 3), dtype=np.uint8)
    wide, narrow = (hfov_intrinsics(64, 48, a) for a in (90.0, 30.0))
    d_wide, d_narrow = p.predict(rgb, K=wide), p.predict(rgb, K=narrow)
    np.testing.assert_allclose(d_narrow / d_wide, narrow[0, 0] / wide[0, 0], rtol=1e-5)
    np.testing.assert_allclose(p.predict(rgb), p.predict(rgb, K=hfov_intrinsics(64, 48, DEFAULT_HFOV_DEG)),
                               rtol=1e-6)
    # the people-v1 evaluator hands each frame's K to a camera-aware predictor
    from types import SimpleNamespace

    from training.eval.people_eval import model_method

    got = model_method("m", p).depth(rgb, SimpleNamespace(K=narrow), None)
    np.testing.assert_array_equal(got, d_narrow)
    img = tmp_path / "a.png"
    cv2.imwrite(str(img), rgb)
    assert main(["predict", "--checkpoint", str(ckpt), str(img), "--out", str(tmp_path / "p"), "--hfov", "30"]) == 0
    assert main(["predict", "--checkpoint", str(ckpt), str(img), "--out", str(tmp_path / "q"), "--hfov", "30",
                 "--K", "1,1,1,1"]) == 2
    assert "at most one of --hfov" in capsys.readouterr().err
    assert not (tmp_path / "q").exists()
