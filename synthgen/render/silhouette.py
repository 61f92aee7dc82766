"""Each person's silhouette with no occluder, counted at pixel centres.

Used to measure ``visible_fraction`` (visible pixels / unoccluded silhouette
pixels) and truncation.  The coverage test is the one the renderers apply: a
pixel belongs to a triangle when its centre (integer OpenCV coordinates) lies
inside the projected triangle.  Small triangles (almost all of them) are
tested exactly and vectorised; the few large ones of a person standing close
to the camera are filled with OpenCV at 1/16 px precision, so memory and time
stay bounded.
"""

from __future__ import annotations

import numpy as np

from synthgen.core.camera import to_camera

_NEAR = 0.05          # metres; triangles closer than this are dropped (none are, for CCTV cameras)
_SMALL = 64           # triangles whose clipped bounding box has at most this many pixels go exact
_SUBPIXEL = 4         # cv2 fixed-point bits for the large ones


def silhouette_counts(people, K: np.ndarray, world_to_camera: np.ndarray, width: int,
                      height: int, weights: np.ndarray | None = None,
                      in_view=None, camera_points: list[np.ndarray] | None = None) -> dict[int, tuple[int, bool]]:
    """Pixels each person would cover in the image with no occluder, and truncation.

    Parameters
    ----------
    people : list of synthgen.scene.model.PersonGeometry
        World-space posed meshes.
    K, world_to_camera : ndarray
        (3, 3) intrinsics and (4, 4) extrinsics.
    width, height : int
        Image size.
    weights : (height, width) int, optional
        Count each covered pixel this many times (a lens: ``K`` and the size are
        then the wider pinhole render's, and ``weights`` how many output pixels
        each of its pixels feeds, see :class:`synthgen.render.cameras.lens.LensWarp`).
    in_view : callable, optional
        ``in_view(camera_points, near) -> (N,) bool``: which vertices the output
        image shows (a lens); default: in front and inside ``width x height``.
    camera_points : list of (V, 3) ndarray, optional
        Each person's vertices in camera space, ``to_camera(vertices, world_to_camera)``,
        when the caller has them already (default: computed here).

    Returns
    -------
    dict
        ``id -> (pixels, truncated)``: unoccluded pixels inside the image, and
        whether the person's projection extends past the image border (or behind
        the camera) while part of it is inside.
    """
    mask = np.zeros((height, width), dtype=np.uint8)
    out: dict[int, tuple[int, bool]] = {}
    K = np.asarray(K, dtype=np.float64)
    if camera_points is None:
        camera_points = [to_camera(person.vertices, world_to_camera) for person in people]
    # people with pixels whose truncation is the lens's in_view test, tested together after the loop
    # (per person it is mostly call overhead; the test is elementwise, so each vertex gets its own value)
    pending: list[tuple[int, int, np.ndarray]] = []
    for person, cam in zip(people, camera_points):
        in_front = cam[:, 2] > _NEAR
        if not in_front.any():
            out[person.id] = (0, False)
            continue
        with np.errstate(divide="ignore", invalid="ignore"):
            uv = (cam @ K.T)[:, :2] / cam[:, 2:3]
        all_front = bool(in_front.all())
        front_uv = uv if all_front else uv[in_front]
        lo, hi = front_uv.min(axis=0), front_uv.max(axis=0)
        if hi[0] < 0 or hi[1] < 0 or lo[0] > width - 1 or lo[1] > height - 1:
            # every triangle the rasteriser would keep lies off the image: no pixel centre covered
            out[person.id] = (0, False)
            continue
        if all_front:   # the usual case; skips a slow reduction over each face's corners
            tris = uv[person.faces]                               # (F, 3, 2)
        else:
            tris = uv[person.faces[in_front[person.faces].all(axis=1)]]
        pixels, box = _rasterize(tris, mask)
        if box is not None:
            x0, y0, x1, y1 = box
            if weights is not None:
                pixels = int(weights[y0:y1, x0:x1][mask[y0:y1, x0:x1] > 0].sum())
            mask[y0:y1, x0:x1] = 0
        if in_view is not None:
            out[person.id] = (pixels, False)
            if pixels > 0:
                pending.append((person.id, pixels, cam))
        else:
            outside = not all_front or bool(lo[0] < -0.5 or hi[0] > width - 0.5
                                            or lo[1] < -0.5 or hi[1] > height - 0.5)
            out[person.id] = (pixels, bool(outside and pixels > 0))
    if pending:
        shown = in_view(np.concatenate([cam for _, _, cam in pending]), _NEAR)
        sizes = np.array([len(cam) for _, _, cam in pending])
        all_shown = np.logical_and.reduceat(shown, np.cumsum(sizes) - sizes)   # every segment has a vertex
        for (pid, pixels, _), whole in zip(pending, all_shown.tolist()):
            out[pid] = (pixels, not whole)
    return out


