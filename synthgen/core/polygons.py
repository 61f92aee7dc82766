"""Planar polygon math on ``(K, 2)`` arrays of ground-plane points, in metres.

Shared by the preset loader, the crowd placement, the camera sampler and the
prop builders, which all describe areas on the ground as simple polygons.
"""

from __future__ import annotations

import numpy as np


def polygon_area(poly: np.ndarray, signed: bool = False) -> float:
    """Shoelace area of a simple ``(K, 2)`` polygon in square metres.

    With ``signed``, the area is positive for a counter-clockwise polygon.
    """
    p = np.asarray(poly, dtype=float)
    x, y = p[:, 0], p[:, 1]
    a = 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))
    return a if signed else abs(a)


def points_in_polygon(points: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """``(N,)`` bool: which of the ``(N, 2)`` points (or one ``(2,)`` point) lie inside ``poly``.

    Even-odd rule; ``poly`` is a simple ``(K, 2)`` polygon.
    """
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    p = np.asarray(poly, dtype=float)
    x, y = pts[:, 0:1], pts[:, 1:2]
    x0, y0 = p[:, 0], p[:, 1]
    x1, y1 = np.roll(x0, -1), np.roll(y0, -1)
    with np.errstate(divide="ignore", invalid="ignore"):
        crosses = ((y0 > y) != (y1 > y)) & (x < x0 + (y - y0) * (x1 - x0) / (y1 - y0))
    return (np.count_nonzero(crosses, axis=1) % 2) == 1


def _segments_cross(a0, a1, b0, b1) -> bool:
    def orient(p, q, r):
        return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])

    d1, d2 = orient(b0, b1, a0), orient(b0, b1, a1)
    d3, d4 = orient(a0, a1, b0), orient(a0, a1, b1)
    return (d1 * d2 < 0) and (d3 * d4 < 0)


def polygons_intersect(a: np.ndarray, b: np.ndarray) -> bool:
    """True when simple polygons ``a`` and ``b`` overlap with positive area.

    Edges crossing properly, or a vertex of one strictly inside the other.
    Polygons that merely touch along an edge do not count.
    """
    a, b = np.asarray(a, float), np.asarray(b, float)
    amin, amax, bmin, bmax = a.min(0), a.max(0), b.min(0), b.max(0)
    if np.any(amax <= bmin) or np.any(bmax <= amin):
        return False
    for i in range(len(a)):
        for j in range(len(b)):
            if _segments_cross(a[i], a[(i + 1) % len(a)], b[j], b[(j + 1) % len(b)]):
                return True
    # containment (vertices and centroids, nudged inward against ties on edges)
    for p, q in ((a, b), (b, a)):
        c = p.mean(0)
        probe = np.vstack([c, p + (c - p) * 1e-6])
        if np.any(points_in_polygon(probe, q)):
            return True
    return False


def sample_in_polygon(poly: np.ndarray, n: int, rng: np.random.Generator) -> np.ndarray:
    """``(n, 2)`` points uniform inside ``poly`` (rejection sampling in its bounding box)."""
    poly = np.asarray(poly, dtype=float)
    lo, hi = poly.min(axis=0), poly.max(axis=0)
    out: list[np.ndarray] = []
    count = 0
    while count < n:
        cand = rng.uniform(lo, hi, size=(max(16, 2 * (n - count)), 2))
        cand = cand[points_in_polygon(cand, poly)]
        out.append(cand)
        count += len(cand)
    return np.concatenate(out)[:n]
