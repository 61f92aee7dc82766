"""pix2pix networks with an ROI attention gate on the first conv layer.

* :class:`UnetGenerator` - U-Net (log2(S) down levels, skips between mirrored
  levels, dropout in the innermost decoder blocks, tanh output).
* :class:`NLayerDiscriminator` - the 70 x 70 PatchGAN (``n_layers = 3``) on
  (RGB, depth) pairs.
* :class:`RoiGatedConv` - the first conv of both, with the mask gate: the binary
  ROI mask goes through its own conv (same kernel, stride and output channels)
  and the result multiplies the first conv's output elementwise.

Layer layouts follow junyanz/pytorch-CycleGAN-and-pix2pix (``networks.py``), but
written as explicit encoder/decoder lists rather than recursive blocks so the
first layer can take the mask.
"""

from __future__ import annotations

import math

import torch
from torch import nn

__all__ = ["RoiGatedConv", "UnetGenerator", "NLayerDiscriminator", "norm_layer", "init_weights",
           "num_downs_for_size"]


def norm_layer(kind: str, channels: int) -> nn.Module:
    """``"batch"`` -> BatchNorm2d (affine, running stats); ``"instance"`` -> InstanceNorm2d (as pix2pix)."""
    if kind == "batch":
        return nn.BatchNorm2d(channels, affine=True, track_running_stats=True)
    if kind == "instance":
        return nn.InstanceNorm2d(channels, affine=False, track_running_stats=False)
    raise ValueError(f"norm {kind!r}: must be 'batch' or 'instance'")


def num_downs_for_size(size: int) -> int:
    """log2(size): 8 at 256, 7 at 128 (the bottleneck is 1 x 1)."""
    n = int(round(math.log2(size)))
    if 2 ** n != size:
        raise ValueError(f"size {size} is not a power of two")
    return n


def init_weights(net: nn.Module, gain: float = 0.02) -> None:
    """pix2pix ``normal`` init: conv weights ~ N(0, gain), biases 0, BatchNorm gamma ~ N(1, gain)."""
    for m in net.modules():
        if isinstance(m, (nn.Conv2d, nn.ConvTranspose2d, nn.Linear)):
            nn.init.normal_(m.weight, 0.0, gain)
            if m.bias is not None:
                nn.init.zeros_(m.bias)
        elif isinstance(m, nn.BatchNorm2d):
            nn.init.normal_(m.weight, 1.0, gain)
            nn.init.zeros_(m.bias)


class RoiGatedConv(nn.Module):
    """First conv layer ``conv(x) * gate(mask)``, or plain ``conv(x)`` when ungated.

    Parameters
    ----------
    in_channels, out_channels : int
    use_gate : bool
        Create the mask conv (``use_roi_mask``).
    bias : bool
        Bias of the image conv.  The gate conv never has a bias, so an all-zero
        mask zeroes the gated activations exactly.
    gate_init : {"box", "normal"}
        ``"box"`` starts the gate as a 4 x 4 mean filter (an all-ones mask -> 1
        away from the border, i.e. the identity), so the gated network starts like
        the ungated one; ``"normal"`` uses N(0, 0.02) like every other conv.

    Shapes
    ------
    x : (B, in_channels, H, W) float; mask : (B, 1, H, W) float 0/1 (None: all ones)
    -> (B, out_channels, H/2, W/2)
    """

    def __init__(self, in_channels: int, out_channels: int, use_gate: bool, bias: bool = True,
                 gate_init: str = "box") -> None:
        super().__init__()
        self.conv = nn.Conv2d(in_channels, out_channels, kernel_size=4, stride=2, padding=1, bias=bias)
        self.gate = nn.Conv2d(1, out_channels, kernel_size=4, stride=2, padding=1, bias=False) if use_gate else None
        self.gate_init = gate_init

    def reset_gate(self) -> None:
        """Apply ``gate_init`` (called after :func:`init_weights`)."""
        if self.gate is not None and self.gate_init == "box":
            nn.init.constant_(self.gate.weight, 1.0 / self.gate.weight[0, 0].numel())

    def forward(self, x: torch.Tensor, mask: torch.Tensor | None = None) -> torch.Tensor:
        y = self.conv(x)
        if self.gate is None:
            return y
        if mask is None:  # images without a mask (real photos): all ones
            mask = x.new_ones((x.shape[0], 1, *x.shape[2:]))
        return y * self.gate(mask.to(y.dtype))


