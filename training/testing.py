"""Test support: tiny fake synthgen datasets for tests and benchmarks (written with ``synthgen.testing``).

Like :mod:`synthgen.testing`, this module is for tests, benchmarks and demos
only: no other module of ``training`` imports it (``tests/unit/test_architecture.py``
checks that).

Each frame shows a ground plane under a sky band with a few box "people"; its
depth is a smooth, learnable function of the image (colour encodes distance),
the sky is +inf, and the ground beyond ``roi_max_depth`` is finite but out of ROI.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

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


# ----------------------------------------------------------------------------- analytic crowd frames

def _look_down_camera(height_m: float, pitch_deg: float) -> tuple[np.ndarray, np.ndarray]:
    """``(world_to_camera 4x4, centre)`` of a camera at (0, 0, height) looking along +y, pitched down."""
    th = np.deg2rad(pitch_deg)
    c, s = np.cos(th), np.sin(th)
    R = np.array([[1.0, 0.0, 0.0], [0.0, -s, -c], [0.0, c, -s]])  # rows: right, down, forward (OpenCV)
    C = np.array([0.0, 0.0, height_m])
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, -R @ C
    return T, C


def crowd_frame(height: int, width: int, rng: np.random.Generator, n_people: int = 8,
                dist: tuple[float, ...] | None = None, cam_height: float = 4.0, pitch_deg: float = 12.0,
                distance_range: tuple[float, float] = (4.0, 70.0)) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                                             dict[str, Any]]:
    """A ray-cast crowd frame with exact geometry: ground plane z = 0 and flat "people".

    Each person is an upright rectangle (0.5 m wide, 1.6-1.9 m tall) standing on
    its ``position`` and facing the camera, so the median of its surface points
    projected to the ground is exactly the position.  Pixels are ray-cast through
    their centres (through the lens ``dist`` when given, as ``--camera cctv``), so
    depth is exact planar camera z.

    Returns
    -------
    rgb (H, W, 3) uint8, depth (H, W) float32 (+inf sky), instance (H, W) uint16,
    meta (``K``, ``world_to_camera``, optional ``dist``, ``people`` with
    ``id``, ``position``, ``height``, ``visible_fraction``).
    """
    import cv2

    f = 0.8 * width
    K = np.array([[f, 0.0, (width - 1) / 2], [0.0, f, (height - 1) / 2], [0.0, 0.0, 1.0]])
    T, C = _look_down_camera(cam_height, pitch_deg)
    R = T[:3, :3]
    v, u = np.mgrid[0:height, 0:width]
    uv = np.stack([u.ravel(), v.ravel()], axis=1).astype(np.float64)
    if dist is not None:
        uv = cv2.undistortPoints(uv[:, None], K, np.asarray(dist, np.float64), P=K)[:, 0]
    rays = R.T @ np.linalg.solve(K, np.vstack([uv.T, np.ones(len(uv))]))  # world, camera z = 1
    depth = np.full(len(uv), np.inf)
    with np.errstate(divide="ignore", invalid="ignore"):
        sg = -C[2] / rays[2]
    depth[(rays[2] < 0)] = sg[rays[2] < 0]
    instance = np.zeros(len(uv), np.uint16)
    people: list[dict[str, Any]] = []
    hits: list[np.ndarray] = []
    for pid in range(1, n_people + 1):
        r = rng.uniform(*distance_range)
        ang = np.deg2rad(rng.uniform(-25, 25))
        pos = np.array([r * np.sin(ang), r * np.cos(ang), 0.0])
        h = rng.uniform(1.6, 1.9)
        n = np.array([C[0] - pos[0], C[1] - pos[1], 0.0])
        n /= np.linalg.norm(n)
        tangent = np.array([-n[1], n[0], 0.0])
        with np.errstate(divide="ignore", invalid="ignore"):
            s = ((pos - C) @ n) / (n @ rays)
        X = C[:, None] + rays * s[None]
        lateral = tangent @ (X - pos[:, None])
        hit = (s > 0) & (np.abs(lateral) <= 0.25) & (X[2] >= 0) & (X[2] <= h)
        people.append({"id": pid, "position": pos.tolist(), "height": float(h)})
        hits.append(np.where(hit, s, np.inf))
    for pid, s in enumerate(hits, start=1):
        closer = s < depth
        depth[closer], instance[closer] = s[closer], pid
    for p, s in zip(people, hits):
        unocc = int(np.isfinite(s).sum())
        vis = int((instance == p["id"]).sum())
        p["visible_pixels"] = vis
        p["visible_fraction"] = round(vis / unocc, 4) if unocc else 0.0
    depth = depth.reshape(height, width).astype(np.float32)
    instance = instance.reshape(height, width)
    finite = np.isfinite(depth)
    t = np.exp(-np.where(finite, depth, 80.0) / 15.0)
    rgb = np.empty((height, width, 3), np.float32)
    rgb[..., 0] = 30 + 200 * t
    rgb[..., 1] = 90 + 60 * t
    rgb[..., 2] = np.where(instance > 0, 210.0, 70.0)
    rgb[~finite] = (120, 170, 235)
    meta: dict[str, Any] = {"K": K.tolist(), "world_to_camera": T.tolist(), "people": people}
    if dist is not None:
        meta["dist"] = [float(x) for x in dist]
    return np.clip(rgb, 0, 255).astype(np.uint8), depth, instance, meta


def write_crowd_dataset(root: str | os.PathLike, n_frames: int = 2, height: int = 120, width: int = 160,
                        roi_max_depth: float = 80.0, seed: int = 0, n_people: int = 8,
                        dist: tuple[float, ...] | None = None) -> Path:
    """A synthgen-layout dataset of :func:`crowd_frame` frames (one sequence), for people-level tests."""
    from synthgen.core.labels import CLASS_IDS
    from synthgen.dataset import format as fmt
    from synthgen.testing import write_header

    root = Path(root)
    write_header(root, width, height, roi_max_depth=roi_max_depth, fake=True, seed=seed)
    rng = np.random.default_rng(seed)
    for k in range(n_frames):
        rgb, depth, instance, geo = crowd_frame(height, width, rng, n_people=n_people, dist=dist)
        semantic = np.where(np.isfinite(depth), CLASS_IDS["ground"], CLASS_IDS["sky"]).astype(np.uint8)
        semantic[instance > 0] = CLASS_IDS["person"]
        people = []
        for p in geo["people"]:
            ys, xs = np.nonzero(instance == p["id"])
            bbox = [int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1] if xs.size else None
            people.append(p | {"heading": 0.0, "velocity": [0.0, 0.0, 0.0], "group": "sparse", "pose": "stand",
                               "bbox": bbox})
        meta = {"sequence": 0, "frame": k, "timestamp_s": k / 10.0, "width": width, "height": height,
                "K": geo["K"], **({"dist": geo["dist"]} if "dist" in geo else {}),
                "world_to_camera": geo["world_to_camera"], "time_of_day": 12.0, "period": "day",
                "sun": {"elevation": 30.0, "azimuth": 180.0}, "seed": seed, "scene": "fake", "people": people}
        fmt.write_frame_files(root, 0, k, rgb=rgb, depth=depth, instance=instance, semantic=semantic, meta=meta,
                              roi_max_depth=roi_max_depth)
    return root
