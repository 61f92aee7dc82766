"""Optical flow between any two frames of a sequence, from the stored truth.

``flow_between(dataset, sequence, i, j)`` re-poses the sequence's people at frames ``i`` and
``j`` from its ``scene.json`` (the same geometry the render used), finds the mesh point each
person pixel of frame ``i`` shows (the triangle its ray hits at the stored depth, and the
barycentric coordinates of the hit), moves that same point to frame ``j`` and projects it with
frame ``j``'s camera; the static world is back-projected from the stored depth and does not move.
Validity is decided against frame ``j``'s stored depth and instance, exactly as for the stored
``flow_fw`` / ``flow_bw`` (:mod:`synthgen.render.flow`), so ``flow_between(i, i + 1)`` is
``flow_fw`` of frame ``i`` up to float rounding, for datasets rendered with or without ``--passes``.
"""

from __future__ import annotations

import os

import numpy as np

from synthgen.core.camera import to_camera
from synthgen.dataset import Dataset, open_dataset
from synthgen.errors import UsageError
from synthgen.render.flow import FlowCamera, flow_to

#: Triangles tested against all of a person's pixels at once (memory: pixels x this x 3 floats).
_CHUNK = 256


def flow_between(dataset: str | os.PathLike | Dataset, sequence: int, i: int,
                 j: int) -> tuple[np.ndarray, np.ndarray]:
    """Flow from frame ``i`` to frame ``j`` of ``sequence`` (any two frames, either order).

    Returns
    -------
    flow : (H, W, 2) float32
        Pixels ``(u, v)``: where each pixel's surface point of frame ``i`` is in frame ``j``.
    valid : (H, W) bool
        The point is seen in frame ``j`` (inside the image, not occluded).

    Raises
    ------
    UsageError
        A frame the manifest does not list.
    """
    from synthgen.scene.model import Scene, people_geometry

    ds = dataset if isinstance(dataset, Dataset) else open_dataset(dataset)
    listed = {f.index: f for f in ds.frames(sequence)}
    for f in (i, j):
        if f not in listed:
            raise UsageError(f"frame {f} of sequence {sequence} is not in the manifest of {ds.root}")
    a, b = listed[i], listed[j]
    scene = Scene.from_dict(ds.scene(sequence))
    depth, instance = a.depth, a.instance
    h, w = depth.shape
    camera = FlowCamera.of(a.K, w, h, _lens(scene, a.meta))
    displacement = np.zeros((h, w, 3))
    ids = [int(k) for k in np.unique(instance) if k > 0]
    if ids:
        posed_i = {p.id: p for p in people_geometry(scene, i)}
        posed_j = {p.id: p for p in people_geometry(scene, j)} if j != i else posed_i
        T = a.world_to_camera
        for pid in ids:
            rows, cols = np.nonzero(instance == pid)
            rays = camera.rays[rows, cols]
            tri, bary = _hits(to_camera(posed_i[pid].vertices, T), posed_i[pid].faces, rays, depth[rows, cols])
            faces = np.asarray(posed_i[pid].faces)[tri]
            start = np.einsum("nk,nkc->nc", bary, np.asarray(posed_i[pid].vertices)[faces])
            end = np.einsum("nk,nkc->nc", bary, np.asarray(posed_j[pid].vertices)[faces])
            displacement[rows, cols] = end - start
    flow, valid = flow_to(camera, depth, instance, displacement, a.world_to_camera, b.world_to_camera,
                          b.depth, b.instance)
    return flow, valid > 0


def _lens(scene, meta: dict):
    """The frame's lens (``--camera cctv``), rebuilt from its metadata; None for a pinhole."""
    if "dist" not in meta:
        return None
    from synthgen.render.cameras.lens import LensWarp

    return LensWarp(scene.camera, meta["dist"], tuple(meta["camera_effects"]["lens"]["render_size"]))


def _hits(cam_vertices: np.ndarray, faces: np.ndarray, rays: np.ndarray,
          depth: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For each ray (N, 3) from the camera centre, the triangle it hits nearest to the stored
    planar ``depth`` (N,) and the hit's barycentric weights (N, 3) (Moeller-Trumbore, float64)."""
    faces = np.asarray(faces, dtype=np.int64)
    tris = np.asarray(cam_vertices, dtype=np.float64)[faces]            # (F, 3, 3)
    best = np.full(len(rays), np.inf)
    tri = np.zeros(len(rays), dtype=np.int64)
    bary = np.zeros((len(rays), 3))
    for start in range(0, len(faces), _CHUNK):
        t = tris[start:start + _CHUNK]
        e1, e2 = t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]                   # (C, 3)
        p = np.cross(rays[:, None, :], e2[None])                        # (N, C, 3)
        det = np.einsum("ncx,cx->nc", p, e1)
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = 1.0 / det
            s = -t[None, :, 0]                                           # origin - v0 (origin = 0)
            u = np.einsum("ncx,ncx->nc", p, np.broadcast_to(s, p.shape)) * inv
            q = np.cross(np.broadcast_to(s, p.shape), e1[None])
            v = np.einsum("ncx,nx->nc", q, rays) * inv
            dist = np.einsum("ncx,cx->nc", q, e2) * inv                  # along the ray: planar z (rays have z = 1)
            ok = (np.abs(det) > 1e-15) & (u >= -1e-9) & (v >= -1e-9) & (u + v <= 1 + 1e-9) & (dist > 0)
            err = np.where(ok, np.abs(dist - depth[:, None]), np.inf)
        k = np.argmin(err, axis=1)
        e = err[np.arange(len(rays)), k]
        better = e < best
        best[better], tri[better] = e[better], start + k[better]
        uu, vv = u[better, k[better]], v[better, k[better]]
        bary[better] = np.stack([1 - uu - vv, uu, vv], axis=1)
    return tri, bary
