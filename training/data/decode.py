"""Reading real RGB-D files: depth images in their encodings (:data:`DEPTH_FORMATS`) and RGB images.

Depth 0 (and non-finite values) means "no measurement": such pixels are 0 in the
decoded depth and never valid.  numpy and OpenCV (OpenEXR for ``.exr``).
"""

from __future__ import annotations

import re
from pathlib import Path

import cv2
import numpy as np

from synthgen.errors import DataError, UsageError

from .checks import DEPTH_FORMATS, check_depth_format
from .sample import DepthSample

def decode_depth(raw: np.ndarray, depth_format: str) -> np.ndarray:
    """Raw depth image -> (H, W) float32 metres, 0 where there is no measurement.

    Parameters
    ----------
    raw : (H, W) array
        As read from the file: uint16 for ``mm`` / ``tum`` / ``kitti``, float for ``float``.
    depth_format : str
        A key of :data:`DEPTH_FORMATS`.

    Returns
    -------
    (H, W) float32 metres; invalid (0, negative, NaN, inf) pixels are 0.
    """
    check_depth_format(depth_format)
    raw = np.asarray(raw)
    if raw.ndim == 3:  # a 16-bit PNG saved with 3 identical channels, or a multi-channel EXR
        raw = raw[..., 0]
    divisor = DEPTH_FORMATS[depth_format][1]
    if divisor is not None:
        if raw.dtype.kind not in "ui":
            raise UsageError(f"depth format {depth_format!r} expects an integer (16-bit) image, got {raw.dtype}")
        depth = raw.astype(np.float32) / np.float32(divisor)
    else:
        depth = raw.astype(np.float32)
    with np.errstate(invalid="ignore"):
        depth[~np.isfinite(depth) | (depth < 0)] = 0.0
    return depth


def valid_depth(depth: np.ndarray) -> np.ndarray:
    """(H, W) bool: finite and > 0 (0 = no measurement)."""
    with np.errstate(invalid="ignore"):
        return np.isfinite(depth) & (depth > 0)


def read_depth_file(path: Path, depth_format: str) -> np.ndarray:
    """Read and decode one depth file (PNG via ``cv2.IMREAD_UNCHANGED``, EXR, NPY)."""
    suffix = path.suffix.lower()
    if suffix == ".npy":
        raw = np.load(path, allow_pickle=False)
    elif suffix == ".exr":
        raw = _read_exr(path)
    else:
        raw = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)  # IMREAD_GRAYSCALE would truncate to 8 bits
        if raw is None:
            raise DataError(f"depth {path}: not a readable image")
    if depth_format != "float" and suffix in (".npy", ".exr") and np.asarray(raw).dtype.kind == "f":
        raise UsageError(f"depth {path}: holds floats; use --depth-format float")
    if depth_format == "float" and np.asarray(raw).dtype.kind in "ui":
        raise UsageError(f"depth {path}: holds integers ({np.asarray(raw).dtype}); pick mm, tum or kitti")
    return decode_depth(raw, depth_format)


def _read_exr(path: Path) -> np.ndarray:
    """First usable channel (``Z``, ``Y``, ``R``, else any) of an EXR as float32."""
    import OpenEXR

    try:
        with OpenEXR.File(str(path)) as f:
            channels = f.channels()
            for name in ("Z", "Y", "R", "depth", *sorted(channels)):
                if name in channels:
                    return np.asarray(channels[name].pixels, dtype=np.float32)
    except Exception as exc:
        raise DataError(f"depth {path}: not a readable EXR ({exc})") from None
    raise DataError(f"depth {path}: EXR without channels")


def read_rgb(path: Path) -> np.ndarray:
    """(H, W, 3) uint8 RGB (8-bit; 16-bit images are scaled down)."""
    img = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if img is None:
        raise DataError(f"image {path}: not a readable image")
    if img.dtype == np.uint16:
        img = (img // 257).astype(np.uint8)
    if img.ndim == 2:
        img = np.repeat(img[..., None], 3, axis=2)
    return np.ascontiguousarray(img[..., 2::-1] if img.shape[2] >= 3 else np.repeat(img[..., :1], 3, axis=2))


def read_pair(key: str, rgb_path: Path, depth_path: Path, depth_format: str) -> DepthSample:
    """One RGB / depth file pair as a sample (``valid``: measured depth); :class:`DataError` when their sizes differ."""
    rgb = read_rgb(rgb_path)
    depth = read_depth_file(depth_path, depth_format)
    if depth.shape != rgb.shape[:2]:
        raise DataError(f"pair {key}: image {rgb.shape[1]}x{rgb.shape[0]} and depth "
                        f"{depth.shape[1]}x{depth.shape[0]} differ in size")
    return DepthSample(rgb=rgb, depth=depth, valid=valid_depth(depth), key=key)


def natural_key(s: str) -> tuple:
    """Sort key that orders the numbers in file names by value (``2`` before ``10``)."""
    return tuple(int(t) if t.isdigit() else t for t in re.split(r"(\d+)", s))
