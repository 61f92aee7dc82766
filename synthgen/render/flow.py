"""Optical flow from the ``motion`` pass: exact, one surface per pixel, through the lens.

For the surface point seen through each stored pixel at frame ``t`` (the one point depth,
instance and semantic describe), the backend's ``motion`` pass gives its world displacement to
frame ``t + 1`` (and ``t - 1``): the same mesh point, interpolated from its vertices'
displacements.  The point is back-projected from the stored depth along the pixel's ray, moved,
and projected with the other frame's camera (through the lens under ``--camera cctv``)::

    flow = project_other(X + displacement) - project_this(X)

so ``pixel + flow`` is where the point appears in the other frame (the Sintel / KITTI
convention: u right, v down, in pixels).  A static surface seen by a static camera has exactly 0
flow (the same numbers are projected twice); the sky is a point at infinity along the ray: 0 for
a static camera, the rotation's flow for a moving one.

A pixel's flow is **valid** when its point lands inside the other image (pixel edges included),
in front of the camera, and is what the other frame shows there: the nearest pixel of the other
frame's depth shows the same instance (0 for the static world) within
``DEPTH_TOLERANCE_REL * z + DEPTH_TOLERANCE_M`` of the point's depth (the sky: the other frame's
pixel is sky).  Anything else is occluded or out of view: ``valid`` 0 (flow values are still
written there).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Occlusion test: the other frame's depth at the landing pixel must be within this of the point's.
DEPTH_TOLERANCE_REL = 0.01
DEPTH_TOLERANCE_M = 0.03
#: Points nearer than this to the camera plane (the backends' near clip, metres) are not seen.
NEAR = 0.05


@dataclass
class FlowCamera:
    """What flow needs of a sequence's output camera.

    Attributes
    ----------
    rays : (H, W, 3) float64
        Camera-space ray (z = 1) of the surface point each stored pixel shows: the pixel's own
        ray for a pinhole, the ray of the canvas pixel it copies its labels from under a lens.
    K : (3, 3) float64
        Output intrinsics.
    lens : LensWarp or None
        The lens (projection through ``dist``); None = pinhole.
    """

    rays: np.ndarray
    K: np.ndarray
    lens: object = None

    @classmethod
    def of(cls, K: np.ndarray, width: int, height: int, lens=None) -> "FlowCamera":
        """The flow camera of a ``width`` x ``height`` output with intrinsics ``K`` (and ``lens``)."""
        if lens is None:
            rays = _rays(np.asarray(K, dtype=np.float64), width, height)
        else:
            cw, ch = lens.canvas
            rays = lens.warp_labels(_rays(lens.canvas_K, cw, ch))
        return cls(rays, np.asarray(K, dtype=np.float64), lens)

    @property
    def shape(self) -> tuple[int, int]:
        return self.rays.shape[:2]

    def project(self, cam: np.ndarray) -> np.ndarray:
        """(N, 3) camera-space points -> (N, 2) output pixels (NaN behind the camera)."""
        cam = np.asarray(cam, dtype=np.float64)
        with np.errstate(divide="ignore", invalid="ignore"):
            if self.lens is not None:
                uv = np.asarray(self.lens.project(cam), dtype=np.float64)
            else:
                uvw = cam @ self.K.T
                uv = uvw[:, :2] / uvw[:, 2:3]
        uv[cam[:, 2] <= 0] = np.nan
        return uv

    def in_view(self, cam: np.ndarray) -> np.ndarray:
        """(N,) bool: in front of the camera (beyond :data:`NEAR`) and inside the output image."""
        if self.lens is not None:
            return self.lens.in_view(cam, near=NEAR)
        h, w = self.shape
        uv = self.project(cam)
        with np.errstate(invalid="ignore"):
            return (cam[:, 2] > NEAR) & (uv[:, 0] >= -0.5) & (uv[:, 0] <= w - 0.5) \
                & (uv[:, 1] >= -0.5) & (uv[:, 1] <= h - 0.5)


def _rays(K: np.ndarray, width: int, height: int) -> np.ndarray:
    u, v = np.meshgrid(np.arange(width, dtype=np.float64), np.arange(height, dtype=np.float64))
    pix = np.stack([u, v, np.ones_like(u)], axis=-1)
    return pix @ np.linalg.inv(K).T


def moved_points(camera: FlowCamera, depth: np.ndarray, displacement: np.ndarray, this_w2c: np.ndarray,
                 other_w2c: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each pixel's point in this and the other frame's camera space, and whether it is a surface.

    Returns ``(cam_this, cam_other, surface)``: (H*W, 3), (H*W, 3) float64 and (H*W,) bool;
    sky pixels carry their ray direction (a point at infinity) instead of a point.
    """
    rays = camera.rays.reshape(-1, 3)
    d = np.asarray(depth, dtype=np.float64).ravel()
    surface = np.isfinite(d)
    cam = np.where(surface[:, None], rays * np.where(surface, d, 0.0)[:, None], rays)
    move = np.where(surface[:, None], np.asarray(displacement, dtype=np.float64).reshape(-1, 3), 0.0)
    A, B = np.asarray(this_w2c, dtype=np.float64), np.asarray(other_w2c, dtype=np.float64)
    if np.array_equal(A, B):
        other = cam + move @ A[:3, :3].T          # the same camera: exact for what does not move
    else:
        R1, t1, R2, t2 = A[:3, :3], A[:3, 3], B[:3, :3], B[:3, 3]
        world = np.where(surface[:, None], (cam - t1) @ R1, cam @ R1) + move   # rows: R1^T (cam - t1)
        other = np.where(surface[:, None], world @ R2.T + t2, world @ R2.T)
    return cam, other, surface


