"""Bringing a sample to the training size: area/bilinear for RGB, nearest for depth and masks.

Depth is never interpolated across sky/inf or object edges.  numpy and OpenCV.
"""

from __future__ import annotations

import cv2
import numpy as np

from .sample import DepthSample


def resize_rgb(rgb: np.ndarray, w: int, h: int) -> np.ndarray:
    """(H, W, 3) uint8 -> (h, w, 3): area averaging when shrinking, bilinear when growing."""
    shrink = w < rgb.shape[1] or h < rgb.shape[0]
    return cv2.resize(rgb, (w, h), interpolation=cv2.INTER_AREA if shrink else cv2.INTER_LINEAR)


def resize_nearest(a: np.ndarray, w: int, h: int) -> np.ndarray:
    """(H, W) array (bool, depth, ids) -> (h, w) by nearest pixel centre; values are copied, never mixed."""
    # NEAREST_EXACT samples pixel centres (plain NEAREST is shifted by half a pixel);
    # it copies values, so +inf stays +inf and no depth is invented at edges.
    if a.dtype == bool:
        return cv2.resize(a.astype(np.uint8), (w, h), interpolation=cv2.INTER_NEAREST_EXACT).astype(bool)
    return cv2.resize(a, (w, h), interpolation=cv2.INTER_NEAREST_EXACT)


def resize_sample(sample: DepthSample, size: int, mode: str = "squash",
                  rng: np.random.Generator | None = None) -> DepthSample:
    """Bring a sample to ``size`` x ``size``.

    Parameters
    ----------
    sample : DepthSample
    size : int
    mode : {"squash", "crop"}
        ``squash``: resize the whole image (aspect not kept, like ``predict``);
        ``crop``: resize the shorter side to ``size`` then crop.
    rng : numpy Generator, optional
        ``crop`` mode: random crop offset from it; None: centre crop.

    Returns
    -------
    DepthSample with (size, size) arrays; depth still in metres.
    """
    h, w = sample.depth.shape
    if mode == "squash":
        nw = nh = size
    elif mode == "crop":
        s = size / min(h, w)
        nw, nh = max(size, int(round(w * s))), max(size, int(round(h * s)))
    else:
        raise ValueError(f"resize mode {mode!r}")
    rgb = resize_rgb(sample.rgb, nw, nh)
    prev = [resize_rgb(p, nw, nh) for p in sample.prev_rgb]
    depth = resize_nearest(np.ascontiguousarray(sample.depth, dtype=np.float32), nw, nh)
    valid = resize_nearest(sample.valid, nw, nh)
    if (nh, nw) != (size, size):
        dy, dx = nh - size, nw - size
        y0, x0 = (int(rng.integers(0, dy + 1)), int(rng.integers(0, dx + 1))) if rng is not None else (dy // 2, dx // 2)
        rgb, depth, valid = (a[y0:y0 + size, x0:x0 + size] for a in (rgb, depth, valid))
        prev = [p[y0:y0 + size, x0:x0 + size] for p in prev]
    return DepthSample(np.ascontiguousarray(rgb), np.ascontiguousarray(depth), np.ascontiguousarray(valid),
                       sample.key, tuple(np.ascontiguousarray(p) for p in prev))
