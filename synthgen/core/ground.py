"""The ground plane seen from a camera: a robust plane fit and the world frame it defines (numpy only).

Points are in OpenCV camera axes (x right, y down, z forward), metres.  A plane is
``n . X + d = 0`` with the unit normal ``n`` pointing up (towards the camera side), so the
camera centre (the origin) lies ``d > 0`` above it.

:func:`fit_ground_plane` is RANSAC followed by a least-squares refit:

1. ``iterations`` times, three points are drawn (seeded generator) and the plane through them is
   scored by its inliers: points with ``|n . X + d| < threshold_m + threshold_rel * |X|`` (the
   tolerance grows with distance, as depth errors do).  Candidates whose normal does not point
   up in the image (``n_y >= 0``: the camera would be upside down) are skipped.
2. The plane with the most inliers is refitted to them by total least squares (the smallest
   singular vector of the centred inliers), and the inliers are recomputed once.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class GroundFit:
    """A fitted ground plane.

    Attributes
    ----------
    normal : (3,) float64
        Unit normal in camera axes, pointing up.
    offset : float
        ``d`` of ``n . X + d = 0``: the camera's height above the plane, metres.
    inliers : (N,) bool
        The points within the tolerance of the final plane.
    """

    normal: np.ndarray
    offset: float
    inliers: np.ndarray

    @property
    def camera_height(self) -> float:
        """Metres from the camera centre down to the plane."""
        return float(self.offset)

    @property
    def pitch_deg(self) -> float:
        """Downward tilt of the optical axis below the horizon, degrees."""
        return float(math.degrees(math.asin(float(np.clip(-self.normal[2], -1.0, 1.0)))))

    @property
    def roll_deg(self) -> float:
        """Tilt of the horizon in the image, degrees: ``atan2(n_x, -n_y)``."""
        return float(math.degrees(math.atan2(self.normal[0], -self.normal[1])))


def plane_through(points: np.ndarray) -> tuple[np.ndarray, float] | None:
    """``(n, d)`` of the least-squares plane through (K >= 3, 3) points, oriented so that ``d >= 0``;
    None when they are (nearly) collinear."""
    c = points.mean(axis=0)
    _, s, vt = np.linalg.svd(points - c)
    if s.size < 2 or s[1] < 1e-9 * max(s[0], 1e-12):
        return None
    n = vt[-1]
    d = -float(n @ c)
    if d < 0:
        n, d = -n, -d
    return n / np.linalg.norm(n), d


def _inliers(points: np.ndarray, n: np.ndarray, d: float, threshold_m: float, threshold_rel: float) -> np.ndarray:
    tol = threshold_m + threshold_rel * np.linalg.norm(points, axis=1)
    return np.abs(points @ n + d) < tol


def fit_ground_plane(points: np.ndarray, *, iterations: int = 500, threshold_m: float = 0.1,
                     threshold_rel: float = 0.02, seed: int = 0) -> GroundFit:
    """RANSAC ground plane through foot points (see the module docstring).

    Parameters
    ----------
    points : (N, 3) float
        Foot points in camera axes, metres; N >= 3, not all collinear.

    Raises
    ------
    ValueError
        Fewer than 3 finite points, or no non-degenerate upward plane among the samples.
    """
    P = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    finite = np.all(np.isfinite(P), axis=1)
    Q = P[finite]
    if len(Q) < 3:
        raise ValueError(f"{len(Q)} foot points: at least 3 are needed to fit the ground plane")
    rng = np.random.default_rng(seed)
    best, best_count = None, -1
    for _ in range(iterations):
        plane = plane_through(Q[rng.choice(len(Q), 3, replace=False)])
        if plane is None or plane[0][1] >= 0:
            continue
        count = int(_inliers(Q, *plane, threshold_m, threshold_rel).sum())
        if count > best_count:
            best, best_count = plane, count
    if best is None:
        raise ValueError("no ground plane below the camera fits the foot points (all collinear or above it)")
    inl = _inliers(Q, *best, threshold_m, threshold_rel)
    refit = plane_through(Q[inl]) if inl.sum() >= 3 else None
    if refit is not None and refit[0][1] < 0:
        best = refit
        inl = _inliers(Q, *best, threshold_m, threshold_rel)
    mask = np.zeros(len(P), dtype=bool)
    mask[np.flatnonzero(finite)[inl]] = True
    return GroundFit(best[0], float(best[1]), mask)


def world_from_camera_on_ground(normal: np.ndarray, offset: float) -> np.ndarray:
    """(4, 4) camera-to-world pose of the world the ground plane defines.

    World z is the plane's up normal, the origin the ground point under the camera (so the camera
    sits at ``(0, 0, offset)``), world y the optical axis projected onto the ground and x = y cross z
    (to the right).
    """
    n = np.asarray(normal, dtype=np.float64)
    n = n / np.linalg.norm(n)
    forward = np.array([0.0, 0.0, 1.0])
    ey = forward - (forward @ n) * n
    if np.linalg.norm(ey) < 1e-9:  # looking straight down: the image's up direction is world y
        ey = np.array([0.0, -1.0, 0.0]) - (np.array([0.0, -1.0, 0.0]) @ n) * n
    ey /= np.linalg.norm(ey)
    ex = np.cross(ey, n)
    R = np.stack([ex, ey, n])
    origin = -offset * n
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, -R @ origin
    return T


def height_and_pitch(world_from_camera: np.ndarray) -> tuple[float, float]:
    """``(camera height above z = 0 in metres, downward pitch in degrees)`` of a pose (world z up)."""
    T = np.asarray(world_from_camera, dtype=np.float64)
    forward = T[:3, :3] @ np.array([0.0, 0.0, 1.0])
    return float(T[2, 3]), float(math.degrees(math.asin(float(np.clip(-forward[2], -1.0, 1.0)))))