def flow_to(camera: FlowCamera, depth: np.ndarray, instance: np.ndarray, displacement: np.ndarray,
            this_w2c: np.ndarray, other_w2c: np.ndarray, other_depth: np.ndarray,
            other_instance: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Flow from this frame to another one, and its validity.

    Parameters
    ----------
    camera : FlowCamera
    depth, instance : (H, W)
        This frame's stored depth (metres, +inf = sky) and instance ids.
    displacement : (H, W, 3) float
        World displacement of each pixel's surface point to the other frame (metres; the
        ``motion`` pass's half for that direction, as stored).
    this_w2c, other_w2c : (4, 4)
        The two frames' ``world_to_camera``.
    other_depth, other_instance : (H, W)
        The other frame's stored depth and instance.

    Returns
    -------
    flow : (H, W, 2) float32
        ``(u, v)`` displacement in pixels.
    valid : (H, W) uint8
        255 where the point is seen in the other frame (see the module docstring), else 0.
    """
    h, w = camera.shape
    cam, other, surface = moved_points(camera, depth, displacement, this_w2c, other_w2c)
    start, end = camera.project(cam), camera.project(other)
    flow = end - start
    seen = camera.in_view(np.where(surface[:, None], other, other * 1e6))
    col = np.clip(np.floor(np.nan_to_num(end[:, 0], nan=-1.0) + 0.5), 0, w - 1).astype(np.int64)
    row = np.clip(np.floor(np.nan_to_num(end[:, 1], nan=-1.0) + 0.5), 0, h - 1).astype(np.int64)
    there = np.asarray(other_depth, dtype=np.float64)[row, col]
    same = np.asarray(other_instance)[row, col] == np.asarray(instance).ravel()
    z = other[:, 2]
    with np.errstate(invalid="ignore"):
        close = np.abs(there - z) <= DEPTH_TOLERANCE_REL * np.abs(z) + DEPTH_TOLERANCE_M
    valid = seen & np.where(surface, same & np.isfinite(there) & close, ~np.isfinite(there))
    flow = np.where(np.isfinite(flow), flow, 0.0)
    return flow.reshape(h, w, 2).astype(np.float32), np.where(valid, 255, 0).astype(np.uint8).reshape(h, w)


def no_flow(shape: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """Zero flow, valid nowhere: the backward flow of a sequence's first frame, the forward flow of its last."""
    return np.zeros((*shape, 2), dtype=np.float32), np.zeros(shape, dtype=np.uint8)


class FlowStage:
    """Holds each frame of a ``--passes flow`` sequence until its successor is rendered, then
    writes it with its forward and backward flow (a frame's validity needs the next frame's depth).

    Frames are pushed in order.  A neighbour rendered in this run comes from memory; one written
    before (``--resume``, or a frame between gaps) is read back from the dataset, whose depth and
    instance are the same bytes, so the flow is the same bytes as in one uninterrupted run.

    Parameters
    ----------
    out : Path
        Dataset folder.
    sequence : int
    todo : list of int
        The frames this run renders, in order.
    count : int
        Frames in the sequence.
    K : (3, 3)
        The output intrinsics.
    world_to_camera : callable
        ``frame -> (4, 4)``: each frame's camera pose (synthgen's cameras are static per sequence).
    """

    def __init__(self, out, sequence: int, todo: list[int], count: int, K: np.ndarray, world_to_camera) -> None:
        self.out, self.sequence, self.count = out, int(sequence), int(count)
        self.K = np.asarray(K, dtype=np.float64)
        self.todo = set(int(f) for f in todo)
        self.pose = world_to_camera
        self.pending = None
        self.recent: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self.camera: FlowCamera | None = None

    def push(self, f: int, frame, geometry, write) -> int:
        """Take processed frame ``f``; write what is ready with ``write(f, frame, geometry, extra)``
        (extra: the flow passes); returns the visible people of the frames written."""
        self.recent[f] = (frame.depth, frame.instance)
        for old in [k for k in self.recent if k < f - 1]:
            del self.recent[old]
        visible = 0
        if self.pending is not None:
            visible += self._write(*self.pending, write)
            self.pending = None
        if f + 1 in self.todo and f + 1 < self.count:
            self.pending = (f, frame, geometry)
        else:
            visible += self._write(f, frame, geometry, write)
        return visible

    def _labels(self, f: int) -> tuple[np.ndarray, np.ndarray]:
        if f in self.recent:
            return self.recent[f]
        from synthgen.dataset import format as fmt

        return (fmt.read_pass(self.out, self.sequence, f, "depth"),
                fmt.read_pass(self.out, self.sequence, f, "instance"))

    def _write(self, f: int, frame, geometry, write) -> int:
        if self.camera is None:
            h, w = frame.depth.shape
            self.camera = FlowCamera.of(self.K, w, h, frame.lens)
        motion = frame.extra["motion"]
        extra = {}
        for name, other, half in (("flow_fw", f + 1, motion[..., :3]), ("flow_bw", f - 1, motion[..., 3:])):
            if 0 <= other < self.count:
                depth, instance = self._labels(other)
                flow, valid = flow_to(self.camera, frame.depth, frame.instance, half, self.pose(f), self.pose(other),
                                      depth, instance)
            else:
                flow, valid = no_flow(frame.depth.shape)
            extra[name], extra[f"{name}_valid"] = flow, valid
        return write(f, frame, geometry, extra)
