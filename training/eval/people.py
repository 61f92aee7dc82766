"""People-level evaluation of a depth map on synthgen data: per-person depth and ground-plane errors.

For every visible person of a frame (``people[]`` entries of the frame metadata
with pixels in the instance pass and finite ground-truth depth there):

``depth_abs_m``, ``depth_rel``
    The median over the person's instance pixels of ``|pred - gt|`` (metres) and
    of ``|pred - gt| / gt``.
``ground_error_m`` (the **body-median estimator**, the main number)
    Every instance pixel is back-projected with the *predicted* depth into the
    world (undistorted first with the frame's lens ``dist`` when present, by
    :func:`synthgen.core.lens.undistort_pixels`, then :func:`synthgen.core.camera.unproject`:
    ``X_cam = K^-1 [u, v, 1] z``, ``X_world = R^T (X_cam - t)`` with ``world_to_camera = [R t]``).  The points
    are projected onto the ground plane (z = 0, i.e. their x, y are kept) and the
    person is placed at their per-axis median.  The error is the horizontal
    distance in metres to the true ``position`` (the ground point between the
    feet).  With perfect depth this estimator is exact for a flat person facing the
    camera; for a real body it is biased by about half the body's thickness
    towards the camera (the visible surface is the front): the ``oracle_*``
    numbers, the same estimator fed the ground-truth depth, show that floor.
``foot_error_m`` (the **foot-point variant**)
    The same, with only the pixels in the lowest 10 % of the mask's rows (the
    feet and lower legs), back-projected with the predicted depth; median x, y.

Bins: by the true distance, the 3-D distance from the camera centre to the
person's torso centre (``position + [0, 0, 0.62 height]``), in 0-10, 10-25,
25-50, 50+ m; and by the metadata's ``visible_fraction`` (visible / unoccluded
silhouette pixels; ``unknown`` when the metadata has none) in 0-0.25, 0.25-0.5,
0.5-0.75, 0.75-1.  Each group reports ``count``, the median and the 90th percentile, and
``spearman``: the rank correlation of the predicted and true person depths (each the median over
the person's instance pixels), i.e. whether the map orders people by distance (None below 3 people).

Resolution: predictions are compared at the label resolution; a prediction at
another size (the model's S x S) is resized bilinearly to the label size first,
which keeps pixel centres aligned (OpenCV's half-pixel convention), so the
frame's ``K`` applies unchanged.  :func:`scale_intrinsics` gives the matching
``K`` at another size for code that works there instead.

Alignment (``align``): the per-image alignment of :mod:`training.eval.metrics`
(``none``, ``median``, ``lsq``) fitted on the frame's valid (ROI) pixels and
applied to the whole depth map before the person errors.
"""

from __future__ import annotations

from typing import Any, Iterable, Mapping

import cv2
import numpy as np

from synthgen.core.camera import unproject
from synthgen.core.lens import is_identity, undistort_pixels

from .people_boxes import spearman

DISTANCE_BINS: tuple[tuple[str, float, float], ...] = (("0-10 m", 0.0, 10.0), ("10-25 m", 10.0, 25.0),
                                                       ("25-50 m", 25.0, 50.0), ("50+ m", 50.0, np.inf))
VISIBILITY_BINS: tuple[tuple[str, float, float], ...] = (("0-0.25", 0.0, 0.25), ("0.25-0.5", 0.25, 0.5),
                                                         ("0.5-0.75", 0.5, 0.75), ("0.75-1", 0.75, 1.0001))
ERROR_KEYS = ("ground_error_m", "foot_error_m", "depth_abs_m", "depth_rel", "oracle_ground_error_m")
FOOT_FRACTION = 0.10
TORSO_HEIGHT = 0.62
MIN_PIXELS = 4


def scale_intrinsics(K: np.ndarray, sx: float, sy: float) -> np.ndarray:
    """``K`` of the same camera at an image scaled by ``sx``, ``sy`` (pixel centres at integers).

    ``fx' = sx fx``, ``cx' = (cx + 0.5) sx - 0.5`` (likewise y): what ``cv2.resize`` does to pixels.
    """
    K = np.asarray(K, dtype=np.float64).copy()
    K[0, 0] *= sx
    K[0, 1] *= sx
    K[1, 1] *= sy
    K[0, 2] = (K[0, 2] + 0.5) * sx - 0.5
    K[1, 2] = (K[1, 2] + 0.5) * sy - 0.5
    return K


