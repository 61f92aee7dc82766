"""Vectorised triangle coverage at pixel centres: each person's silhouette with no occluder.

Used to measure ``visible_fraction`` (visible pixels / unoccluded silhouette
pixels) and truncation.  The test is the same one the renderers apply: a pixel
belongs to a triangle when its centre (integer OpenCV coordinates) lies inside
the projected triangle.
"""

from __future__ import annotations

import numpy as np

from .camera import to_camera

_NEAR = 0.05   # metres; triangles closer than this are dropped (none are, for CCTV cameras)


def silhouette_counts(people, K: np.ndarray, world_to_camera: np.ndarray, width: int,
                      height: int) -> dict[int, tuple[int, int]]:
    """Pixels each person would cover with no occluder.

    Parameters
    ----------
    people : list of synthgen.scene.PersonGeometry
        World-space posed meshes.
    K, world_to_camera : ndarray
        (3, 3) intrinsics and (4, 4) extrinsics.
    width, height : int
        Image size.

    Returns
    -------
    dict
        ``id -> (pixels_in_image, pixels_outside_image)`` of the person's
        unoccluded projection.
    """
    out: dict[int, tuple[int, int]] = {}
    for person in people:
        cam = to_camera(person.vertices, world_to_camera)
        tri_z = cam[person.faces, 2]                               # (F, 3)
        keep = (tri_z > _NEAR).all(axis=1)
        if not keep.any():
            out[person.id] = (0, 0)
            continue
        uvw = cam @ np.asarray(K, dtype=np.float64).T
        uv = uvw[:, :2] / uvw[:, 2:3]
        tris = uv[person.faces[keep]]                              # (F, 3, 2)
        inside, outside = _coverage_counts(tris, width, height)
        out[person.id] = (inside, outside)
    return out


def _coverage_counts(tris: np.ndarray, width: int, height: int) -> tuple[int, int]:
    """Count distinct pixel centres covered by the union of 2D triangles, inside and outside the image."""
    lo = np.ceil(tris.min(axis=1)).astype(np.int64)               # (F, 2) first pixel centre >= min
    hi = np.floor(tris.max(axis=1)).astype(np.int64)              # last pixel centre <= max
    span = hi - lo + 1
    valid = (span > 0).all(axis=1)
    tris, lo, span = tris[valid], lo[valid], span[valid]
    if len(tris) == 0:
        return 0, 0
    counts = span[:, 0] * span[:, 1]
    total = int(counts.sum())
    if total > 50_000_000:   # absurdly large projection (person at the lens): skip exactness
        return 0, 0
    tri_index = np.repeat(np.arange(len(tris)), counts)
    offset = np.arange(total) - np.repeat(np.cumsum(counts) - counts, counts)
    px = lo[tri_index, 0] + offset % span[tri_index, 0]
    py = lo[tri_index, 1] + offset // span[tri_index, 0]
    a, b, c = tris[tri_index, 0], tris[tri_index, 1], tris[tri_index, 2]
    p = np.stack([px, py], axis=1).astype(np.float64)
    e0 = _edge(a, b, p)
    e1 = _edge(b, c, p)
    e2 = _edge(c, a, p)
    covered = ((e0 >= 0) & (e1 >= 0) & (e2 >= 0)) | ((e0 <= 0) & (e1 <= 0) & (e2 <= 0))
    px, py = px[covered], py[covered]
    in_image = (px >= 0) & (px < width) & (py >= 0) & (py < height)
    x_min = min(int(px.min()), 0) if len(px) else 0
    y_min = min(int(py.min()), 0) if len(py) else 0
    stride = (int(px.max()) if len(px) else 0) - x_min + 1
    keys = (py - y_min) * stride + (px - x_min)
    inside = len(np.unique(keys[in_image]))
    outside = len(np.unique(keys[~in_image]))
    return inside, outside


def _edge(a: np.ndarray, b: np.ndarray, p: np.ndarray) -> np.ndarray:
    return (b[:, 0] - a[:, 0]) * (p[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (p[:, 0] - a[:, 0])
