"""Pix2PixModel: lifecycle, masked losses, overfitting a tiny fake dataset."""

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from training.config import load_config  # noqa: E402
from training.data.dataset import DepthDataset, collate  # noqa: E402
from training.data.synthgen import SynthgenSource  # noqa: E402
from training.encoding import DepthEncoding  # noqa: E402
from training.eval.metrics import compute_metrics  # noqa: E402
from training.model.pix2pix import Pix2PixModel, linear_decay, masked_l1  # noqa: E402
from training.train import seed_everything  # noqa: E402


def _setup(data, **over):
    src = SynthgenSource(data)
    cfg = load_config("tiny", **over)
    enc = DepthEncoding(cfg.depth_encoding, src.roi_max_depth, cfg.min_depth)
    seed_everything(cfg.seed)
    return src, cfg, enc, Pix2PixModel(cfg, enc)


def test_lifecycle(fake_data):
    src, cfg, enc, model = _setup(fake_data, real_label_smoothing=True, d_optimizer="adam", gan_mode="lsgan")
    batch = collate([DepthDataset(src, cfg.size, enc)[i] for i in range(2)])
    model.set_input(batch)
    model.optimize_parameters()
    losses = model.get_current_losses()
    assert set(losses) == set(model.loss_names) and all(np.isfinite(list(losses.values())))
    vis = model.get_current_visuals()
    assert set(vis) == set(model.visual_names) and vis["fake_B"].shape == (2, 1, cfg.size, cfg.size)


def test_invalid_pixels_get_no_gradient(fake_data):
    src, cfg, enc, model = _setup(fake_data)
    model.set_input(collate([DepthDataset(src, cfg.size, enc)[i] for i in range(2)]))
    model.forward()
    model.fake_B.retain_grad()
    model.backward_G()  # GAN + L1 terms
    g = model.fake_B.grad
    assert (model.mask == 0).any() and torch.count_nonzero(g[model.mask == 0]) == 0
    assert torch.count_nonzero(g[model.mask == 1]) > 0


def test_masked_l1_and_schedule():
    p, t = torch.zeros(1, 1, 2, 2), torch.tensor([[[[1.0, 3.0], [100.0, 100.0]]]])
    m = torch.tensor([[[[1.0, 1.0], [0.0, 0.0]]]])
    assert masked_l1(p, t, m).item() == 2.0
    assert masked_l1(p, t, torch.zeros_like(m)).item() == 0.0
    f = linear_decay(2, 3)  # pix2pix: 1, 1, then 3/4, 2/4, 1/4
    assert [f(e) for e in range(5)] == [1.0, 1.0, 0.75, 0.5, 0.25]


def _roi_rmse(model, enc, batch):
    pred = enc.decode(model.predict_encoded(batch["rgb"], batch["mask"]).numpy())
    return float(np.mean([compute_metrics(pred[i, 0], batch["depth_m"][i, 0].numpy(),
                                          batch["mask"][i, 0].numpy() > 0)["rmse"] for i in range(len(pred))]))


@pytest.mark.parametrize("use_roi_mask", [True, False])
def test_overfit_tiny_dataset(fake_data, use_roi_mask):
    """60 steps at 64 px, ngf 16, batch 4: ROI L1 and ROI RMSE (metres) both fall >= 5x (~20x typical)."""
    src, cfg, enc, model = _setup(fake_data, use_roi_mask=use_roi_mask)
    train_ds = DepthDataset(src, cfg.size, enc, flip_horizontal=True, augment=True, seed=cfg.seed)
    full = collate([DepthDataset(src, cfg.size, enc)[i] for i in range(len(src))])
    rmse0 = _roi_rmse(model, enc, full)
    l1 = []
    for step in range(60):
        model.set_input(collate([train_ds[(step, i)] for i in range(len(src))]))
        model.optimize_parameters()
        l1.append(model.get_current_losses()["G_L1"])
    rmse1 = _roi_rmse(model, enc, full)
    assert np.mean(l1[:3]) / np.mean(l1[-3:]) >= 5.0, l1
    assert rmse0 / rmse1 >= 5.0, (rmse0, rmse1)
