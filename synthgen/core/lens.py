"""Brown–Conrady lens distortion, in OpenCV's convention (numpy only).

A camera-space point ``X = (x, y, z)`` (OpenCV axes: x right, y down, z forward)
has normalised pinhole coordinates ``(x / z, y / z)``; the lens moves them to

.. math::

    r^2 = x_u^2 + y_u^2, \\quad
    \\rho = 1 + k_1 r^2 + k_2 r^4 + k_3 r^6

    x_d = x_u \\rho + 2 p_1 x_u y_u + p_2 (r^2 + 2 x_u^2)

    y_d = y_u \\rho + p_1 (r^2 + 2 y_u^2) + 2 p_2 x_u y_u

and the pixel is ``K @ (x_d, y_d, 1)``.  ``dist = [k1, k2, p1, p2, k3]`` is the
vector ``cv2.projectPoints(X, 0, 0, K, dist)`` takes, and
``cv2.undistortPoints(pixel, K, dist, P=K)`` inverts it (this module's
:func:`undistort_pixels` does the same in numpy, to a tighter tolerance).

Barrel distortion is ``k1 < 0``: the image corners see rays further out than a
pinhole camera of the same focal length would.  :func:`k1_for_barrel` sets
``k1`` from how far the corner is pulled in, so that the strength means the
same thing at every field of view.
"""

from __future__ import annotations

import numpy as np

#: Zero distortion, ``[k1, k2, p1, p2, k3]``.
NO_DISTORTION = (0.0, 0.0, 0.0, 0.0, 0.0)


def as_dist(dist) -> np.ndarray:
    """``dist`` as a (5,) float64 array ``[k1, k2, p1, p2, k3]`` (None = no distortion)."""
    d = np.zeros(5) if dist is None else np.asarray(dist, dtype=np.float64).reshape(-1)
    if d.shape != (5,):
        raise ValueError(f"dist must have 5 coefficients [k1, k2, p1, p2, k3], got {d.shape[0]}")
    return d


def is_identity(dist) -> bool:
    """True when every coefficient of ``dist`` is zero."""
    return not np.any(as_dist(dist))


def distort_normalized(xy: np.ndarray, dist) -> np.ndarray:
    """Pinhole -> distorted normalised coordinates.

    Parameters
    ----------
    xy : (..., 2) float
        Undistorted normalised coordinates ``(x / z, y / z)``.
    dist : (5,) float
        ``[k1, k2, p1, p2, k3]``.

    Returns
    -------
    (..., 2) float64
        Distorted normalised coordinates.
    """
    k1, k2, p1, p2, k3 = as_dist(dist)
    xy = np.asarray(xy, dtype=np.float64)
    x, y = xy[..., 0], xy[..., 1]
    r2 = x * x + y * y
    radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3))
    xd = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x)
    yd = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y
    return np.stack([xd, yd], axis=-1)


def undistort_normalized(xy: np.ndarray, dist, iterations: int = 50, tol: float = 1e-12) -> np.ndarray:
    """Distorted -> pinhole normalised coordinates (inverse of :func:`distort_normalized`).

    OpenCV's fixed-point iteration (``x = (x_d - tangential(x)) / radial(x)``),
    run until the largest update is below ``tol`` or for ``iterations`` steps.
    It converges wherever the distortion is monotonic out to the point
    (see :func:`monotonic_radius`).

    Parameters
    ----------
    xy : (..., 2) float
        Distorted normalised coordinates.

    Returns
    -------
    (..., 2) float64
    """
    k1, k2, p1, p2, k3 = as_dist(dist)
    xy = np.asarray(xy, dtype=np.float64)
    xd, yd = xy[..., 0], xy[..., 1]
    x, y = xd.copy(), yd.copy()
    if not (k1 or k2 or p1 or p2 or k3):
        return np.stack([x, y], axis=-1)
    for _ in range(iterations):
        r2 = x * x + y * y
        radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3))
        dx = 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x)
        dy = p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y
        nx, ny = (xd - dx) / radial, (yd - dy) / radial
        step = max(float(np.max(np.abs(nx - x), initial=0.0)), float(np.max(np.abs(ny - y), initial=0.0)))
        x, y = nx, ny
        if step < tol:
            break
    return np.stack([x, y], axis=-1)


def distort_pixels(uv: np.ndarray, K: np.ndarray, dist) -> np.ndarray:
    """Pinhole pixels (N, 2) of camera ``K`` -> the pixels the distorting lens puts them at."""
    K = np.asarray(K, dtype=np.float64)
    uv = np.asarray(uv, dtype=np.float64).reshape(-1, 2)
    xy = (uv - K[:2, 2]) / np.diag(K)[:2]
    return distort_normalized(xy, dist) * np.diag(K)[:2] + K[:2, 2]


def undistort_pixels(uv: np.ndarray, K: np.ndarray, dist) -> np.ndarray:
    """Distorted pixels (N, 2) -> the pinhole pixels (same ``K``) whose rays they see.

    The numpy equivalent of ``cv2.undistortPoints(uv, K, dist, P=K)``.
    """
    K = np.asarray(K, dtype=np.float64)
    uv = np.asarray(uv, dtype=np.float64).reshape(-1, 2)
    xy = (uv - K[:2, 2]) / np.diag(K)[:2]
    return undistort_normalized(xy, dist) * np.diag(K)[:2] + K[:2, 2]


def project_distorted(cam: np.ndarray, K: np.ndarray, dist) -> np.ndarray:
    """Camera-space points (N, 3) -> distorted pixels (N, 2); what ``cv2.projectPoints(cam, 0, 0, K, dist)``
    returns.  Points with ``z <= 0`` give non-finite or meaningless pixels: check ``z`` first."""
    cam = np.asarray(cam, dtype=np.float64).reshape(-1, 3)
    K = np.asarray(K, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        xy = cam[:, :2] / cam[:, 2:3]
    return distort_normalized(xy, dist) * np.diag(K)[:2] + K[:2, 2]


def monotonic_radius(dist, limit: float = 10.0) -> float:
    """Largest undistorted radius (normalised) out to which the radial distortion is monotonic.

    Beyond it the polynomial folds back (a point further out lands closer to
    the centre), so a projection there is meaningless.  ``limit`` when it never
    folds within ``limit``.
    """
    k1, k2, _, _, k3 = as_dist(dist)
    r = np.linspace(0.0, limit, 20001)
    r2 = r * r
    slope = 1.0 + 3.0 * k1 * r2 + 5.0 * k2 * r2 * r2 + 7.0 * k3 * r2 * r2 * r2   # d(r * radial)/dr
    bad = np.flatnonzero(slope <= 0.0)
    return float(r[bad[0] - 1]) if bad.size else float(limit)


def k1_for_barrel(barrel: float, corner_radius: float) -> float:
    """The ``k1`` (with ``k2 = k3 = 0``) that pulls the image corner in by the fraction ``barrel``.

    The output pixel at normalised radius ``corner_radius`` (the image corner)
    then sees the pinhole ray at radius ``corner_radius / (1 - barrel)``.
    ``barrel > 0`` is barrel distortion, ``< 0`` pincushion; the mapping stays
    monotonic over the image for ``barrel < 1/3``.
    """
    if corner_radius <= 0:
        raise ValueError("corner_radius must be positive")
    r_u = corner_radius / (1.0 - barrel)
    return float(-barrel / (r_u * r_u))
