"""Lens distortion in the render layer: a wider pinhole render, resampled through the lens.

The backends render pinhole images only.  For a distorting lens the backend
renders a *wider* pinhole image (:func:`render_size`: the same focal length on
a larger canvas, centred), large enough to hold every ray the distorted
image needs; :class:`LensWarp` then maps each output pixel to the pinhole
pixel it sees (``cv2.undistortPoints(pixel, K, dist, P=K)``, computed once per
sequence) and resamples:

* label passes (depth, instance, semantic) by nearest neighbour, so no value
  is ever blended: every output label is one rendered pixel's label, and
  depth stays the planar camera-z of the surface seen through that pixel;
* RGB (linear light) bilinearly, with a per-channel radial scale for lateral
  chromatic aberration.

The math of the lens model is :mod:`synthgen.core.lens` (numpy only, shared with readers and
back-projection); this module is the resampling the render does with it.
"""

from __future__ import annotations

import math

import numpy as np

from synthgen.core import lens as lensmath
from synthgen.core.camera import Camera, intrinsics

#: Extra pinhole pixels kept on each side beyond the furthest ray the distorted image needs
#: (bilinear taps, nearest-neighbour rounding and chromatic aberration).
MARGIN_PX = 2
#: Largest horizontal field of view of the camera samplers' defaults (:mod:`synthgen.core.camera`).
DEFAULT_MAX_HFOV_DEG = 90.0


def corner_radius(width: int, height: int, focal_px: float) -> float:
    """Normalised radius of the image corner (the outer edge of the corner pixel) for a centred camera."""
    return math.hypot(width / 2.0, height / 2.0) / focal_px


def needed_pad(width: int, height: int, K: np.ndarray, dist) -> tuple[float, float]:
    """Pinhole pixels beyond the image on each side (x, y) that the distorted image's border sees.

    The border of the output image (pixel edges, 4 samples per pixel) is
    undistorted; the bounding box of the result, relative to the image, is the
    pad.  Zero for no distortion or pincushion.
    """
    n = 4 * max(width, height) + 1
    us, vs = np.linspace(-0.5, width - 0.5, n), np.linspace(-0.5, height - 0.5, n)
    border = np.concatenate([np.stack([us, np.full(n, -0.5)], 1), np.stack([us, np.full(n, height - 0.5)], 1),
                             np.stack([np.full(n, -0.5), vs], 1), np.stack([np.full(n, width - 0.5), vs], 1)])
    seen = lensmath.undistort_pixels(border, K, dist)
    pad_x = max(0.0, -0.5 - seen[:, 0].min(), seen[:, 0].max() - (width - 0.5))
    pad_y = max(0.0, -0.5 - seen[:, 1].min(), seen[:, 1].max() - (height - 0.5))
    return float(pad_x), float(pad_y)


def render_size(width: int, height: int, barrel: tuple[float, float], tangential: tuple[float, float],
                max_hfov_deg: float = DEFAULT_MAX_HFOV_DEG) -> tuple[int, int]:
    """The pinhole canvas (width, height) that holds every ray of any lens drawn from these ranges.

    Parameters
    ----------
    width, height : int
        Output image size, pixels.
    barrel, tangential : (lo, hi)
        The ``[camera_effects]`` ranges (see :func:`synthgen.core.lens.k1_for_barrel`).
    max_hfov_deg : float
        Widest horizontal field of view a sequence's camera can have (degrees).

    Returns
    -------
    (int, int)
        ``(width, height)`` itself when no lens in the ranges distorts; else the
        output size plus an even number of pixels, so the canvas stays centred
        on the same principal point.  The worst case is the strongest barrel at
        the widest field of view with the largest tangential terms.
    """
    b = max(barrel[1], 0.0)
    t = max(abs(tangential[0]), abs(tangential[1]))
    if b == 0.0 and t == 0.0 and barrel[0] >= 0.0:
        return width, height
    focal = 0.5 * width / math.tan(math.radians(max_hfov_deg) / 2.0)
    K = intrinsics(width, height, focal)
    k1 = lensmath.k1_for_barrel(b, corner_radius(width, height, focal))
    pad_x = pad_y = 0.0
    for p1 in (-t, t):
        for p2 in (-t, t):
            px, py = needed_pad(width, height, K, [k1, 0.0, p1, p2, 0.0])
            pad_x, pad_y = max(pad_x, px), max(pad_y, py)
    return width + 2 * (math.ceil(pad_x) + MARGIN_PX), height + 2 * (math.ceil(pad_y) + MARGIN_PX)


