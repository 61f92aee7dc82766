"""silog and multi-scale gradient matching against hand-computed values; the losses config key."""

import math

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from synthgen.errors import UsageError  # noqa: E402
from training.config import load_config  # noqa: E402
from training.encoding import DepthEncoding  # noqa: E402
from training.model.losses import gradient_matching_loss, log_depth, silog_loss  # noqa: E402

ENC = DepthEncoding("log", 100.0, 1.0)  # log d = (e + 1) / 2 * ln 100: exact, easy to hand-compute


def _enc(depth):
    return torch.tensor(ENC.encode(np.asarray(depth, dtype=np.float32)))[None, None]


def test_log_depth_inverts_every_encoding():
    d = torch.tensor([0.5, 2.0, 7.0, 9.5])
    for enc in (DepthEncoding("linear", 10.0), DepthEncoding("log", 10.0, 0.3), DepthEncoding("inverse", 10.0, 0.3)):
        torch.testing.assert_close(log_depth(enc.encode(d), enc), d.log(), atol=1e-4, rtol=0)


def test_silog_hand_computed():
    # g = ln(pred / gt) = ln 2, ln 2, 0, (masked out); n = 3
    gt, pred = _enc([[1.0, 2.0], [4.0, 5.0]]), _enc([[2.0, 4.0], [4.0, 50.0]])
    mask = torch.tensor([[1.0, 1.0], [1.0, 0.0]])[None, None]
    l2 = math.log(2.0)
    mean, mean_sq = 2 * l2 / 3, 2 * l2 ** 2 / 3
    for lam in (0.85, 0.0, 1.0):
        want = math.sqrt(mean_sq - lam * mean ** 2)
        assert float(silog_loss(pred, gt, mask, ENC, lam)) == pytest.approx(want, rel=1e-4)
    # a global scale costs nothing at lambda = 1
    assert float(silog_loss(_enc([[3.0, 6.0]]), _enc([[1.0, 2.0]]), torch.ones(1, 1, 1, 2), ENC, 1.0)) < 1e-5
    # per image, then the mean over images with valid pixels (the empty one is left out)
    two = silog_loss(torch.cat([pred, pred]), torch.cat([gt, gt]), torch.cat([mask, mask * 0]), ENC, 0.85)
    assert float(two) == pytest.approx(math.sqrt(mean_sq - 0.85 * mean ** 2), rel=1e-4)


def test_gradient_matching_hand_computed():
    # residual R = ln(pred / gt): [[0, ln 2], [ln 4, ln 2]]; all valid
    gt = _enc([[1.0, 1.0], [1.0, 1.0]])
    pred = _enc([[1.0, 2.0], [4.0, 2.0]])
    mask = torch.ones(1, 1, 2, 2)
    l2 = math.log(2.0)
    # x: |ln2 - 0| + |ln2 - ln4| = 2 ln2; y: |ln4 - 0| + |ln2 - ln2| = 2 ln2; / 4 valid pixels
    scale0 = 4 * l2 / 4
    assert float(gradient_matching_loss(pred, gt, mask, ENC, scales=1)) == pytest.approx(scale0, rel=1e-4)
    # scale 1 keeps one pixel: no neighbour pairs, adds 0
    assert float(gradient_matching_loss(pred, gt, mask, ENC, scales=2)) == pytest.approx(scale0, rel=1e-4)
    # a pair with an invalid pixel does not count; the count is of valid pixels
    m = torch.tensor([[1.0, 1.0], [0.0, 1.0]])[None, None]
    assert float(gradient_matching_loss(pred, gt, m, ENC, scales=1)) == pytest.approx((l2 + 0.0) / 3, rel=1e-4)
    # a global scale error costs nothing
    assert float(gradient_matching_loss(_enc([[3.0, 6.0], [9.0, 3.0]]), _enc([[1.0, 2.0], [3.0, 1.0]]),
                                        mask, ENC)) < 1e-5


def test_losses_config_key_errors():
    with pytest.raises(UsageError, match=r"config losses = 'l1\+ssim': unknown term 'ssim'"):
        load_config("tiny", losses="l1+ssim")
    with pytest.raises(UsageError, match="config silog_lambda = 2.0"):
        load_config("tiny", silog_lambda=2.0)
    with pytest.raises(UsageError, match="config grad_scales = 0"):
        load_config("tiny", grad_scales=0)
    with pytest.raises(UsageError, match="given twice"):
        load_config("tiny", losses="l1+l1")
    assert load_config("tiny").loss_terms == ("l1", "gan")  # the default is pix2pix


@pytest.mark.parametrize("losses", ["silog", "l1+gan+silog+grad"])
def test_training_with_the_new_terms(fake_data8, tmp_path, losses):
    import csv

    from training.data.registry import open_source
    from training.model.checkpoints import read_checkpoint
    from training.train import train

    cfg = load_config("tiny", size=32, ngf=4, ndf=4, n_layers_d=2, batch_size=2, n_epochs=1, n_epochs_decay=0,
                      save_epoch_freq=0, n_grid_samples=1, losses=losses, depth_encoding="log", min_depth=0.3,
                      max_depth=250.0)
    seen = {}

    def grab_d(step, model):
        seen[step] = [p.detach().clone() for p in model.netD.parameters()]

    r = train(cfg, open_source(fake_data8), tmp_path / "run", progress=False, on_step=grab_d)
    rows = list(csv.DictReader(open(tmp_path / "run" / "losses.csv")))
    assert "G_silog" in rows[0] and ("G_grad" in rows[0]) == ("grad" in losses)
    assert float(rows[-1]["G_silog"]) > 0
    if "gan" not in losses:  # no GAN term: D is never stepped
        assert all(torch.equal(a, b) for a, b in zip(seen[1], seen[r.steps]))
        assert float(rows[-1]["D_real"]) == 0.0
    assert read_checkpoint(r.checkpoint)["config"]["losses"] == losses
