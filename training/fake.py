"""Tiny fake synthgen datasets for tests, demos and benchmarks (written by ``synthgen.testing``).

Each frame shows a ground plane under a sky band with a few box "people"; its
depth is a smooth, learnable function of the image (colour encodes distance),
the sky is +inf, and the ground beyond ``roi_max_depth`` is finite but out of ROI.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np


def fake_frame(height: int, width: int, rng: np.random.Generator,
               far: float = 60.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One synthetic frame.

    Returns
    -------
    rgb : (H, W, 3) uint8
    depth : (H, W) float32 metres, +inf for sky
    instance : (H, W) uint16 person ids (0 = none)
    """
    y, x = np.mgrid[0:height, 0:width].astype(np.float32)
    horizon = height * rng.uniform(0.22, 0.32)
    near = rng.uniform(1.8, 2.5)  # metres at the bottom row
    with np.errstate(divide="ignore"):
        ground = near * (height - horizon) / np.maximum(y - horizon, 1e-3)
    depth = np.where(y > horizon + 0.5, np.minimum(ground, far), np.inf).astype(np.float32)
    instance = np.zeros((height, width), np.uint16)
    for pid in range(1, 4):  # people: boxes standing on the ground, constant depth
        foot = rng.uniform(horizon + 0.2 * (height - horizon), height - 1)
        d = near * (height - horizon) / (foot - horizon)
        h, w = 1.7 / d * (height - horizon) / near * 0.6, 0.5 / d * (height - horizon) / near * 0.6
        cx = rng.uniform(0, width)
        box = (y <= foot) & (y >= foot - h) & (np.abs(x - cx) <= max(w, 1.0))
        closer = box & (d < depth)
        depth[closer], instance[closer] = d, pid
    finite = np.isfinite(depth)
    t = np.exp(-np.where(finite, depth, far) / 12.0)  # 1 near .. ~0 far: colour encodes distance
    rgb = np.empty((height, width, 3), np.float32)
    rgb[..., 0] = 30 + 200 * t
    rgb[..., 1] = 90 + 60 * t + 15 * np.sin(x / 3.0)
    rgb[..., 2] = np.where(instance > 0, 200.0, 70.0)
    sky = ~finite
    rgb[sky] = (120, 170, 235) - np.stack([y[sky] / height * 60] * 3, -1)
    return np.clip(rgb, 0, 255).astype(np.uint8), depth, instance


def write_fake_dataset(root: str | os.PathLike, n_frames: int = 4, height: int = 64, width: int = 64,
                       roi_max_depth: float = 20.0, seed: int = 0, n_sequences: int = 1) -> Path:
    """Write a complete synthgen-layout dataset of ``n_frames`` frames (split over sequences).

    Parameters
    ----------
    root : path-like
        Output folder (created).
    n_frames, height, width : int
    roi_max_depth : float
        Metres, stored in ``dataset.json`` and used for the ROI pass.
    seed : int
    n_sequences : int

    Returns
    -------
    Path of the dataset.
    """
    from synthgen.core.labels import CLASS_IDS
    from synthgen.testing import write_frame, write_header

    root = Path(root)
    write_header(root, width, height, roi_max_depth=roi_max_depth, fake=True, seed=seed)
    rng = np.random.default_rng(seed)
    for k in range(n_frames):
        seq, frame = k % n_sequences, k // n_sequences
        rgb, depth, instance = fake_frame(height, width, rng)
        semantic = np.where(np.isfinite(depth), CLASS_IDS["ground"], CLASS_IDS["sky"]).astype(np.uint8)
        semantic[instance > 0] = CLASS_IDS["person"]
        write_frame(root, seq, frame, depth, instance, semantic, rgb, roi_max_depth=roi_max_depth)
    return root