def back_project(u: np.ndarray, v: np.ndarray, z: np.ndarray, K: np.ndarray, world_to_camera: np.ndarray,
                 dist: np.ndarray | None = None) -> np.ndarray:
    """(N, 3) world points of pixels ``(u, v)`` at planar depth ``z`` (undistorted with ``dist`` if given).

    :func:`synthgen.core.lens.undistort_pixels` (the renderer's own lens model) then
    :func:`synthgen.core.camera.unproject`.
    """
    uv = np.stack([u, v], axis=1).astype(np.float64)
    if dist is not None and not is_identity(dist):
        uv = undistort_pixels(uv, K, dist)
    return unproject(uv, z, K, np.asarray(world_to_camera, dtype=np.float64))


def camera_centre(world_to_camera: np.ndarray) -> np.ndarray:
    T = np.asarray(world_to_camera, dtype=np.float64)
    return -T[:3, :3].T @ T[:3, 3]


def _align_map(pred: np.ndarray, gt: np.ndarray, valid: np.ndarray, align: str, min_depth: float,
               max_depth: float | None) -> np.ndarray:
    """The whole depth map aligned with the scale/shift fitted on the valid pixels."""
    if align == "none":
        return pred
    from .metrics import align_prediction, valid_mask

    m = valid_mask(gt, valid, min_depth, max_depth)
    if not m.any():
        return pred
    _, ab = align_prediction(pred[m].astype(np.float64), gt[m].astype(np.float64), align, min_depth, max_depth)
    if align == "median":
        return (pred * ab["scale"]).astype(np.float32)
    disp = ab["scale"] / np.maximum(pred.astype(np.float64), min_depth) + ab["shift"]
    lo = 1.0 / max_depth if max_depth is not None else 1e-6
    return (1.0 / np.maximum(disp, lo)).astype(np.float32)


def person_errors(pred: np.ndarray, gt: np.ndarray, instance: np.ndarray, meta: Mapping[str, Any], *,
                  valid: np.ndarray | None = None, align: str = "none", min_depth: float = 1e-3,
                  max_depth: float | None = None, key: str = "") -> list[dict[str, Any]]:
    """Per-person errors of one frame (see the module docstring).

    Parameters
    ----------
    pred : (h, w) float
        Predicted depth in metres, at any resolution (resized to the label size).
    gt : (H, W) float
        Ground-truth planar depth (+inf for sky).
    instance : (H, W) int
        Person ids (0 = none).
    meta : dict
        Frame metadata: ``K``, ``world_to_camera``, optional ``dist``, ``people``
        (``id``, ``position``, optional ``height``, ``visible_fraction``).
    valid : (H, W) bool, optional
        Pixels for fitting the alignment (the ROI); default: finite ``gt``.
    align : {"none", "median", "lsq"}
    min_depth, max_depth : float
        Predictions are clipped into this range (as the depth metrics do).

    Returns
    -------
    list of dicts: ``key``, ``id``, ``distance_m``, ``visible_fraction`` (or None),
    ``n_pixels``, ``depth_pred_m`` and ``depth_true_m`` (medians over the person's pixels, metres),
    and :data:`ERROR_KEYS`.
    """
    gt = np.asarray(gt, dtype=np.float32)
    H, W = gt.shape
    pred = np.asarray(pred, dtype=np.float32)
    if pred.shape != (H, W):
        pred = cv2.resize(pred, (W, H), interpolation=cv2.INTER_LINEAR)
    finite = np.isfinite(gt) & (gt > 0)
    pred = _align_map(pred, gt, finite if valid is None else (valid & finite), align, min_depth, max_depth)
    pred = np.clip(np.nan_to_num(pred, nan=min_depth), min_depth, np.inf if max_depth is None else max_depth)
    K = np.asarray(meta["K"], dtype=np.float64)
    T = np.asarray(meta["world_to_camera"], dtype=np.float64)
    dist = np.asarray(meta["dist"], dtype=np.float64) if meta.get("dist") is not None else None
    centre = camera_centre(T)
    instance = np.asarray(instance)
    out: list[dict[str, Any]] = []
    for person in meta.get("people", []):
        pid = int(person["id"])
        if not person.get("visible_pixels", 1):
            continue
        m = (instance == pid) & finite
        if int(m.sum()) < MIN_PIXELS:
            continue
        v, u = np.nonzero(m)
        zp, zg = pred[v, u].astype(np.float64), gt[v, u].astype(np.float64)
        pos = np.asarray(person["position"], dtype=np.float64)
        height = float(person.get("height", 1.75))
        torso = pos + np.array([0.0, 0.0, TORSO_HEIGHT * height])
        pts = back_project(u, v, zp, K, T, dist)
        oracle = back_project(u, v, zg, K, T, dist)
        foot_rows = v >= v.max() - max(FOOT_FRACTION * (v.max() - v.min()), 0.0)
        est = np.median(pts[:, :2], axis=0)
        foot = np.median(pts[foot_rows, :2], axis=0)
        est_o = np.median(oracle[:, :2], axis=0)
        err = np.abs(zp - zg)
        vf = person.get("visible_fraction")
        out.append({"key": key, "id": pid, "distance_m": float(np.linalg.norm(torso - centre)),
                    "visible_fraction": None if vf is None else float(vf), "n_pixels": int(m.sum()),
                    "ground_error_m": float(np.linalg.norm(est - pos[:2])),
                    "foot_error_m": float(np.linalg.norm(foot - pos[:2])),
                    "depth_abs_m": float(np.median(err)), "depth_rel": float(np.median(err / zg)),
                    "depth_pred_m": float(np.median(zp)), "depth_true_m": float(np.median(zg)),
                    "oracle_ground_error_m": float(np.linalg.norm(est_o - pos[:2]))})
    return out


