"""Generator / PatchGAN shapes, dropout placement, init and the ROI gate."""

import pytest

torch = pytest.importorskip("torch")

from torch import nn  # noqa: E402

from training.model.networks import NLayerDiscriminator, RoiGatedConv, UnetGenerator  # noqa: E402


@pytest.mark.parametrize("size,downs,patch", [(128, 7, 14), (256, 8, 30)])
def test_shapes(size, downs, patch):
    g = UnetGenerator(size, ngf=8)
    d = NLayerDiscriminator(ndf=8, n_layers=3)
    x, m = torch.randn(2, 3, size, size), torch.ones(2, 1, size, size)
    with torch.no_grad():
        y = g(x, m)
        assert g.num_downs == downs and y.shape == (2, 1, size, size)
        assert y.abs().max() <= 1.0  # tanh
        assert d(x, y, m).shape == (2, 1, patch, patch)


def test_full_size_generator_matches_pix2pix():
    g = UnetGenerator(256, ngf=64, norm="batch")
    d = NLayerDiscriminator(4, ndf=64, n_layers=3, norm="batch")
    n_g = sum(p.numel() for p in g.parameters()) - g.first.gate.weight.numel()
    n_d = sum(p.numel() for p in d.parameters()) - d.first.gate.weight.numel()
    # pix2pix prints 54.414 M (unet_256, 3 output channels: 4098 more in the last layer)
    # and 2.769 M (basic D on 6 input channels: 2048 more in the first layer).
    assert n_g == 54_413_955 - 4098 and n_d == 2_768_705 - 2048
    drops = [j for j, up in enumerate(g.ups) if any(isinstance(m, nn.Dropout) for m in up)]
    assert drops == [0, 1, 2]  # the 3 innermost decoder blocks


def test_init_normal_002():
    g = UnetGenerator(64, ngf=32, norm="batch", gate_init="normal")
    w = torch.cat([m.weight.flatten() for m in g.modules() if isinstance(m, (nn.Conv2d, nn.ConvTranspose2d))])
    assert abs(w.std().item() - 0.02) < 0.002 and abs(w.mean().item()) < 0.001
    gam = torch.cat([m.weight for m in g.modules() if isinstance(m, nn.BatchNorm2d)])
    assert abs(gam.mean().item() - 1.0) < 0.01


def _first_layer_output(net, *args):
    out = {}
    h = net.first.register_forward_hook(lambda mod, inp, o: out.setdefault("y", o))
    with torch.no_grad():
        net(*args)
    h.remove()
    return out["y"]


@pytest.mark.parametrize("gate_init", ["box", "normal"])
def test_zero_mask_zeroes_gated_first_layer(gate_init):
    g = UnetGenerator(64, ngf=8, gate_init=gate_init)
    d = NLayerDiscriminator(ndf=8, gate_init=gate_init)
    x, dep = torch.randn(1, 3, 64, 64), torch.randn(1, 1, 64, 64)
    zero = torch.zeros(1, 1, 64, 64)
    assert torch.count_nonzero(_first_layer_output(g, x, zero)) == 0
    assert torch.count_nonzero(_first_layer_output(d, x, dep, zero)) == 0
    # a half mask zeroes exactly the features whose 4x4 window lies in the masked-out half
    half = torch.zeros(1, 1, 64, 64)
    half[..., 32:, :] = 1
    y = _first_layer_output(g, x, half)
    assert torch.count_nonzero(y[..., :15, :]) == 0 and torch.count_nonzero(y[..., 17:, :]) > 0


def test_gate_box_init_is_identity_for_ones_and_off_switch():
    conv = RoiGatedConv(3, 4, use_gate=True, gate_init="box")
    conv.reset_gate()
    x = torch.randn(1, 3, 16, 16)
    with torch.no_grad():
        y, plain = conv(x, torch.ones(1, 1, 16, 16)), conv.conv(x)
        torch.testing.assert_close(y[..., 1:-1, 1:-1], plain[..., 1:-1, 1:-1])  # interior: gate == 1
        torch.testing.assert_close(conv(x, None), y)  # no mask -> all ones
    off = UnetGenerator(64, ngf=8, use_roi_mask=False)
    assert off.first.gate is None
    y = _first_layer_output(off, torch.randn(1, 3, 64, 64), torch.zeros(1, 1, 64, 64))
    assert torch.count_nonzero(y) > 0  # ungated: the mask is ignored
