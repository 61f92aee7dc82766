"""``localize``: person boxes + a depth map per frame -> people on the ground plane.

For each box the person depth comes from the depth map exactly as in the people-v1 evaluator
(:func:`training.eval.people_boxes.person_depth`: median of the central band + the surface
offset) and the body centre is the box-centre ray scaled to it.  Two more points per box:

* the **foot point**: the ray through the middle of the box's bottom edge, scaled to the median
  depth of the box's bottom strip (the lowest 15 % of its rows, central third of its columns;
  around the feet the ground has the feet's depth, so the strip reads it even when it misses
  the legs);
* the **head point**: the ray through the middle of the top edge at the person depth.

With ``--scale heights`` every depth is multiplied by one factor, the median over the *whole*
boxes (not cut by the image's top or bottom edge; visibility >= 0.9 where the boxes give it) of
``z_height / z``, where ``z_height`` is the depth at which a standing person of ``--person-height``
spans the box (:func:`training.eval.people_boxes.box_height_depths`, with world up from the pose or
the fitted ground plane, whose normal a scale leaves unchanged): the camera's metric scale from the
people it sees, with no ground truth.  ``--fuse-heights`` then moves each box's centre and head to
its height depth unless that reads over 10 % farther than the map's (a short box: occluded, cut);
the foot points keep the map's depth.

Without ``--pose`` the ground plane is fitted through the foot points of all boxes of the
sequence (:func:`synthgen.core.ground.fit_ground_plane`: RANSAC, then a least-squares refit),
which gives the camera height and tilt.  Positions are the body centres in that world (x, y on
the ground, z the centre's height above it); a person's height is the head point's height minus
the foot point's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any, Callable, Iterable, Sequence

import numpy as np

from training.eval.people_boxes import PERSON_HEIGHT_M, Estimator, box_cut, box_height_depths, central_span, \
    centre_rays, fuse_heights, person_depth, pixel_rays, whole_people, world_up

FOOT_STRIP = 0.15


@dataclass
class Located:
    """One box placed in 3D: camera-axis points (metres) of the body centre, foot and head."""

    frame: int
    id: int
    depth_m: float
    centre: np.ndarray
    foot: np.ndarray
    head: np.ndarray
    bbox: tuple[float, float, float, float] = (math.nan,) * 4
    visibility: float = math.nan


def foot_depth(depth: np.ndarray, bbox: Sequence[float]) -> float:
    """Median valid depth of the bottom strip of the box (central third of the columns); NaN if none."""
    H, W = depth.shape
    x0, y0, x1, y1 = (float(v) for v in bbox)
    c0, c1 = central_span(x0, x1, 1.0 / 3.0, W)
    r1 = min(int(math.floor(y1)), H - 1)
    r0 = max(int(math.ceil(y1 - FOOT_STRIP * (y1 - y0))), 0)
    r0 = min(r0, r1)
    if c1 < c0 or r1 < 0:
        return math.nan
    vals = depth[r0:r1 + 1, c0:c1 + 1].ravel()
    vals = vals[np.isfinite(vals) & (vals > 0)]
    return float(np.median(vals)) if vals.size else math.nan


def locate_frame(depth: np.ndarray, boxes: Sequence[Any], K: np.ndarray, dist: np.ndarray | None,
                 estimator: Estimator) -> list[Located]:
    """The :class:`Located` of each box of one frame (boxes without a valid depth are left out)."""
    out = []
    for b in boxes:
        x0, y0, x1, y1 = b.bbox
        z = person_depth(depth, b.bbox, estimator)
        zf = foot_depth(depth, b.bbox)
        if not (math.isfinite(z) and z > 0):
            continue
        u = (x0 + x1) / 2.0
        rc, rf, rh = pixel_rays(np.array([[u, (y0 + y1) / 2.0], [u, y1], [u, y0]]), K, dist)
        out.append(Located(b.frame, b.id, z, rc * z, rf * (zf if math.isfinite(zf) else np.nan), rh * z,
                           tuple(b.bbox), float(b.visibility)))
    return out


def locate_all(boxes: Sequence[Any], depth_of: Callable[[int], np.ndarray], K: np.ndarray,
               dist: np.ndarray | None, estimator: Estimator, progress: bool = False) -> list[Located]:
    """Every box of every frame; ``depth_of(frame index)`` gives that frame's depth map."""
    from tqdm import tqdm

    by_frame: dict[int, list[Any]] = {}
    for b in boxes:
        by_frame.setdefault(b.frame, []).append(b)
    out: list[Located] = []
    for f in tqdm(sorted(by_frame), desc="localize", disable=not progress, leave=False):
        out += locate_frame(depth_of(f), by_frame[f], K, dist, estimator)
    return out


def ground_pose(located: Sequence[Located], pose: np.ndarray | None = None, seed: int = 0) -> tuple[np.ndarray,
                                                                                                    dict[str, Any]]:
    """``(world_from_camera, fit info)``: the given ``pose``, or the RANSAC ground plane of the foot points."""
    from synthgen.core.ground import fit_ground_plane, height_and_pitch, world_from_camera_on_ground
    from synthgen.errors import DataError

    if pose is not None:
        h, pitch = height_and_pitch(pose)
        return pose, {"source": "pose", "camera_height_m": h, "pitch_deg": pitch}
    feet = np.stack([p.foot for p in located]) if located else np.zeros((0, 3))
    try:
        fit = fit_ground_plane(feet, seed=seed)
    except ValueError as exc:
        raise DataError(f"cannot fit the ground plane ({exc}); give --pose") from None
    T = world_from_camera_on_ground(fit.normal, fit.offset)
    return T, {"source": "ransac", "camera_height_m": fit.camera_height, "pitch_deg": fit.pitch_deg,
               "roll_deg": fit.roll_deg, "foot_points": int(np.isfinite(feet).all(axis=1).sum()),
               "inliers": int(fit.inliers.sum()), "normal_cam": fit.normal.tolist()}


