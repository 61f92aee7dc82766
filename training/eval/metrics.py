"""Monocular depth metrics (numpy only; no torch needed).

Definitions (Eigen et al. 2014; KITTI depth-prediction benchmark), over the valid
pixels of one image, with ``p`` the predicted and ``g`` the ground-truth depth in
metres:

* ``delta1, delta2, delta3``: fraction of pixels with ``max(p/g, g/p) < 1.25, 1.25**2, 1.25**3``
* ``abs_rel``  = mean(|p - g| / g)
* ``sq_rel``   = mean((p - g)**2 / g)
* ``rmse``     = sqrt(mean((p - g)**2))                   (metres)
* ``rmse_log`` = sqrt(mean((log p - log g)**2))
* ``log10``    = mean(|log10 p - log10 g|)
* ``silog``    = sqrt(mean(d**2) - mean(d)**2) * 100,  d = log p - log g   (KITTI convention)

Valid pixels: the given mask AND finite ``g`` with ``min_depth < g <= max_depth``
(inclusive at the top so pixels exactly at the ROI limit count) AND inside the
optional Eigen crop.  Predictions are clipped to ``[min_depth, max_depth]`` (after
the optional alignment: ``none``, per-image ``median`` scaling or ``lsq`` scale and
shift in disparity, see :func:`align_prediction`), as in the usual evaluation code.  Metrics are
computed per image and then averaged over images (images with no valid pixel
are skipped and counted).
"""

from __future__ import annotations

import math
from typing import Any, Iterable, Mapping

import numpy as np

METRIC_NAMES: tuple[str, ...] = ("delta1", "delta2", "delta3", "abs_rel", "sq_rel", "rmse", "rmse_log",
                                 "log10", "silog")
#: True where higher is better (for the printed table).
HIGHER_IS_BETTER: dict[str, bool] = {m: m.startswith("delta") for m in METRIC_NAMES}

# The standard NYU Depth v2 evaluation crop (Eigen et al.) on 480 x 640 images.
_EIGEN_CROP = (45, 471, 41, 601)
_EIGEN_SHAPE = (480, 640)


def eigen_crop_box(height: int, width: int) -> tuple[int, int, int, int]:
    """(row0, row1, col0, col1) of the Eigen crop scaled to an image of this size.

    Exactly rows 45:471, cols 41:601 at 480 x 640; scaled proportionally and
    rounded half up otherwise (240 x 320 -> 23:236, 21:301).
    """
    r0, r1, c0, c1 = _EIGEN_CROP
    sh, sw = height / _EIGEN_SHAPE[0], width / _EIGEN_SHAPE[1]
    half_up = lambda v: int(math.floor(v + 0.5))  # noqa: E731  (Python's round() is half-to-even)
    return half_up(r0 * sh), half_up(r1 * sh), half_up(c0 * sw), half_up(c1 * sw)


def eigen_crop_mask(height: int, width: int) -> np.ndarray:
    """(H, W) bool, True inside :func:`eigen_crop_box`."""
    r0, r1, c0, c1 = eigen_crop_box(height, width)
    m = np.zeros((height, width), dtype=bool)
    m[r0:r1, c0:c1] = True
    return m


def valid_mask(gt: np.ndarray, valid: np.ndarray | None = None, min_depth: float = 1e-3,
               max_depth: float | None = None, eigen_crop: bool = False) -> np.ndarray:
    """(H, W) bool mask of the pixels that are evaluated (see module docstring)."""
    gt = np.asarray(gt, dtype=np.float64)
    with np.errstate(invalid="ignore"):
        m = np.isfinite(gt) & (gt > min_depth)
        if max_depth is not None:
            m &= gt <= max_depth
    if valid is not None:
        m &= np.asarray(valid).astype(bool)
    if eigen_crop:
        m &= eigen_crop_mask(*gt.shape[-2:])
    return m


ALIGNMENTS: tuple[str, ...] = ("none", "median", "lsq")


