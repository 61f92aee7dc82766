"""Colour pictures of the synthgen passes (numpy + OpenCV only).

Shared by ``synthgen inspect``, previews and training plots, so that depth,
instance and semantic images look the same everywhere.  Every function takes
the arrays as :mod:`synthgen.dataset.format` reads them and returns ``(H, W, 3)``
uint8 **RGB**.

>>> import numpy as np
>>> colorize_depth(np.array([[1.0, np.inf]], np.float32)).shape
(1, 2, 3)
"""

from __future__ import annotations

from functools import lru_cache
from typing import Mapping, Sequence

import numpy as np

from synthgen.core.labels import CLASS_NAMES

#: RGB colour of each semantic class id (index = class id, see :data:`synthgen.core.labels.CLASS_NAMES`).
SEMANTIC_PALETTE: tuple[tuple[int, int, int], ...] = (
    (70, 130, 180),   # 0 sky
    (128, 64, 128),   # 1 ground
    (220, 20, 60),    # 2 person
    (110, 110, 110),  # 3 building
    (107, 142, 35),   # 4 vegetation
    (190, 153, 153),  # 5 fence
    (250, 170, 30),   # 6 tent
    (160, 60, 230),   # 7 stage
    (240, 240, 110),  # 8 pole
    (0, 80, 200),     # 9 prop
)
#: Colour of semantic ids outside the palette (a class map this module does not know).
UNKNOWN_COLOR = (255, 0, 255)

assert len(SEMANTIC_PALETTE) == len(CLASS_NAMES)


# --------------------------------------------------------------------------- depth

def colorize_depth(depth: np.ndarray, vmin: float | None = None, vmax: float | None = None,
                   log: bool = True, sky_color: Sequence[int] = (0, 0, 0)) -> np.ndarray:
    """Turbo colour map of (log) depth; non-finite depth (sky) gets ``sky_color``.

    Parameters
    ----------
    depth : (H, W) float
        Metres; ``inf``/``nan`` where there is no surface.
    vmin, vmax : float, optional
        Depth range mapped to the ends of the colour map (near = blue, far = red);
        default: the 1st and 99th percentile of the finite values.
    log : bool
        Map ``log(depth)`` rather than depth (the default: CCTV scenes span 2-500 m).
    """
    depth = np.asarray(depth, dtype=np.float32)
    with np.errstate(invalid="ignore"):
        finite = np.isfinite(depth) & (depth > 0) if log else np.isfinite(depth)
    out = np.empty(depth.shape + (3,), np.uint8)
    out[:] = np.asarray(sky_color, np.uint8)
    if not finite.any():
        return out
    values = depth[finite]
    if vmin is None or vmax is None:
        lo, hi = depth_range(values)
        vmin = lo if vmin is None else vmin
        vmax = hi if vmax is None else vmax
    if log:
        values, vmin, vmax = np.log(values), np.log(max(vmin, 1e-6)), np.log(max(vmax, 1e-6))
    span = vmax - vmin if vmax > vmin else 1.0
    t = np.clip((values - vmin) / span, 0.0, 1.0)
    lut = turbo_lut()
    out[finite] = lut[np.round(t * 255).astype(np.uint8)]
    return out


def depth_range(values: np.ndarray, percentiles: tuple[float, float] = (1.0, 99.0)) -> tuple[float, float]:
    """Robust (lo, hi) of the finite, positive entries of ``values`` (for a shared colour scale)."""
    v = np.asarray(values, dtype=np.float64)
    v = v[np.isfinite(v) & (v > 0)]
    if v.size == 0:
        return 1.0, 100.0
    lo, hi = np.percentile(v, percentiles)
    return float(lo), float(max(hi, lo * 1.01))


@lru_cache(maxsize=1)
def turbo_lut() -> np.ndarray:
    """(256, 3) uint8 RGB of OpenCV's turbo colour map."""
    import cv2

    ramp = np.arange(256, dtype=np.uint8).reshape(256, 1)
    return np.ascontiguousarray(cv2.applyColorMap(ramp, cv2.COLORMAP_TURBO)[:, 0, ::-1])


# --------------------------------------------------------------------------- instance

@lru_cache(maxsize=1)
def instance_lut() -> np.ndarray:
    """(65536, 3) uint8: a fixed, bright, random colour per instance id; id 0 is black.

    The colours depend only on the id, so a person keeps their colour in every
    frame of a sequence (ids are stable within a sequence).
    """
    import cv2

    rng = np.random.default_rng(20240601)
    hsv = np.stack([rng.integers(0, 180, 65536), rng.integers(140, 256, 65536),
                    rng.integers(170, 256, 65536)], axis=1).astype(np.uint8)
    lut = cv2.cvtColor(hsv.reshape(1, -1, 3), cv2.COLOR_HSV2RGB).reshape(-1, 3)
    lut[0] = 0
    return lut


