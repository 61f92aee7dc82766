"""Crowd-counting export (``density``): head points and Gaussian density maps.

Layout (ShanghaiTech / GCC style; one flat stem ``SSSS_FFFFFF`` per frame)::

    OUT/images/SSSS_FFFFFF.png                    RGB (copy or link)
    OUT/ground_truth/GT_SSSS_FFFFFF.mat           ShanghaiTech: image_info{1}.location (N, 2) x, y; .number
    OUT/ground_truth/SSSS_FFFFFF.txt              one head per line: "x y" (pixels, 0-based, centres at integers)
    OUT/density_fixed/SSSS_FFFFFF.npy             (H, W) float32, Gaussian of sigma FIXED_SIGMA px per head
    OUT/density_adaptive/SSSS_FFFFFF.npy          (H, W) float32, geometry-adaptive sigma per head
    OUT/density.json                              the settings and every frame's count

With h5py importable (the ``train`` extra), each map is also written as ``.h5`` next to
the ``.npy`` with the dataset ``density`` (the CSRNet layout).

The heads are the frame's **visible** head points (``meta["people"][].head`` with
visibility ``"visible"``; older datasets: the ``head`` joint of ``joints_2d``): the count
is ``meta["visible_heads"]``.  Each head's Gaussian is evaluated at the pixel centres
within ``TRUNCATE`` sigmas and **normalised over the image** (divided by its sum inside
the image), so a head near the border still adds exactly 1 and every map sums to the
head count (up to float32 rounding).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from synthgen.core.labels import JOINT_NAMES
from synthgen.dataset import format as fmt
from synthgen.tools.exports import ExportOptions, ExportResult, frame_stem, iter_frames, place_file

#: Sigma in pixels of the fixed-kernel maps (GCC's generator uses 4).
FIXED_SIGMA = 4.0
#: Geometry-adaptive maps (MCNN, Zhang et al. 2016): sigma = BETA * mean distance to the K nearest heads.
ADAPTIVE_BETA = 0.3
ADAPTIVE_K = 3
#: Gaussians are cut off this many sigmas from their centre (scipy's default).
TRUNCATE = 4.0


def head_points(meta: dict[str, Any]) -> np.ndarray:
    """(N, 2) float64 pixel (x, y) of a frame's visible heads, in ``meta["people"]`` order."""
    index = JOINT_NAMES.index("head")
    points = []
    for person in meta.get("people", []):
        head = person.get("head")
        if head is None:
            joints = person.get("joints_2d")
            if isinstance(joints, dict):
                head = joints.get("head")
            elif isinstance(joints, list) and len(joints) > index:
                head = joints[index]
        if head is not None and head[2] == "visible":
            points.append((float(head[0]), float(head[1])))
    return np.array(points, dtype=np.float64).reshape(-1, 2)


def adaptive_sigmas(points: np.ndarray, fallback: float = FIXED_SIGMA, beta: float = ADAPTIVE_BETA,
                    k: int = ADAPTIVE_K) -> np.ndarray:
    """(N,) sigmas in pixels: ``beta`` times the mean distance to the ``k`` nearest other heads
    (fewer when the frame has fewer); ``fallback`` for a lone head, and at least 0.5 px."""
    n = len(points)
    if n < 2:
        return np.full(n, float(fallback))
    from scipy.spatial import cKDTree

    kk = min(k, n - 1)
    dist, _ = cKDTree(points).query(points, k=kk + 1)
    return np.maximum(beta * dist[:, 1:].mean(axis=1), 0.5)


