"""The generator's depth loss terms besides pix2pix's L1: silog and multi-scale gradient matching.

Both work on log depth, decoded differentiably from the generator's encoded output
(:func:`log_depth`), over the loss mask only (ROI pixels the encoding represents):

* ``silog`` (Eigen et al. 2014, as in BTS / AdaBins): per image, with
  ``g = log d_pred - log d_gt`` over its n valid pixels,
  ``sqrt(mean(g^2) - lambda mean(g)^2)``, averaged over the images that have valid
  pixels.  ``lambda = 1`` ignores a global scale entirely, ``0`` is the RMSE of log depth.
* ``grad`` (multi-scale gradient matching, MiDaS, Ranftl et al. 2020, here on the
  log-depth residual ``R = log d_pred - log d_gt`` as in MegaDepth, so a global scale
  error costs nothing and only the shape is matched): for scales k = 0 .. K-1, ``R``
  and the mask subsampled by ``2^k``, ``sum(|dR/dx| + |dR/dy|)`` over neighbour pairs
  that are both valid, divided by the number of valid pixels at that scale; summed
  over the scales.
"""

from __future__ import annotations

import math

import torch

from ..encoding import DepthEncoding

#: Metres: the smallest depth the log of a linear / inverse prediction sees (a linear output
#: of -1 is 0 m, whose log is -inf).
MIN_LOG_DEPTH_M = 1e-3


def log_depth(encoded: torch.Tensor, enc: DepthEncoding) -> torch.Tensor:
    """Natural log of metres from encoded values (not clipped to [-1, 1]: gradients everywhere).

    Parameters
    ----------
    encoded : Tensor, any shape
        Values on the scale of ``enc`` (the generator's output, or an encoded target).
    enc : DepthEncoding

    Returns
    -------
    Tensor of the same shape: ``log d``.  Exact for ``log``; ``linear`` and
    ``inverse`` clamp the depth at :data:`MIN_LOG_DEPTH_M` (and inverse depth at
    1 / (10 max_depth)) first.
    """
    t = (encoded + 1.0) * 0.5
    if enc.kind == "log":
        return t * math.log(enc.max_depth / enc.min_depth) + math.log(enc.min_depth)
    if enc.kind == "linear":
        return (t * enc.max_depth).clamp_min(MIN_LOG_DEPTH_M).log()
    inv = 1.0 / enc.min_depth - t * (1.0 / enc.min_depth - 1.0 / enc.max_depth)
    return -inv.clamp(min=0.1 / enc.max_depth, max=1.0 / MIN_LOG_DEPTH_M).log()


def silog_loss(pred: torch.Tensor, target: torch.Tensor, mask: torch.Tensor, enc: DepthEncoding,
               lam: float = 0.85, eps: float = 1e-12) -> torch.Tensor:
    """Scale-invariant log loss (see the module docstring), a scalar.

    Parameters
    ----------
    pred, target : (B, 1, H, W) Tensor
        Encoded depth (prediction, ground truth).
    mask : (B, 1, H, W) float 0/1
    enc : DepthEncoding
    lam : float
        The variance weight lambda in [0, 1].
    eps : float
        Added under the square root (its gradient at 0).
    """
    g = (log_depth(pred, enc) - log_depth(target, enc)) * mask
    n = mask.flatten(1).sum(1)
    has = n > 0
    if not bool(has.any()):
        return pred.sum() * 0.0
    n = n.clamp_min(1.0)
    mean = g.flatten(1).sum(1) / n
    mean_sq = (g * g).flatten(1).sum(1) / n
    per_image = (mean_sq - lam * mean * mean).clamp_min(0.0).add(eps).sqrt()
    return per_image[has].mean()


def gradient_matching_loss(pred: torch.Tensor, target: torch.Tensor, mask: torch.Tensor, enc: DepthEncoding,
                           scales: int = 4) -> torch.Tensor:
    """Multi-scale gradient matching of the log-depth residual (see the module docstring), a scalar.

    Parameters
    ----------
    pred, target : (B, 1, H, W) Tensor
        Encoded depth.
    mask : (B, 1, H, W) float 0/1
    enc : DepthEncoding
    scales : int
        K >= 1 scales, the k-th subsampled by 2^k.
    """
    residual = (log_depth(pred, enc) - log_depth(target, enc)) * mask
    total = pred.sum() * 0.0
    for k in range(scales):
        step = 2 ** k
        r, m = residual[..., ::step, ::step], mask[..., ::step, ::step]
        n = m.sum()
        if float(n) == 0.0:
            continue
        gx = (r[..., :, 1:] - r[..., :, :-1]).abs() * (m[..., :, 1:] * m[..., :, :-1])
        gy = (r[..., 1:, :] - r[..., :-1, :]).abs() * (m[..., 1:, :] * m[..., :-1, :])
        total = total + (gx.sum() + gy.sum()) / n
    return total