def colorize_instance(instance: np.ndarray) -> np.ndarray:
    """(H, W) integer instance ids -> RGB, background (0) black."""
    ids = np.asarray(instance)
    return instance_lut()[ids.astype(np.uint16, copy=False)]


def instance_color(instance_id: int) -> tuple[int, int, int]:
    """The RGB colour :func:`colorize_instance` gives ``instance_id``."""
    return tuple(int(c) for c in instance_lut()[int(instance_id) & 0xFFFF])  # type: ignore[return-value]


# --------------------------------------------------------------------------- semantic

def semantic_lut() -> np.ndarray:
    """(256, 3) uint8 RGB per semantic id (unknown ids: :data:`UNKNOWN_COLOR`)."""
    lut = np.tile(np.asarray(UNKNOWN_COLOR, np.uint8), (256, 1))
    lut[: len(SEMANTIC_PALETTE)] = np.asarray(SEMANTIC_PALETTE, np.uint8)
    return lut


def colorize_semantic(semantic: np.ndarray) -> np.ndarray:
    """(H, W) uint8 class ids -> RGB with :data:`SEMANTIC_PALETTE`."""
    return semantic_lut()[np.asarray(semantic).astype(np.uint8, copy=False)]


def semantic_legend(width: int, class_map: Mapping[int, str] | None = None, height: int = 22,
                    background: Sequence[int] = (255, 255, 255)) -> np.ndarray:
    """A legend strip (rows of colour swatches + class names) ``width`` pixels wide, RGB."""
    import cv2

    names = dict(class_map) if class_map is not None else dict(enumerate(CLASS_NAMES))
    items = [(int(i), str(n)) for i, n in sorted(names.items(), key=lambda kv: int(kv[0]))]
    font, scale, thick = cv2.FONT_HERSHEY_SIMPLEX, 0.42, 1
    sw = height - 8
    cells = [sw + 6 + cv2.getTextSize(f"{i} {n}", font, scale, thick)[0][0] + 14 for i, n in items]
    rows, x = [[]], 6
    for cell, item in zip(cells, items):
        if x + cell > width and rows[-1]:
            rows.append([])
            x = 6
        rows[-1].append((x, item))
        x += cell
    img = np.empty((height * len(rows), width, 3), np.uint8)
    img[:] = np.asarray(background, np.uint8)
    lut = semantic_lut()
    for r, row in enumerate(rows):
        y0 = r * height
        for x, (i, n) in row:
            color = tuple(int(c) for c in lut[i & 0xFF])
            cv2.rectangle(img, (x, y0 + 4), (x + sw, y0 + 4 + sw), color, -1)
            cv2.rectangle(img, (x, y0 + 4), (x + sw, y0 + 4 + sw), (60, 60, 60), 1)
            cv2.putText(img, f"{i} {n}", (x + sw + 5, y0 + height - 7), font, scale, (20, 20, 20), thick,
                        cv2.LINE_AA)
    return img


# --------------------------------------------------------------------------- overlays and labels

def overlay_mask(rgb: np.ndarray, mask: np.ndarray, color: Sequence[int], alpha: float = 0.5) -> np.ndarray:
    """``rgb`` with ``color`` blended in at ``alpha`` where ``mask`` is true."""
    out = np.array(rgb, dtype=np.uint8, copy=True)
    m = np.asarray(mask, dtype=bool)
    blend = out[m].astype(np.float32) * (1 - alpha) + np.asarray(color, np.float32) * alpha
    out[m] = np.round(blend).astype(np.uint8)
    return out


def roi_overlay(rgb: np.ndarray, roi: np.ndarray, sky: np.ndarray | None = None,
                boxes: Sequence[Sequence[int]] = (), alpha: float = 0.55) -> np.ndarray:
    """RGB with pixels outside the ROI tinted orange (sky tinted blue) and people boxes drawn.

    ``boxes`` are ``[x0, y0, x1, y1]`` with exclusive x1, y1 (as in the metadata).
    """
    import cv2

    roi_b = np.asarray(roi) > 0
    sky_b = np.zeros_like(roi_b) if sky is None else np.asarray(sky) > 0
    out = overlay_mask(rgb, ~roi_b & ~sky_b, (255, 120, 0), alpha)
    out = overlay_mask(out, sky_b, (40, 90, 255), alpha)
    for x0, y0, x1, y1 in boxes:
        cv2.rectangle(out, (int(x0), int(y0)), (int(x1) - 1, int(y1) - 1), (0, 255, 0), 1)
    return out