def density_map(points: np.ndarray, sigmas: np.ndarray | float, shape: tuple[int, int],
                truncate: float = TRUNCATE) -> np.ndarray:
    """(H, W) float32 density: one Gaussian per point, each normalised to sum 1 over the image.

    Parameters
    ----------
    points : (N, 2) float
        Pixel (x, y), pixel centres at integers; points outside the image keep the part of
        their Gaussian that falls inside (normalised to 1 as well), none when none does.
    sigmas : (N,) float or float
        Standard deviations in pixels.
    shape : (H, W)
    """
    h, w = shape
    out = np.zeros((h, w), dtype=np.float64)
    sigmas = np.broadcast_to(np.asarray(sigmas, dtype=np.float64), (len(points),))
    for (x, y), s in zip(points, sigmas):
        r = truncate * s
        x0, x1 = max(int(np.ceil(x - r)), 0), min(int(np.floor(x + r)), w - 1)
        y0, y1 = max(int(np.ceil(y - r)), 0), min(int(np.floor(y + r)), h - 1)
        if x1 < x0 or y1 < y0:
            continue
        gx = np.exp(-0.5 * ((np.arange(x0, x1 + 1) - x) / s) ** 2)
        gy = np.exp(-0.5 * ((np.arange(y0, y1 + 1) - y) / s) ** 2)
        kernel = np.outer(gy, gx)
        total = kernel.sum()
        if total > 0:
            out[y0:y1 + 1, x0:x1 + 1] += kernel / total
    return out.astype(np.float32)


def _mat_bytes(points: np.ndarray) -> bytes:
    """A ShanghaiTech ``GT_*.mat``: ``image_info{1}.location`` (N, 2) and ``.number`` (MATLAB v5)."""
    import io

    from scipy.io import savemat

    info = np.zeros((1, 1), dtype=[("location", "O"), ("number", "O")])
    info[0, 0] = (points.astype(np.float64).reshape(-1, 2), np.array([[len(points)]], dtype=np.float64))
    cell = np.empty((1, 1), dtype=object)
    cell[0, 0] = info
    buf = io.BytesIO()
    savemat(buf, {"image_info": cell})
    return buf.getvalue()


def _npy_bytes(array: np.ndarray) -> bytes:
    import io

    buf = io.BytesIO()
    np.save(buf, array, allow_pickle=False)
    return buf.getvalue()


def _write_h5(path: Path, density: np.ndarray) -> None:
    import h5py

    def write(tmp: str) -> None:
        with h5py.File(tmp, "w") as f:
            f.create_dataset("density", data=density, compression="gzip")

    fmt.atomic_write(path, write, ".h5")


def _h5_available() -> bool:
    try:
        import h5py  # noqa: F401
    except ImportError:
        return False
    return True


def export(ds, out: Path, options: ExportOptions) -> ExportResult:
    """Write the counting layout; see the module docstring."""
    h5 = _h5_available()
    frames, heads, index = 0, 0, []
    for frame in iter_frames(ds, options.progress, "density"):
        meta = frame.meta
        stem = frame_stem(frame)
        shape = (int(meta["height"]), int(meta["width"]))
        points = head_points(meta)
        place_file(frame.path("rgb"), out / "images" / f"{stem}.png", options.images)
        fmt.write_bytes(out / "ground_truth" / f"GT_{stem}.mat", _mat_bytes(points))
        fmt.write_text(out / "ground_truth" / f"{stem}.txt", "".join(f"{x:.3f} {y:.3f}\n" for x, y in points))
        maps = {"density_fixed": density_map(points, FIXED_SIGMA, shape),
                "density_adaptive": density_map(points, adaptive_sigmas(points), shape)}
        for folder, density in maps.items():
            fmt.write_bytes(out / folder / f"{stem}.npy", _npy_bytes(density))
            if h5:
                _write_h5(out / folder / f"{stem}.h5", density)
        index.append({"stem": stem, "sequence": frame.sequence, "frame": frame.index, "count": len(points)})
        frames += 1
        heads += len(points)
    fmt.write_json(out / "density.json", {
        "heads": "visible head points (meta people[].head with visibility 'visible')",
        "fixed_sigma_px": FIXED_SIGMA, "adaptive": {"beta": ADAPTIVE_BETA, "k": ADAPTIVE_K, "fallback_px": FIXED_SIGMA},
        "truncate_sigmas": TRUNCATE, "normalised": "each Gaussian sums to 1 over the image",
        "h5": h5, "frames": index})
    return ExportResult("density", out, frames, {"heads": heads, "h5": "yes" if h5 else "no (h5py missing)"})
