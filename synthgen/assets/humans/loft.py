"""Lofted surfaces: stacks of (super-)elliptical rings joined into closed or open tubes.

Every body part, garment and accessory is a loft.  The topology of a loft depends
only on its ring and sector counts, its caps and its colour cells, never on the ring
positions, which is what keeps a person's topology independent of the pose and build.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

import numpy as np

#: ``(verts (V, 3) float64, faces (F, 3) int64, band (V,) int64, cell (V,) int64)``.
LoftMesh = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]


@lru_cache(maxsize=None)
def _topology(n_rings: int, n_sect: int, cap0: bool, cap1: bool, gr: int,
              gs: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Vertex/face layout of a loft; cached per shape.

    Quads ``(j, k)`` (ring step ``j``, sector ``k``) are grouped in colour
    cells ``(j // gr, k // gs)`` (``gr``/``gs`` of 0 = one cell).  Vertices
    are shared inside a cell and duplicated on cell borders.

    Returns
    -------
    gather : (V,) int64
        Index into the flattened ``(n_rings * n_sect + 2)`` point array
        (ring points, then pole0, pole1).
    faces : (F, 3) int64
    band, cell : (V,) int64
        Colour cell coordinates of every vertex.
    """
    keys: dict[tuple[int, int, int, int], int] = {}
    gather: list[int] = []
    band: list[int] = []
    cell: list[int] = []

    def vid(r: int, s: int, b: int, c: int) -> int:
        key = (r, s, b, c)
        idx = keys.get(key)
        if idx is None:
            idx = keys[key] = len(gather)
            if r == -1:
                gather.append(n_rings * n_sect)
            elif r == n_rings:
                gather.append(n_rings * n_sect + 1)
            else:
                gather.append(r * n_sect + s)
            band.append(b)
            cell.append(c)
        return idx

    def cellof(j: int, k: int) -> tuple[int, int]:
        return (j // gr if gr else 0, k // gs if gs else 0)

    faces: list[tuple[int, int, int]] = []
    for j in range(n_rings - 1):
        for k in range(n_sect):
            b, c = cellof(j, k)
            k1 = (k + 1) % n_sect
            a, bb, cc, d = vid(j, k, b, c), vid(j, k1, b, c), vid(j + 1, k1, b, c), vid(j + 1, k, b, c)
            faces.append((a, bb, cc))
            faces.append((a, cc, d))
    for k in range(n_sect):
        k1 = (k + 1) % n_sect
        if cap0:
            b, c = cellof(0, k)
            faces.append((vid(-1, 0, b, c), vid(0, k1, b, c), vid(0, k, b, c)))
        if cap1:
            b, c = cellof(n_rings - 2, k)
            faces.append((vid(n_rings, 0, b, c), vid(n_rings - 1, k, b, c), vid(n_rings - 1, k1, b, c)))
    return (np.asarray(gather, dtype=np.int64), np.asarray(faces, dtype=np.int64),
            np.asarray(band, dtype=np.int64), np.asarray(cell, dtype=np.int64))


@lru_cache(maxsize=None)
def unit_ring(n_sect: int, p: float) -> tuple[np.ndarray, np.ndarray]:
    """Super-ellipse unit ring (cos-like, sin-like) for ``n_sect`` sectors, exponent ``p``."""
    phi = 2.0 * np.pi * np.arange(n_sect) / n_sect
    c, s = np.cos(phi), np.sin(phi)
    e = 2.0 / p
    return np.sign(c) * np.abs(c) ** e, np.sign(s) * np.abs(s) ** e


def rings_mesh(ring_pts: np.ndarray, pole0: np.ndarray | None, pole1: np.ndarray | None, gr: int = 0,
               gs: int = 0) -> LoftMesh:
    """Mesh from ``(R, S, 3)`` ring points and optional ``(3,)`` pole points (``None``: open end).

    ``gr`` / ``gs`` group ring steps / sectors into colour cells (0: one cell).
    Faces are wound to point away from the loft axis.

    Returns
    -------
    verts : (V, 3) float64
    faces : (F, 3) int64
    band, cell : (V,) int64
        Colour cell (ring band, sector group) of every vertex.
    """
    n_rings, n_sect, _ = ring_pts.shape
    pts = np.empty((n_rings * n_sect + 2, 3))
    pts[: n_rings * n_sect] = ring_pts.reshape(-1, 3)
    pts[-2] = pole0 if pole0 is not None else ring_pts[0].mean(axis=0)
    pts[-1] = pole1 if pole1 is not None else ring_pts[-1].mean(axis=0)
    gather, faces, band, cell = _topology(n_rings, n_sect, pole0 is not None, pole1 is not None, gr, gs)
    verts = pts[gather]
    # orientation: outward if (tangent x axis-step) points away from the centre
    c0, c1 = ring_pts[0].mean(axis=0), ring_pts[1].mean(axis=0)
    radial = ring_pts[0, 0] - c0
    tangent = ring_pts[0, 1] - ring_pts[0, 0]
    if np.dot(np.cross(tangent, c1 - c0), radial) < 0:
        faces = faces[:, [0, 2, 1]]
    return verts, faces, band, cell


def loft(centres: Any, r1: Any, r2: Any, a1: Any = (1.0, 0.0, 0.0), a2: Any = (0.0, 1.0, 0.0), n_sect: int = 12,
         p: float = 2.0, cap0: Any = True, cap1: Any = True, gr: int = 0, gs: int = 0) -> LoftMesh:
    """Loft super-elliptical rings ``c + r1 * cos' * a1 + r2 * sin' * a2``.

    Parameters
    ----------
    centres : (R, 3) float
        Ring centres (metres).
    r1, r2 : (R,) float
        Semi-axes along ``a1`` / ``a2``.
    a1, a2 : (3,) or (R, 3) float
        Unit ring axes.
    n_sect : int
        Vertices per ring.
    p : float
        Super-ellipse exponent: 2 is an ellipse, larger is boxier.
    cap0, cap1 : bool or (3,) float
        Close the first / last ring with a pole: ``True`` puts the pole just
        beyond the ring centre, an array gives its position, ``False`` leaves
        the end open.
    gr, gs : int
        Colour cell size in ring steps / sectors (see :func:`rings_mesh`).

    Returns
    -------
    LoftMesh
        See :func:`rings_mesh`.
    """
    centres = np.asarray(centres, dtype=float)
    r1 = np.asarray(r1, dtype=float)
    r2 = np.asarray(r2, dtype=float)
    a1 = np.broadcast_to(np.asarray(a1, dtype=float), centres.shape)
    a2 = np.broadcast_to(np.asarray(a2, dtype=float), centres.shape)
    cu, su = unit_ring(n_sect, float(p))
    ring = (centres[:, None, :]
            + (r1[:, None] * cu[None, :])[..., None] * a1[:, None, :]
            + (r2[:, None] * su[None, :])[..., None] * a2[:, None, :])

    def pole(cap, i, j):
        if cap is True:
            d = centres[i] - centres[j]
            n = np.linalg.norm(d)
            return centres[i] + (d / n) * 0.35 * min(r1[i], r2[i]) if n > 0 else centres[i]
        if cap is False or cap is None:
            return None
        return np.asarray(cap, dtype=float)

    return rings_mesh(ring, pole(cap0, 0, 1), pole(cap1, -1, -2), gr, gs)


def zloft(z: Any, rx: Any, ry: Any, cx: Any = 0.0, cy: Any = 0.0, **kw: Any) -> LoftMesh:
    """Loft along the z axis with rings in the x-y plane (see :func:`loft`)."""
    z = np.asarray(z, dtype=float)
    centres = np.stack([np.broadcast_to(np.asarray(cx, float), z.shape),
                        np.broadcast_to(np.asarray(cy, float), z.shape), z], axis=1)
    return loft(centres, rx, ry, **kw)


def resample(z_keys: Any, values: Any, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Evenly resample keyframed profiles ``values`` (K, M) at ``n`` z levels: ``(zs (n,), (n, M))``.

    Even spacing keeps the ring bands, and so stripes, evenly wide.
    """
    z_keys = np.asarray(z_keys, dtype=float)
    values = np.asarray(values, dtype=float)
    zs = np.linspace(z_keys[0], z_keys[-1], n)
    order = np.argsort(z_keys)
    out = np.stack([np.interp(zs, z_keys[order], values[order, m]) for m in range(values.shape[1])], axis=1)
    return zs, out


def smoothstep(e0: float, e1: float, x: Any) -> np.ndarray:
    """Hermite ramp from 0 at ``e0`` to 1 at ``e1``."""
    t = np.clip((np.asarray(x, dtype=float) - e0) / (e1 - e0), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)