def wide_camera(camera: Camera, canvas: tuple[int, int]) -> Camera:
    """``camera`` on a larger canvas: same pose and focal length, centred (what the backend renders)."""
    width, height = canvas
    hfov = math.degrees(2.0 * math.atan(0.5 * width / camera.focal_px))
    return Camera(width, height, hfov, np.asarray(camera.position, dtype=np.float64).copy(), camera.yaw_deg,
                  camera.pitch_deg, camera.roll_deg)


class LensWarp:
    """The per-sequence map from the wider pinhole render to the distorted output image.

    Parameters
    ----------
    camera : Camera
        The output camera (its ``K`` is the output ``K``; ``dist`` acts on it).
    dist : (5,) float
        ``[k1, k2, p1, p2, k3]``, OpenCV convention.
    canvas : (int, int)
        The pinhole render's (width, height), from :func:`render_size`.
    chromatic_aberration_px : float
        Lateral chromatic aberration: at the image corner the red channel is
        sampled this many pixels further out, the blue one as many further in.

    Attributes
    ----------
    K, canvas_K : (3, 3) float64
        Output intrinsics, and those of the wider pinhole render.
    offset : (int, int)
        Canvas pixel of output pixel (0, 0) in the pinhole sense: ``(ox, oy)``.
    map_x, map_y : (H, W) float32
        Canvas pixel coordinates each output pixel sees.
    index : (H, W) int64
        Flat canvas index of the nearest pinhole pixel (``floor(coordinate + 0.5)``).
    hits : (H', W') int32
        How many output pixels take their labels from each canvas pixel.
    """

    def __init__(self, camera: Camera, dist, canvas: tuple[int, int], chromatic_aberration_px: float = 0.0) -> None:
        self.width, self.height = int(camera.width), int(camera.height)
        self.canvas = (int(canvas[0]), int(canvas[1]))
        cw, ch = self.canvas
        if (cw - self.width) % 2 or (ch - self.height) % 2 or cw < self.width or ch < self.height:
            raise ValueError(f"canvas {cw}x{ch} is not the {self.width}x{self.height} image with even pads")
        self.dist = lensmath.as_dist(dist)
        self.K = camera.K
        self.offset = ((cw - self.width) // 2, (ch - self.height) // 2)
        self.canvas_K = self.K.copy()
        self.canvas_K[:2, 2] += self.offset
        self.chromatic_aberration_px = float(chromatic_aberration_px)
        self.identity = lensmath.is_identity(self.dist) and self.canvas == (self.width, self.height)
        self.max_radius = lensmath.monotonic_radius(self.dist)
        u, v = np.meshgrid(np.arange(self.width, dtype=np.float64), np.arange(self.height, dtype=np.float64))
        grid = np.stack([u.ravel(), v.ravel()], axis=1)
        seen = lensmath.undistort_pixels(grid, self.K, self.dist) + self.offset
        self.map_x = seen[:, 0].reshape(self.height, self.width).astype(np.float32)
        self.map_y = seen[:, 1].reshape(self.height, self.width).astype(np.float32)
        ix = np.floor(seen[:, 0] + 0.5).astype(np.int64)
        iy = np.floor(seen[:, 1] + 0.5).astype(np.int64)
        if ix.min() < 0 or iy.min() < 0 or ix.max() >= cw or iy.max() >= ch:
            raise ValueError(f"lens {self.dist.tolist()} needs rays outside the {cw}x{ch} pinhole canvas")
        self.index = (iy * cw + ix).reshape(self.height, self.width)
        self.hits = np.bincount(self.index.ravel(), minlength=cw * ch).reshape(ch, cw).astype(np.int32)
        self._channel_maps = self._chromatic_maps()

    # ------------------------------------------------------------------ cameras and points

    def render_camera(self, camera: Camera) -> Camera:
        """The wider pinhole camera the backend renders for output ``camera``."""
        return wide_camera(camera, self.canvas)

    def project(self, cam_points: np.ndarray) -> np.ndarray:
        """Camera-space points (N, 3) -> distorted output pixels (N, 2) (``cv2.projectPoints`` with ``dist``)."""
        return lensmath.project_distorted(cam_points, self.K, self.dist)

    def in_view(self, cam_points: np.ndarray, near: float = 0.0) -> np.ndarray:
        """(N,) bool: the point is in front of the camera, within the lens's monotonic radius and
        projects inside the output image (pixel edges included)."""
        cam = np.asarray(cam_points, dtype=np.float64).reshape(-1, 3)
        front = cam[:, 2] > near
        with np.errstate(divide="ignore", invalid="ignore"):
            r = np.hypot(cam[:, 0], cam[:, 1]) / cam[:, 2]
            uv = self.project(cam)
            inside = ((uv[:, 0] >= -0.5) & (uv[:, 0] <= self.width - 0.5)
                      & (uv[:, 1] >= -0.5) & (uv[:, 1] <= self.height - 0.5))
        return front & (r <= self.max_radius) & inside

    # ------------------------------------------------------------------ resampling

    def warp_labels(self, image: np.ndarray) -> np.ndarray:
        """A label pass (H', W') of any dtype -> (H, W) by nearest neighbour (values copied, never blended)."""
        image = np.asarray(image)
        if image.shape[:2] != (self.canvas[1], self.canvas[0]):
            raise ValueError(f"label pass is {image.shape[1]}x{image.shape[0]}, "
                             f"canvas is {self.canvas[0]}x{self.canvas[1]}")
        if self.identity:
            return image
        return image.reshape(-1, *image.shape[2:])[self.index]

    def warp_rgb(self, linear: np.ndarray) -> np.ndarray:
        """Linear-light RGB (H', W', 3) float32 -> (H, W, 3) float32, bilinear, with chromatic aberration."""
        import cv2

        linear = np.asarray(linear, dtype=np.float32)
        if self.identity and self.chromatic_aberration_px == 0.0:
            return linear
        out = np.empty((self.height, self.width, 3), dtype=np.float32)
        for c, (mx, my) in enumerate(self._channel_maps):
            out[..., c] = cv2.remap(np.ascontiguousarray(linear[..., c]), mx, my, cv2.INTER_LINEAR,
                                    borderMode=cv2.BORDER_REPLICATE)
        return out

    def crop_pinhole(self, image: np.ndarray) -> np.ndarray:
        """The output-sized centre of a canvas image: the view a pinhole camera (``--camera clean``) has."""
        ox, oy = self.offset
        return image[oy:oy + self.height, ox:ox + self.width]

    def _chromatic_maps(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """Per-channel (map_x, map_y): red sampled radially further out, blue further in (output space)."""
        if self.chromatic_aberration_px == 0.0:
            return [(self.map_x, self.map_y)] * 3
        cx, cy = self.K[0, 2] + self.offset[0], self.K[1, 2] + self.offset[1]
        corner = math.hypot(self.width / 2.0, self.height / 2.0)
        maps = []
        for sign in (1.0, 0.0, -1.0):
            scale = 1.0 + sign * self.chromatic_aberration_px / corner
            maps.append(((cx + (self.map_x - cx) * scale).astype(np.float32),
                         (cy + (self.map_y - cy) * scale).astype(np.float32)))
        return maps
