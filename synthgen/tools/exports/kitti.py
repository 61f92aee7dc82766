"""KITTI depth-completion style export (``kitti-depth``).

Layout (one "drive" per sequence, 10-digit frame numbers as in KITTI)::

    OUT/synthgen_SSSS_sync/image_02/data/FFFFFFFFFF.png                  RGB (copy or link)
    OUT/synthgen_SSSS_sync/proj_depth/groundtruth/image_02/FFFFFFFFFF.png  uint16 depth
    OUT/synthgen_SSSS_sync/intrinsics/FFFFFFFFFF.txt                     K, 9 numbers on one line (row-major)
    OUT/synthgen_SSSS_sync/calib_cam_to_cam.txt                          KITTI-style K_02 / S_rect_02 / P_rect_02

With ``--passes flow`` datasets, each frame's forward flow is written as a KITTI flow PNG::

    OUT/synthgen_SSSS_sync/flow_noc/image_02/FFFFFFFFFF.png              uint16 RGB flow to frame F + 1

(KITTI's ``flow_noc``: valid only where the point is seen in the next frame.)  Flow encoding
(KITTI's): ``R = u * 64 + 2^15``, ``G = v * 64 + 2^15`` (rounded, uint16), ``B = 1`` where valid,
else 0 (all of R, G, B are 0 there); decode ``u = (R - 2^15) / 64`` where ``B > 0``.  Flow beyond
+-511.98 px does not fit and is written invalid.

Depth encoding (KITTI's): ``png = round(depth_m * 256)`` as uint16, and 0 means
"no ground truth".  0 is written for sky (non-finite depth), and for depth that does
not fit: the largest code 65535 is 255.996 m, so depth >= 255.998 m (rounding past
65535) is clipped to 0 (invalid), not saturated.  Decode with ``png / 256.0`` where
``png > 0``; the quantisation error is at most 1/512 m.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from synthgen.dataset import format as fmt
from synthgen.tools.exports import ExportOptions, ExportResult, iter_frames, place_file

#: Largest depth in metres that the uint16 encoding keeps (round(d * 256) <= 65535).
MAX_DEPTH = 65535.5 / 256.0


def encode_depth(depth: np.ndarray) -> np.ndarray:
    """(H, W) float metres -> (H, W) uint16 KITTI depth (``round(d * 256)``, 0 = invalid)."""
    depth = np.asarray(depth, dtype=np.float64)
    with np.errstate(invalid="ignore", over="ignore"):
        scaled = np.rint(depth * 256.0)
        valid = np.isfinite(depth) & (depth > 0) & (scaled <= 65535)
    return np.where(valid, scaled, 0).astype(np.uint16)


def encode_flow(flow: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """(H, W, 2) float pixels + (H, W) bool -> (H, W, 3) uint16 KITTI flow PNG (R, G, B = u, v, valid)."""
    flow = np.asarray(flow, dtype=np.float64)
    scaled = np.rint(flow * 64.0 + 2.0 ** 15)
    ok = np.asarray(valid, dtype=bool) & np.isfinite(scaled).all(axis=-1) & \
        (scaled >= 0).all(axis=-1) & (scaled <= 65535).all(axis=-1)
    out = np.zeros(flow.shape[:2] + (3,), dtype=np.uint16)
    out[ok, :2] = scaled[ok]
    out[ok, 2] = 1
    return out


def decode_flow(png: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(H, W, 3) uint16 KITTI flow PNG (RGB) -> (H, W, 2) float32 pixels, (H, W) bool valid."""
    png = np.asarray(png)
    flow = (png[..., :2].astype(np.float32) - 2.0 ** 15) / 64.0
    return flow, png[..., 2] > 0


def decode_depth(png: np.ndarray) -> np.ndarray:
    """(H, W) uint16 KITTI depth -> float32 metres, NaN where there is no value."""
    png = np.asarray(png)
    return np.where(png > 0, png.astype(np.float32) / 256.0, np.nan).astype(np.float32)


def drive_name(sequence: int) -> str:
    """``synthgen_SSSS_sync`` (KITTI drives end in ``_sync``)."""
    return f"synthgen_{sequence:04d}_sync"


def _numbers(values) -> str:
    return " ".join(f"{float(v):.12e}" for v in np.asarray(values, dtype=np.float64).ravel())


def calib_text(K: np.ndarray, width: int, height: int, dist=None) -> str:
    """A ``calib_cam_to_cam.txt`` for camera 02 (rectified = the camera itself; ``D_02`` is the
    frame's ``dist``, zero unless the dataset was rendered with ``--camera cctv``)."""
    P = np.hstack([np.asarray(K, np.float64), np.zeros((3, 1))])
    return "\n".join([
        "calib_time: synthgen",
        f"S_02: {float(width):.6e} {float(height):.6e}",
        f"K_02: {_numbers(K)}",
        f"D_02: {_numbers(np.zeros(5) if dist is None else np.asarray(dist, np.float64))}",
        f"R_02: {_numbers(np.eye(3))}",
        f"T_02: {_numbers(np.zeros(3))}",
        f"S_rect_02: {float(width):.6e} {float(height):.6e}",
        f"R_rect_02: {_numbers(np.eye(3))}",
        f"P_rect_02: {_numbers(P)}",
    ]) + "\n"


def export(ds, out: Path, options: ExportOptions) -> ExportResult:
    """Write the KITTI-like tree; see the module docstring."""
    frames, valid, total = 0, 0, 0
    calib_done: set[int] = set()
    has_flow = "flow_fw" in fmt.extra_passes(ds.header.get("config") or {})
    for frame in iter_frames(ds, options.progress, "kitti-depth"):
        drive = out / drive_name(frame.sequence)
        name = f"{frame.index:010d}"
        png = encode_depth(frame.depth)
        fmt.write_png(drive / "proj_depth" / "groundtruth" / "image_02" / f"{name}.png", png)
        place_file(frame.path("rgb"), drive / "image_02" / "data" / f"{name}.png", options.images)
        K = frame.K
        fmt.write_text(drive / "intrinsics" / f"{name}.txt", _numbers(K) + "\n")
        if has_flow:
            fmt.write_png(drive / "flow_noc" / "image_02" / f"{name}.png", encode_flow(frame.flow_fw, frame.flow_fw_valid))
        if frame.sequence not in calib_done:
            meta = frame.meta
            fmt.write_text(drive / "calib_cam_to_cam.txt",
                           calib_text(K, meta["width"], meta["height"], meta.get("dist")))
            calib_done.add(frame.sequence)
        frames += 1
        valid += int(np.count_nonzero(png))
        total += png.size
    return ExportResult("kitti-depth", out, frames, {"drives": len(calib_done),
                                                     "valid depth pixels": f"{100.0 * valid / max(total, 1):.1f}%"})