def _height_depths(located: Sequence[Located], K: np.ndarray, dist: np.ndarray | None,
                   world_from_camera: np.ndarray, person_height_m: float) -> np.ndarray:
    """(N,) the height depth of every box (:func:`training.eval.people_boxes.box_height_depths`)."""
    b = np.asarray([p.bbox for p in located], dtype=np.float64).reshape(-1, 4)
    return box_height_depths(b, centre_rays(b, K, dist), K, world_up(world_from_camera), person_height_m)


def height_scale(located: Sequence[Located], K: np.ndarray, dist: np.ndarray | None, world_from_camera: np.ndarray,
                 image_height: int, person_height_m: float = PERSON_HEIGHT_M) -> tuple[float, int]:
    """``(scale, boxes used)``: the ``--scale heights`` factor of every depth (module docstring).

    Raises :class:`synthgen.errors.DataError` when no box gives a height depth.
    """
    from synthgen.errors import DataError

    if not located:
        raise DataError("--scale heights: no person box to take the scale from")
    ratio = _height_depths(located, K, dist, world_from_camera, person_height_m) / \
        np.asarray([p.depth_m for p in located])
    whole = whole_people(box_cut(np.asarray([p.bbox for p in located]), image_height),
                         np.asarray([p.visibility for p in located]))
    ok = np.isfinite(ratio) & (ratio > 0)
    r = ratio[ok & whole] if (ok & whole).any() else ratio[ok]
    if not r.size:
        raise DataError("--scale heights: no person box gives a height depth (boxes reach behind the camera?)")
    return float(np.median(r)), int(r.size)


def fuse_located(located: Sequence[Located], K: np.ndarray, dist: np.ndarray | None, world_from_camera: np.ndarray,
                 person_height_m: float = PERSON_HEIGHT_M) -> tuple[list[Located], int]:
    """``--fuse-heights``: each box's centre and head at its height depth unless that reads over 10 % farther
    than the (already height-scaled) map's depth (:func:`training.eval.people_boxes.fuse_heights`); the foot
    points, which the ground plane is fitted to, keep the map.  Returns the boxes and how many moved."""
    if not located:
        return [], 0
    z = np.asarray([p.depth_m for p in located])
    fused = fuse_heights(z, _height_depths(located, K, dist, world_from_camera, person_height_m))
    out = [replace(p, depth_m=float(zf), centre=p.centre * (zf / p.depth_m), head=p.head * (zf / p.depth_m))
           for p, zf in zip(located, fused)]
    return out, int(np.sum(fused != z))


def rescale(located: Iterable[Located], scale: float) -> list[Located]:
    """Every depth and point times ``scale``."""
    return [replace(p, depth_m=p.depth_m * scale, centre=p.centre * scale, foot=p.foot * scale,
                    head=p.head * scale) for p in located]


def place(located: Iterable[Located], world_from_camera: np.ndarray) -> list[dict[str, Any]]:
    """Track rows: ``frame``, ``id``, ``x``, ``y`` (ground, m), ``z`` (centre above ground), ``height``, ``depth``."""
    T = np.asarray(world_from_camera, dtype=np.float64)
    R, t = T[:3, :3], T[:3, 3]
    rows = []
    for p in located:
        c, f, h = (R @ v + t for v in (p.centre, p.foot, p.head))
        height = float(h[2] - f[2]) if np.all(np.isfinite(f)) else float(h[2])
        rows.append({"frame": p.frame, "id": p.id, "x": float(c[0]), "y": float(c[1]), "z": float(c[2]),
                     "height": height, "depth": float(p.depth_m)})
    return rows


def headings(rows: Sequence[dict[str, Any]], fps: float, min_speed: float = 0.3,
             window: int = 2) -> dict[tuple[int, int], float | None]:
    """Heading (radians CCW from world +x) of each ``(frame, id)`` of a track, from its velocity over
    ``+-window`` frames; the last heading is kept while slower than ``min_speed`` m/s (None before any)."""
    out: dict[tuple[int, int], float | None] = {}
    tracks: dict[int, list[dict[str, Any]]] = {}
    for r in rows:
        if r["id"] >= 0:
            tracks.setdefault(r["id"], []).append(r)
    for tid, rs in tracks.items():
        rs = sorted(rs, key=lambda r: r["frame"])
        last = None
        for k, r in enumerate(rs):
            a, b = rs[max(k - window, 0)], rs[min(k + window, len(rs) - 1)]
            dt = (b["frame"] - a["frame"]) / fps
            if dt > 0:
                vx, vy = (b["x"] - a["x"]) / dt, (b["y"] - a["y"]) / dt
                if math.hypot(vx, vy) >= min_speed:
                    last = math.atan2(vy, vx)
            out[(r["frame"], tid)] = last
    return out