def _rasterize(tris: np.ndarray, mask: np.ndarray) -> tuple[int, tuple[int, int, int, int] | None]:
    """Fill the union of 2D triangles into ``mask`` (which must be zero); return the pixel count
    and the touched box (x0, y0, x1, y1) so the caller can clear it."""
    height, width = mask.shape
    if len(tris) == 0:
        return 0, None
    # corner by corner: numpy reduces a length-3 middle axis six times slower (same values)
    lo = np.ceil(np.minimum(np.minimum(tris[:, 0], tris[:, 1]), tris[:, 2])).astype(np.int64)
    hi = np.floor(np.maximum(np.maximum(tris[:, 0], tris[:, 1]), tris[:, 2])).astype(np.int64)
    lo = np.maximum(lo, 0)
    hi[:, 0] = np.minimum(hi[:, 0], width - 1)
    hi[:, 1] = np.minimum(hi[:, 1], height - 1)
    span = hi - lo + 1
    valid = (span > 0).all(axis=1)
    if not valid.any():
        return 0, None
    tris, lo, hi, span = tris[valid], lo[valid], hi[valid], span[valid]
    box = (int(lo[:, 0].min()), int(lo[:, 1].min()), int(hi[:, 0].max()) + 1, int(hi[:, 1].max()) + 1)
    counts = span[:, 0] * span[:, 1]
    small = counts <= _SMALL
    if small.any():
        t, lo_s, span_s, c = tris[small], lo[small], span[small], counts[small]
        total = int(c.sum())
        index = np.repeat(np.arange(len(t)), c)
        offset = np.arange(total) - np.repeat(np.cumsum(c) - c, c)
        px = lo_s[index, 0] + offset % span_s[index, 0]
        py = lo_s[index, 1] + offset // span_s[index, 0]
        a, b, cc = t[index, 0], t[index, 1], t[index, 2]
        fx, fy = px.astype(np.float64), py.astype(np.float64)
        e0, e1, e2 = _edge(a, b, fx, fy), _edge(b, cc, fx, fy), _edge(cc, a, fx, fy)
        covered = ((e0 >= 0) & (e1 >= 0) & (e2 >= 0)) | ((e0 <= 0) & (e1 <= 0) & (e2 <= 0))
        mask[py[covered], px[covered]] = 1
    if (~small).any():
        import cv2

        scale = 1 << _SUBPIXEL
        for tri in tris[~small]:
            cv2.fillConvexPoly(mask, np.round(tri * scale).astype(np.int32), 1, lineType=cv2.LINE_8,
                               shift=_SUBPIXEL)
    x0, y0, x1, y1 = box
    return int(np.count_nonzero(mask[y0:y1, x0:x1])), box


def _edge(a: np.ndarray, b: np.ndarray, px: np.ndarray, py: np.ndarray) -> np.ndarray:
    """Twice the signed area of (a, b, p) for (N, 2) corners and (N,) pixel centres."""
    return (b[:, 0] - a[:, 0]) * (py - a[:, 1]) - (b[:, 1] - a[:, 1]) * (px - a[:, 0])