def label(image: np.ndarray, text: str, scale: float = 0.45, color: Sequence[int] = (255, 255, 255),
          origin: tuple[int, int] = (4, 4)) -> np.ndarray:
    """A copy of ``image`` with ``text`` written on a dark box at its top-left (RGB)."""
    import cv2

    out = np.array(image, dtype=np.uint8, copy=True)
    font, thick = cv2.FONT_HERSHEY_SIMPLEX, 1
    (w, h), base = cv2.getTextSize(text, font, scale, thick)
    x, y = origin
    sub = out[y:y + h + base + 4, x:x + w + 6]
    sub[:] = (sub.astype(np.float32) * 0.35).astype(np.uint8)
    cv2.putText(out, text, (x + 3, y + h + 2), font, scale, tuple(int(c) for c in color), thick, cv2.LINE_AA)
    return out


def depth_colorbar(width: int, height: int, vmin: float, vmax: float, log: bool = True,
                   ticks: Sequence[float] | None = None) -> np.ndarray:
    """A horizontal colour bar for :func:`colorize_depth` with tick labels in metres, RGB."""
    import cv2

    bar_h = max(6, height // 2)
    img = np.full((height, width, 3), 255, np.uint8)
    x = np.linspace(0, 1, width)
    lut = turbo_lut()
    img[:bar_h] = lut[np.round(x * 255).astype(np.uint8)][None]
    if ticks is None:
        ticks = [t for t in (1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000) if vmin <= t <= vmax]
    f = np.log if log else (lambda v: v)
    span = f(vmax) - f(vmin) or 1.0
    for t in ticks:
        px = int(round((f(t) - f(vmin)) / span * (width - 1)))
        cv2.line(img, (px, 0), (px, bar_h + 2), (0, 0, 0), 1)
        text = f"{t:g} m"
        tw = cv2.getTextSize(text, cv2.FONT_HERSHEY_SIMPLEX, 0.38, 1)[0][0]
        cv2.putText(img, text, (min(max(px - tw // 2, 0), width - tw), height - 3), cv2.FONT_HERSHEY_SIMPLEX,
                    0.38, (0, 0, 0), 1, cv2.LINE_AA)
    return img


def colorize_flow(flow: np.ndarray, valid: np.ndarray | None = None, max_flow: float | None = None) -> np.ndarray:
    """(H, W, 2) flow in pixels -> (H, W, 3) uint8 RGB on the usual flow colour wheel.

    Hue is the direction (right = red, down = yellow-green, left = cyan, up = violet, as in
    Middlebury / Sintel viewers), saturation the length over ``max_flow`` (default: the 99th
    percentile of the valid lengths), white = no motion; invalid pixels are black.
    """
    import cv2

    flow = np.nan_to_num(np.asarray(flow, dtype=np.float32))
    valid = np.ones(flow.shape[:2], bool) if valid is None else np.asarray(valid, bool)
    length = np.hypot(flow[..., 0], flow[..., 1])
    if max_flow is None:
        moving = length[valid]
        max_flow = float(np.percentile(moving, 99)) if moving.size else 1.0
    max_flow = max(max_flow, 1e-6)
    hsv = np.zeros(flow.shape[:2] + (3,), np.uint8)
    hsv[..., 0] = (np.degrees(np.arctan2(flow[..., 1], flow[..., 0])) % 360.0 / 2.0).astype(np.uint8)
    hsv[..., 1] = np.clip(255.0 * length / max_flow, 0, 255).astype(np.uint8)
    hsv[..., 2] = 255
    rgb = cv2.cvtColor(hsv, cv2.COLOR_HSV2RGB)
    rgb[~valid] = 0
    return rgb


def flow_wheel(size: int = 96) -> np.ndarray:
    """(size, size, 3) uint8 legend of :func:`colorize_flow`: the colour of each direction and length."""
    r = np.linspace(-1.0, 1.0, size, dtype=np.float32)
    u, v = np.meshgrid(r, r)
    inside = np.hypot(u, v) <= 1.0
    return colorize_flow(np.stack([u, v], -1), inside, max_flow=1.0)


def colorize_normal(normal: np.ndarray) -> np.ndarray:
    """(H, W, 3) unit normals in OpenCV camera axes -> (H, W, 3) uint8 RGB: ``(x, -y, -z) / 2 + 0.5``
    (right = red, up = green, towards the camera = blue, the usual normal-map look); 0 stays black."""
    n = np.asarray(normal, dtype=np.float32) * np.array([1.0, -1.0, -1.0], np.float32)
    rgb = np.clip((n * 0.5 + 0.5) * 255.0, 0, 255).astype(np.uint8)
    rgb[~np.any(np.asarray(normal) != 0, axis=-1)] = 0
    return rgb
