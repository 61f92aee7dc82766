"""The canonical camera: metric depth that does not depend on the lens (after Metric3D).

Metric depth from one image is ambiguous up to the focal length: scaling the scene
along the optical axis by ``f2 / f1`` and the focal length from ``f1`` to ``f2``
gives the same image.  A camera-aware model (config ``camera_aware``) therefore
learns *canonical* depth: every target is scaled by ``f_c / f``, where ``f`` is the
frame's horizontal focal length in the model's input pixels and ``f_c`` the
canonical camera's (config ``canonical_focal``), and prediction divides it out
with the image's own ``f``.  Two frames whose pixels agree then have the same
target, whatever the lens (docs/training.md says why the targets are scaled
rather than the images resized).

``f`` in input pixels: the model sees every image squashed (or short-side resized
and cropped) to S x S, so ``f = fx S / W`` (squash) or ``fx S / min(W, H)`` (crop).
When nothing is known about a camera, :data:`DEFAULT_HFOV_DEG` is assumed: the
canonical camera's own field of view, so an unknown camera is read as canonical.

numpy only.  Both directions return float64, so a float32 depth map taken to
canonical metres and back, ``from_canonical(to_canonical(d)).astype(np.float32)``,
is ``d`` bit for bit (the float64 error is far below float32's half step).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from synthgen.errors import UsageError

#: Degrees: the horizontal field of view of the default canonical camera, and the one
#: assumed for an image whose camera is unknown (no --hfov / --K, no intrinsics in the data).
DEFAULT_HFOV_DEG = 60.0


def focal_from_hfov(width: float, hfov_deg: float) -> float:
    """Pixels: the focal length of a centred pinhole ``width`` pixels wide with this horizontal field of view."""
    return 0.5 * float(width) / math.tan(math.radians(hfov_deg) / 2.0)


def default_canonical_focal(size: int) -> float:
    """Pixels at the input size S: the canonical focal length of :data:`DEFAULT_HFOV_DEG` (``0.5 S / tan 30``)."""
    return focal_from_hfov(size, DEFAULT_HFOV_DEG)


def input_focal(fx: float, width: int, height: int, size: int, resize_mode: str = "squash") -> float:
    """The horizontal focal length in the model's S x S input pixels.

    Parameters
    ----------
    fx : float
        Pixels, at the image's own size ``width`` x ``height``.
    size : int
        The model's input size S.
    resize_mode : {"squash", "crop"}
        How the image is brought to S x S (:func:`training.data.resize.resize_sample`).
    """
    if resize_mode == "squash":
        return float(fx) * size / width
    if resize_mode == "crop":
        return float(fx) * size / min(width, height)
    raise ValueError(f"resize mode {resize_mode!r}")


def _scaled(depth: np.ndarray, factor: float) -> np.ndarray:
    return np.asarray(depth, dtype=np.float64) * factor


def to_canonical(depth_m: np.ndarray, f_input: float, f_canonical: float) -> np.ndarray:
    """Metres -> canonical metres, ``d * f_canonical / f_input`` (any shape; +inf stays +inf).

    Parameters
    ----------
    depth_m : ndarray, float
        Depth of a frame whose horizontal focal length is ``f_input`` (input pixels).
    f_input, f_canonical : float
        Pixels at the model's input size.

    Returns
    -------
    ndarray, float64, same shape.
    """
    return _scaled(depth_m, float(f_canonical) / float(f_input))


def from_canonical(depth_c: np.ndarray, f_input: float, f_canonical: float) -> np.ndarray:
    """Inverse of :func:`to_canonical`: canonical metres -> metres of the camera with ``f_input`` (float64)."""
    return _scaled(depth_c, float(f_input) / float(f_canonical))


def hfov_intrinsics(width: int, height: int, hfov_deg: float, flag: str = "--hfov") -> np.ndarray:
    """(3, 3) float64 ``K`` of a centred pinhole with square pixels; :class:`UsageError` naming ``flag``."""
    from synthgen.core.camera import intrinsics

    if not (isinstance(hfov_deg, (int, float)) and 1.0 <= hfov_deg < 179.0):
        raise UsageError(f"{flag} {hfov_deg}: must be a horizontal field of view in degrees, 1..179")
    return intrinsics(width, height, focal_from_hfov(width, hfov_deg))


def parse_intrinsics(text: str, flag: str = "--K") -> np.ndarray:
    """(3, 3) float64 ``K`` from ``fx,fy,cx,cy``, 9 numbers, or a JSON file / text holding a 3x3 matrix.

    Raises
    ------
    UsageError
        Not one of these forms, or not an intrinsic matrix (fx, fy > 0, last row 0 0 1).
    """
    raw = Path(text).read_text() if Path(text).is_file() else text
    try:
        vals = np.asarray(json.loads(raw) if raw.strip().startswith(("[", "{")) else
                          [float(v) for v in raw.split(",")], dtype=np.float64)
    except (ValueError, TypeError, json.JSONDecodeError):
        raise UsageError(f"{flag} {text}: expected fx,fy,cx,cy, 9 numbers or a JSON 3x3 matrix") from None
    if vals.size == 4:
        fx, fy, cx, cy = vals
        vals = np.array([[fx, 0, cx], [0, fy, cy], [0, 0, 1]], dtype=np.float64)
    if vals.size != 9 or not np.all(np.isfinite(vals)):
        raise UsageError(f"{flag} {text}: expected fx,fy,cx,cy, 9 numbers or a JSON 3x3 matrix")
    M = vals.reshape(3, 3)
    if not (M[0, 0] > 0 and M[1, 1] > 0 and np.allclose(M[2], [0, 0, 1])):
        raise UsageError(f"{flag} {text}: not an intrinsic matrix (fx, fy > 0, last row 0 0 1)")
    return M


def as_intrinsics(K: Any) -> np.ndarray:
    """(3, 3) float64 from a 3x3 matrix or ``(fx, fy, cx, cy)``."""
    a = np.asarray(K, dtype=np.float64)
    if a.size == 4:
        fx, fy, cx, cy = a.ravel()
        return np.array([[fx, 0, cx], [0, fy, cy], [0, 0, 1]], dtype=np.float64)
    return a.reshape(3, 3)


def camera_record(aware: bool, canonical_focal: float, size: int) -> dict[str, Any]:
    """What a checkpoint stores about its camera (``ckpt["camera"]``)."""
    return {"aware": bool(aware), "canonical_focal": float(canonical_focal), "size": int(size),
            "default_hfov_deg": DEFAULT_HFOV_DEG}