def _stats(rows: list[Mapping[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {"count": len(rows)}
    for k in ERROR_KEYS:
        vals = np.asarray([r[k] for r in rows], dtype=np.float64)
        out[k] = ({"median": float(np.median(vals)), "p90": float(np.percentile(vals, 90))} if vals.size
                  else {"median": None, "p90": None})
    rho = spearman([r["depth_pred_m"] for r in rows], [r["depth_true_m"] for r in rows])
    out["spearman"] = None if not np.isfinite(rho) else rho
    return out


def summarize_people(persons: Iterable[Mapping[str, Any]]) -> dict[str, Any]:
    """``count``, median / p90 of :data:`ERROR_KEYS` overall, ``by_distance`` and ``by_visibility``."""
    rows = list(persons)
    out = _stats(rows)
    out["by_distance"] = {name: _stats([r for r in rows if lo <= r["distance_m"] < hi])
                          for name, lo, hi in DISTANCE_BINS}
    vis: dict[str, Any] = {name: _stats([r for r in rows if r["visible_fraction"] is not None
                                         and lo <= r["visible_fraction"] < hi]) for name, lo, hi in VISIBILITY_BINS}
    unknown = [r for r in rows if r["visible_fraction"] is None]
    if unknown:
        vis["unknown"] = _stats(unknown)
    out["by_visibility"] = vis
    return out


def _fmt(v: Any, digits: int = 2) -> str:
    return "-" if v is None else f"{v:.{digits}f}"


def people_table(summary: Mapping[str, Any]) -> str:
    """Readable fixed-width table: one row per group, median / p90 of each error."""
    heads = ["group", "count", "ground m (med/p90)", "foot m (med/p90)", "depth abs m (med/p90)",
             "depth rel (med/p90)", "oracle ground m", "Spearman ρ"]
    rows = [heads]

    def row(name: str, s: Mapping[str, Any]) -> list[str]:
        cell = lambda k, d=2: f"{_fmt(s[k]['median'], d)} / {_fmt(s[k]['p90'], d)}"  # noqa: E731
        return [name, str(s["count"]), cell("ground_error_m"), cell("foot_error_m"), cell("depth_abs_m"),
                cell("depth_rel", 3), _fmt(s["oracle_ground_error_m"]["median"]), _fmt(s.get("spearman"), 3)]

    rows.append(row("all", summary))
    for name, s in summary["by_distance"].items():
        rows.append(row(f"distance {name}", s))
    for name, s in summary["by_visibility"].items():
        rows.append(row(f"visible {name}", s))
    w = [max(len(r[j]) for r in rows) for j in range(len(heads))]
    return "\n".join("  ".join(c.ljust(w[j]) if j == 0 else c.rjust(w[j]) for j, c in enumerate(r)) for r in rows)