def align_prediction(p: np.ndarray, g: np.ndarray, mode: str, min_depth: float = 1e-3,
                     max_depth: float | None = None) -> tuple[np.ndarray, dict[str, float]]:
    """Align predicted depths ``p`` to ground truth ``g`` (both 1-D, the valid pixels of one image).

    ``none``: unchanged (metric depth).  ``median``: ``p * median(g) / median(p)``.
    ``lsq`` (MiDaS protocol, Ranftl et al. 2020): in inverse depth (disparity),
    ``s, t = argmin sum((s / p + t - 1 / g)^2)`` over the valid pixels (closed-form
    least squares), then depth = ``1 / (s / p + t)`` with the aligned disparity
    clamped to ``>= 1 / max_depth`` (so a negative or tiny disparity becomes the cap);
    metrics are then computed in depth as usual.  ``p`` is clipped to
    ``min_depth`` before inverting.  Returns ``(aligned, {"scale", "shift"})``.
    """
    if mode == "none":
        return p, {"scale": 1.0, "shift": 0.0}
    if mode == "median":
        s = float(np.median(g) / max(np.median(p), 1e-12))
        return p * s, {"scale": s, "shift": 0.0}
    if mode != "lsq":
        raise ValueError(f"alignment {mode!r}: must be one of {', '.join(ALIGNMENTS)}")
    x = 1.0 / np.maximum(np.nan_to_num(p, nan=min_depth), min_depth)
    y = 1.0 / g
    a = np.array([[np.dot(x, x), x.sum()], [x.sum(), float(x.size)]])
    b = np.array([np.dot(x, y), y.sum()])
    try:
        s, t = np.linalg.solve(a, b)
    except np.linalg.LinAlgError:  # constant prediction: shift only
        s, t = 0.0, float(y.mean())
    disp = s * x + t
    lo = 1.0 / max_depth if max_depth is not None else 1e-6
    return 1.0 / np.maximum(disp, lo), {"scale": float(s), "shift": float(t)}


def compute_metrics(pred: np.ndarray, gt: np.ndarray, valid: np.ndarray | None = None, *,
                    min_depth: float = 1e-3, max_depth: float | None = None, eigen_crop: bool = False,
                    median_scaling: bool = False, align: str = "none") -> dict[str, float] | None:
    """Metrics of one image.

    Parameters
    ----------
    pred, gt : (H, W) float
        Predicted and ground-truth depth in metres (``gt`` may hold +inf / NaN / 0
        for missing values).
    valid : (H, W) bool or uint8, optional
        Extra mask of pixels to evaluate (e.g. the synthgen ROI).
    min_depth, max_depth : float
        Caps in metres: ground truth outside ``(min_depth, max_depth]`` is ignored,
        predictions are clipped into ``[min_depth, max_depth]``.
    eigen_crop : bool
        Restrict to the (proportionally scaled) NYU Eigen crop.
    median_scaling : bool
        Multiply ``pred`` by median(gt) / median(pred) over the valid pixels first
        (for scale-ambiguous models); the same as ``align="median"``.
    align : {"none", "median", "lsq"}
        Per-image alignment before the metrics (:func:`align_prediction`).

    Returns
    -------
    dict or None
        ``{name: value}`` for :data:`METRIC_NAMES` (plus ``n_pixels``), or None if
        no pixel is valid.
    """
    pred = np.asarray(pred, dtype=np.float64)
    gt = np.asarray(gt, dtype=np.float64)
    if pred.shape != gt.shape:
        raise ValueError(f"pred {pred.shape} and gt {gt.shape} differ in shape")
    m = valid_mask(gt, valid, min_depth, max_depth, eigen_crop)
    if not m.any():
        return None
    p, g = pred[m], gt[m]
    if median_scaling and align == "none":
        align = "median"
    p, _ = align_prediction(p, g, align, min_depth, max_depth)
    p = np.clip(np.nan_to_num(p, nan=min_depth), min_depth, np.inf if max_depth is None else max_depth)
    ratio = np.maximum(p / g, g / p)
    d = np.log(p) - np.log(g)
    return {
        "delta1": float(np.mean(ratio < 1.25)),
        "delta2": float(np.mean(ratio < 1.25 ** 2)),
        "delta3": float(np.mean(ratio < 1.25 ** 3)),
        "abs_rel": float(np.mean(np.abs(p - g) / g)),
        "sq_rel": float(np.mean((p - g) ** 2 / g)),
        "rmse": float(np.sqrt(np.mean((p - g) ** 2))),
        "rmse_log": float(np.sqrt(np.mean(d ** 2))),
        "log10": float(np.mean(np.abs(np.log10(p) - np.log10(g)))),
        # max(., 0) guards against a tiny negative from rounding when d is constant
        "silog": float(np.sqrt(max(np.mean(d ** 2) - np.mean(d) ** 2, 0.0)) * 100.0),
        "n_pixels": int(m.sum()),
    }


