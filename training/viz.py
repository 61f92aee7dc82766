"""Pictures: colourized depth, sample grids and the loss plot (no torch needed)."""

from __future__ import annotations

import csv
import os
from pathlib import Path
from typing import Sequence

import cv2
import numpy as np

from synthgen.dataset.format import atomic_write

INVALID_COLOUR = (40, 40, 40)


def colourize_depth(depth_m: np.ndarray, max_depth: float, valid: np.ndarray | None = None,
                    min_depth: float = 0.0) -> np.ndarray:
    """Turbo colour map of depth (near blue, far red); non-finite / invalid pixels dark grey.

    Parameters
    ----------
    depth_m : (H, W) float metres
    max_depth, min_depth : float
        Metres mapped to the ends of the colour map (fixed, so images compare).
    valid : (H, W) bool, optional

    Returns
    -------
    (H, W, 3) uint8 RGB
    """
    from synthgen.tools.colorize import colorize_depth

    rgb = colorize_depth(depth_m, min_depth, max_depth, log=False, sky_color=INVALID_COLOUR)
    if valid is not None:
        rgb[~np.asarray(valid, dtype=bool)] = INVALID_COLOUR
    return rgb


def mask_to_rgb(mask: np.ndarray) -> np.ndarray:
    """(H, W) bool/0-1 -> (H, W, 3) uint8 white/black."""
    m = (np.asarray(mask) > 0.5).astype(np.uint8) * 255
    return np.repeat(m[..., None], 3, axis=2)


def make_grid(rows: Sequence[Sequence[np.ndarray]], min_tile: int = 128, pad: int = 2) -> np.ndarray:
    """Tile equally sized (h, w, 3) uint8 images into rows; small tiles are upscaled (nearest).

    Returns
    -------
    (H, W, 3) uint8
    """
    h, w = rows[0][0].shape[:2]
    k = max(1, -(-min_tile // max(h, w)))  # integer upscale so 64 px tiles stay legible
    th, tw = h * k, w * k
    n_cols = max(len(r) for r in rows)
    grid = np.full((len(rows) * (th + pad) + pad, n_cols * (tw + pad) + pad, 3), 255, np.uint8)
    for i, row in enumerate(rows):
        for j, img in enumerate(row):
            tile = cv2.resize(img, (tw, th), interpolation=cv2.INTER_NEAREST) if k > 1 else img
            y, x = pad + i * (th + pad), pad + j * (tw + pad)
            grid[y:y + th, x:x + tw] = tile
    return grid


def plot_losses(csv_path: str | os.PathLike, png_path: str | os.PathLike) -> None:
    """Plot every loss column of ``losses.csv`` against the step into ``png_path`` (atomically).

    Uses matplotlib when installed, else a plain PIL line drawing.
    """
    with open(csv_path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        return
    names = [k for k in rows[0] if k not in ("epoch", "step", "lr_G", "lr_D")]
    steps = np.array([float(r["step"]) for r in rows])
    series = {n: np.array([float(r[n]) for r in rows]) for n in names}
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        atomic_write(png_path, lambda tmp: _plot_pil(steps, series, Path(tmp)), ".png")
        return
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for n in names:
        ax = axes[0] if n in ("G_L1", "G_silog", "G_grad") else axes[1]
        ax.plot(steps, series[n], label=n, linewidth=1)
    axes[0].set_title("generator depth terms (weighted)")
    axes[1].set_title("GAN losses")
    for ax in axes:
        ax.set_xlabel("step")
        ax.legend()
        ax.grid(alpha=0.3)
    fig.tight_layout()
    save_figure(fig, png_path, dpi=90)


def save_figure(fig, path: str | os.PathLike, dpi: int = 90) -> None:
    """Save a matplotlib figure as PNG atomically (synthgen's atomic writer), then close it."""
    import matplotlib.pyplot as plt

    try:
        atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=dpi, format="png"), ".png")
    finally:
        plt.close(fig)


def _plot_pil(steps: np.ndarray, series: dict[str, np.ndarray], path: Path) -> None:
    from PIL import Image, ImageDraw

    w, h, m = 800, 400, 40
    img = Image.new("RGB", (w, h), "white")
    draw = ImageDraw.Draw(img)
    colours = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd"]
    x0, x1 = steps.min(), max(steps.max(), steps.min() + 1)
    for i, (name, v) in enumerate(series.items()):
        lo, hi = float(np.min(v)), float(max(np.max(v), np.min(v) + 1e-9))
        pts = [(m + (s - x0) / (x1 - x0) * (w - 2 * m), h - m - (y - lo) / (hi - lo) * (h - 2 * m))
               for s, y in zip(steps, v)]
        if len(pts) > 1:
            draw.line(pts, fill=colours[i % len(colours)], width=1)
        draw.text((m + 150 * i, 10), f"{name} [{lo:.3g}, {hi:.3g}]", fill=colours[i % len(colours)])
    img.save(path, format="PNG")