class UnetGenerator(nn.Module):
    """pix2pix U-Net generator RGB -> encoded depth.

    Parameters
    ----------
    size : int
        Input size S (power of two); ``num_downs = log2(S)`` so the bottleneck is 1 x 1.
    in_channels, out_channels : int
        3 (RGB) and 1 (depth).
    ngf : int
        Filters of the first layer; level i has ``ngf * min(2**i, 8)``.
    norm : {"batch", "instance"}
    dropout : float
        Dropout probability in the ``n_dropout_blocks`` innermost decoder blocks.
    n_dropout_blocks : int
    use_roi_mask : bool
        Gate the first conv with the mask (:class:`RoiGatedConv`).
    gate_init : str
    init_gain : float
    output_scale, output_shift : float
        Fixed affine map after the tanh (``scale * tanh(z) + shift``; identity by
        default).  Fine-tuning uses it to re-express a pre-trained generator's
        output under another depth encoding exactly (see ``training.model.finetune``).
        They are not parameters: the checkpoint's config stores them.

    Shapes
    ------
    forward(rgb (B, in_channels, S, S) in [-1, 1], mask (B, 1, S, S) 0/1 or None) -> (B, 1, S, S),
    in [-1, 1] for the identity output map (in [shift - scale, shift + scale] otherwise).
    ``in_channels = 3 (k + 1)`` for a temporal generator: the current frame and k previous ones.
    """

    def __init__(self, size: int, in_channels: int = 3, out_channels: int = 1, ngf: int = 64,
                 norm: str = "instance", dropout: float = 0.5, n_dropout_blocks: int = 3,
                 use_roi_mask: bool = True, gate_init: str = "box", init_gain: float = 0.02,
                 output_scale: float = 1.0, output_shift: float = 0.0) -> None:
        super().__init__()
        self.size, self.in_channels = size, in_channels
        self.output_scale, self.output_shift = float(output_scale), float(output_shift)
        self.num_downs = n = num_downs_for_size(size)
        use_bias = norm == "instance"  # BatchNorm has its own shift
        ch = [ngf * min(2 ** i, 8) for i in range(n)]  # channels after down level i
        self.first = RoiGatedConv(in_channels, ch[0], use_roi_mask, bias=use_bias, gate_init=gate_init)
        self.downs = nn.ModuleList()
        for i in range(1, n):
            innermost = i == n - 1
            layers: list[nn.Module] = [nn.LeakyReLU(0.2, True), nn.Conv2d(ch[i - 1], ch[i], 4, 2, 1, bias=use_bias)]
            if not innermost:  # no norm on the 1x1 bottleneck (as pix2pix)
                layers.append(norm_layer(norm, ch[i]))
            self.downs.append(nn.Sequential(*layers))
        self.ups = nn.ModuleList()
        for j, i in enumerate(range(n - 1, 0, -1)):  # j = 0 is the innermost decoder block
            in_ch = ch[i] if i == n - 1 else 2 * ch[i]
            layers = [nn.ReLU(True), nn.ConvTranspose2d(in_ch, ch[i - 1], 4, 2, 1, bias=use_bias),
                      norm_layer(norm, ch[i - 1])]
            if dropout > 0 and j < n_dropout_blocks:
                layers.append(nn.Dropout(dropout))
            self.ups.append(nn.Sequential(*layers))
        self.final = nn.Sequential(nn.ReLU(True), nn.ConvTranspose2d(2 * ch[0], out_channels, 4, 2, 1), nn.Tanh())
        init_weights(self, init_gain)
        self.first.reset_gate()

    def forward(self, rgb: torch.Tensor, mask: torch.Tensor | None = None) -> torch.Tensor:
        skips = [self.first(rgb, mask)]
        for down in self.downs:
            skips.append(down(skips[-1]))
        y = skips.pop()
        for up in self.ups:
            y = torch.cat([skips.pop(), up(y)], dim=1)  # skip first, as pix2pix
        y = self.final(y)
        if self.output_scale != 1.0 or self.output_shift != 0.0:
            y = y * self.output_scale + self.output_shift
        return y

    def encoder_parameters(self) -> list[nn.Parameter]:
        """Parameters of the encoder: the first (gated) conv and every down level."""
        return list(self.first.parameters()) + list(self.downs.parameters())


class NLayerDiscriminator(nn.Module):
    """pix2pix PatchGAN on (RGB, depth) pairs; ``n_layers = 3`` -> 70 x 70 receptive field.

    Parameters
    ----------
    in_channels : int
        4 = RGB + depth.
    ndf : int
    n_layers : int
    norm : {"batch", "instance"}
    use_roi_mask : bool
    gate_init : str
    init_gain : float

    Shapes
    ------
    forward(rgb (B, 3, S, S), depth (B, 1, S, S), mask (B, 1, S, S) or None) -> logits (B, 1, P, P),
    P = 30 at S = 256, 14 at S = 128.
    """

    def __init__(self, in_channels: int = 4, ndf: int = 64, n_layers: int = 3, norm: str = "instance",
                 use_roi_mask: bool = True, gate_init: str = "box", init_gain: float = 0.02) -> None:
        super().__init__()
        use_bias = norm == "instance"
        self.first = RoiGatedConv(in_channels, ndf, use_roi_mask, bias=True, gate_init=gate_init)
        layers: list[nn.Module] = [nn.LeakyReLU(0.2, True)]
        mult = 1
        for n in range(1, n_layers):
            prev, mult = mult, min(2 ** n, 8)
            layers += [nn.Conv2d(ndf * prev, ndf * mult, 4, 2, 1, bias=use_bias), norm_layer(norm, ndf * mult),
                       nn.LeakyReLU(0.2, True)]
        prev, mult = mult, min(2 ** n_layers, 8)
        layers += [nn.Conv2d(ndf * prev, ndf * mult, 4, 1, 1, bias=use_bias), norm_layer(norm, ndf * mult),
                   nn.LeakyReLU(0.2, True), nn.Conv2d(ndf * mult, 1, 4, 1, 1)]
        self.body = nn.Sequential(*layers)
        init_weights(self, init_gain)
        self.first.reset_gate()

    def forward(self, rgb: torch.Tensor, depth: torch.Tensor, mask: torch.Tensor | None = None) -> torch.Tensor:
        return self.body(self.first(torch.cat([rgb, depth], dim=1), mask))