class MetricAccumulator:
    """Average per-image metrics over a dataset.

    Examples
    --------
    >>> acc = MetricAccumulator()
    >>> acc.add(np.ones((2, 2)), np.ones((2, 2)))
    >>> acc.summary()["abs_rel"]
    0.0
    """

    def __init__(self, **kwargs: object) -> None:
        self.kwargs = kwargs  # forwarded to compute_metrics
        self.per_image: list[dict[str, float]] = []
        self.skipped = 0

    def add(self, pred: np.ndarray, gt: np.ndarray, valid: np.ndarray | None = None) -> dict[str, float] | None:
        """Compute and store one image's metrics (returned; None if it had no valid pixel)."""
        r = compute_metrics(pred, gt, valid, **self.kwargs)  # type: ignore[arg-type]
        if r is None:
            self.skipped += 1
        else:
            self.per_image.append(r)
        return r

    def summary(self) -> dict[str, float]:
        """Mean of each metric over images, plus ``n_images`` and ``n_skipped``."""
        return average_metrics(self.per_image) | {"n_images": len(self.per_image), "n_skipped": self.skipped}


def average_metrics(per_image: Iterable[Mapping[str, float]]) -> dict[str, float]:
    """Per-metric mean over images (NaN for every metric if there are none)."""
    rows = list(per_image)
    return {k: (float(np.mean([r[k] for r in rows])) if rows else float("nan")) for k in METRIC_NAMES}


def format_table(metrics: Mapping[str, float]) -> str:
    """Two-line fixed-width table of :data:`METRIC_NAMES` (arrows: better direction)."""
    heads = [f"{k}{'↑' if HIGHER_IS_BETTER[k] else '↓'}" for k in METRIC_NAMES]
    vals = [f"{metrics[k]:.4f}" if k != "silog" else f"{metrics[k]:.3f}" for k in METRIC_NAMES]
    w = [max(len(h), len(v)) + 2 for h, v in zip(heads, vals)]
    return "".join(h.rjust(n) for h, n in zip(heads, w)) + "\n" + "".join(v.rjust(n) for v, n in zip(vals, w))


def json_safe(value: Any) -> Any:
    """``value`` with NaN / +-inf floats replaced by None (recursively), so it is strict JSON.

    Metrics are NaN when no image had a valid pixel; ``synthgen.dataset.format.write_json``
    refuses non-finite floats, so results pass through this first.
    """
    if isinstance(value, dict):
        return {str(k): json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    if isinstance(value, (float, np.floating)) and not math.isfinite(value):
        return None
    return value


_RESAMPLES: dict[tuple[int, int, int], np.ndarray] = {}


def _resample_indices(n: int, n_resamples: int, seed: int) -> np.ndarray:
    """(n_resamples, n) indices drawn with ``default_rng(seed)`` (cached: identical for every call anyway)."""
    key = (n, n_resamples, seed)
    if key not in _RESAMPLES:
        if len(_RESAMPLES) > 16:
            _RESAMPLES.clear()
        _RESAMPLES[key] = np.random.default_rng(seed).integers(0, n, size=(n_resamples, n))
    return _RESAMPLES[key]


def bootstrap_ci(values: np.ndarray, n_resamples: int = 2000, level: float = 0.95,
                 seed: int = 0) -> tuple[float, float, float]:
    """``(mean, lo, hi)``: the mean of ``values`` (one per test image) and its percentile bootstrap CI.

    Images are resampled with replacement ``n_resamples`` times with a fixed
    ``numpy.random.default_rng(seed)``, so the interval is reproducible.  For a
    paired comparison pass the per-image differences of two models on the same
    images.  NaN entries are dropped; (nan, nan, nan) when nothing is left.
    """
    v = np.asarray(values, dtype=np.float64)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return float("nan"), float("nan"), float("nan")
    means = v[_resample_indices(v.size, n_resamples, seed)].mean(axis=1)
    a = (1.0 - level) / 2.0
    return float(v.mean()), float(np.quantile(means, a)), float(np.quantile(means, 1.0 - a))
