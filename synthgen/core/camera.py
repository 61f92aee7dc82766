"""Pinhole CCTV cameras: intrinsics, extrinsics, sampling and projection.

Conventions (OpenCV)
--------------------
* World: z up, metres, ground at z = 0.
* Camera axes: x right, y down, z forward.  ``world_to_camera`` maps world
  points to these axes.
* Pixels: the centre of pixel (u, v) = (column, row) is at integer coordinates,
  so the principal point of a centred optical axis is ((W - 1) / 2, (H - 1) / 2),
  and a pixel index is ``floor(coordinate + 0.5)``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from synthgen.core.polygons import sample_in_polygon


def intrinsics(width: int, height: int, focal_px: float) -> np.ndarray:
    """(3, 3) float64 intrinsics of a centred camera with square pixels, OpenCV convention."""
    return np.array([[focal_px, 0.0, (width - 1) / 2.0],
                     [0.0, focal_px, (height - 1) / 2.0],
                     [0.0, 0.0, 1.0]])


@dataclass
class Camera:
    """A static pinhole camera.

    Attributes
    ----------
    width, height : int
        Image size in pixels.
    hfov_deg : float
        Horizontal field of view in degrees; square pixels.
    position : (3,) float64
        Optical centre in world metres.
    yaw_deg : float
        Heading of the optical axis, degrees counter-clockwise from world +x.
    pitch_deg : float
        Downward tilt of the optical axis below the horizon, degrees.
    roll_deg : float
        Rotation about the optical axis, degrees (positive = clockwise in the image).
    mount : str
        Where the camera hangs (:data:`MOUNTS`): ``mast`` (elevated CCTV), ``pole`` (a low
        pole looking almost level), ``corner`` (a building corner) or ``handheld`` (eye level).
    """

    width: int
    height: int
    hfov_deg: float
    position: np.ndarray
    yaw_deg: float
    pitch_deg: float
    roll_deg: float = 0.0
    mount: str = "mast"

    @property
    def focal_px(self) -> float:
        """Focal length in pixels."""
        return 0.5 * self.width / np.tan(np.radians(self.hfov_deg) / 2.0)

    @property
    def K(self) -> np.ndarray:
        """(3, 3) float64 intrinsics in pixels, OpenCV convention."""
        return intrinsics(self.width, self.height, self.focal_px)

    @property
    def rotation(self) -> np.ndarray:
        """(3, 3) world-to-camera rotation (rows are the camera axes in world coordinates)."""
        yaw, pitch, roll = np.radians([self.yaw_deg, self.pitch_deg, self.roll_deg])
        forward = np.array([np.cos(pitch) * np.cos(yaw), np.cos(pitch) * np.sin(yaw), -np.sin(pitch)])
        right = np.array([np.sin(yaw), -np.cos(yaw), 0.0])
        down = np.cross(forward, right)
        # roll: rotate the right/down axes about forward
        c, s = np.cos(roll), np.sin(roll)
        right, down = c * right + s * down, -s * right + c * down
        return np.stack([right, down, forward])

    @property
    def world_to_camera(self) -> np.ndarray:
        """(4, 4) float64 extrinsics in OpenCV camera axes."""
        R = self.rotation
        M = np.eye(4)
        M[:3, :3] = R
        M[:3, 3] = -R @ np.asarray(self.position, dtype=np.float64)
        return M

    @property
    def camera_to_world(self) -> np.ndarray:
        """(4, 4) inverse of :attr:`world_to_camera`."""
        return np.linalg.inv(self.world_to_camera)

    def to_dict(self) -> dict:
        """JSON-safe parameters."""
        return {"width": self.width, "height": self.height, "hfov_deg": self.hfov_deg,
                "position": [float(x) for x in self.position], "yaw_deg": self.yaw_deg,
                "pitch_deg": self.pitch_deg, "roll_deg": self.roll_deg, "mount": self.mount}

    @classmethod
    def from_dict(cls, d: dict) -> "Camera":
        return cls(int(d["width"]), int(d["height"]), float(d["hfov_deg"]),
                   np.asarray(d["position"], dtype=np.float64), float(d["yaw_deg"]),
                   float(d["pitch_deg"]), float(d.get("roll_deg", 0.0)), str(d.get("mount", "mast")))


def to_camera(points: np.ndarray, world_to_camera: np.ndarray) -> np.ndarray:
    """(N, 3) world points -> (N, 3) camera-axis points (z = planar depth, metres)."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    return points @ world_to_camera[:3, :3].T + world_to_camera[:3, 3]


def project(points: np.ndarray, K: np.ndarray, world_to_camera: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Project world points.

    Returns
    -------
    uv : (N, 2) float64
        Pixel coordinates (column, row), OpenCV convention.
    z : (N,) float64
        Camera-z (planar depth) in metres; ``<= 0`` means behind the camera.
    """
    cam = to_camera(points, world_to_camera)
    z = cam[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        uvw = cam @ np.asarray(K, dtype=np.float64).T
        uv = uvw[:, :2] / uvw[:, 2:3]
    return uv, z


def unproject(uv: np.ndarray, depth: np.ndarray, K: np.ndarray, world_to_camera: np.ndarray) -> np.ndarray:
    """Inverse of :func:`project`: pixels (N, 2) with planar depths (N,) -> (N, 3) world points."""
    uv = np.asarray(uv, dtype=np.float64).reshape(-1, 2)
    depth = np.asarray(depth, dtype=np.float64).reshape(-1)
    rays = np.linalg.solve(np.asarray(K, dtype=np.float64), np.vstack([uv.T, np.ones(len(uv))])).T
    cam = rays * depth[:, None]
    R, t = world_to_camera[:3, :3], world_to_camera[:3, 3]
    return (cam - t) @ R


def pixel_index(uv: np.ndarray) -> np.ndarray:
    """Continuous pixel coordinates -> integer (column, row) indices."""
    return np.floor(np.asarray(uv) + 0.5).astype(np.int64)


def camera_range(ranges: Any, key: str) -> Any:
    """Entry ``key`` of camera ranges: an attribute of the typed ``[camera]`` table
    (:class:`synthgen.scene.schema.CameraRanges`, :class:`~synthgen.scene.schema.MountRanges`)
    or a key of a plain dict; None when absent or unset."""
    if ranges is None:
        return None
    return ranges.get(key) if isinstance(ranges, Mapping) else getattr(ranges, key, None)


def draw_hfov(ranges: Any, rng: np.random.Generator, default: tuple[float, float] = (45.0, 90.0)) -> float:
    """Draw a horizontal field of view (degrees) from ``[camera] hfov_deg``.

    Uniform over ``hfov_deg``; with ``hfov_core_deg = [a, b]`` and ``hfov_core_share = s``
    a share ``s`` of the draws falls in the core ``[a, b]`` and the rest spreads evenly over
    the remainder of the range (a piecewise-uniform density, e.g. CCTV lenses: 20-100 deg with
    most at 30-70).  Either way it takes exactly one uniform draw from ``rng``, so the draws
    after it (roll, azimuth, ...) do not shift with the shape.
    """
    lo, hi = camera_range(ranges, "hfov_deg") or default
    core = camera_range(ranges, "hfov_core_deg")
    share = float(camera_range(ranges, "hfov_core_share") or 0.0)
    if core is None or share <= 0.0:
        return float(rng.uniform(lo, hi))
    a, b = float(np.clip(core[0], lo, hi)), float(np.clip(core[1], lo, hi))
    rest = (hi - lo) - (b - a)
    if rest <= 0.0 or b <= a:
        return float(rng.uniform(lo, hi))
    cdf = [0.0, (1.0 - share) * (a - lo) / rest]
    cdf += [cdf[1] + share, 1.0]
    return float(np.interp(rng.uniform(0.0, 1.0), cdf, [lo, a, b, hi]))


def sample_cctv_camera(width: int, height: int, ranges: Any, target_xy: np.ndarray,
                       rng: np.random.Generator, hfov: float | None = None, height_m: float | None = None) -> Camera:
    """Draw an elevated CCTV camera whose optical axis hits the ground at ``target_xy``.

    Parameters
    ----------
    ranges : CameraRanges or dict
        The preset's ``[camera]`` table (:func:`camera_range`): ``height_m``, ``pitch_deg``, ``hfov_deg``,
        ``roll_deg`` ([lo, hi] each) and ``azimuth_deg`` ([lo, hi], the direction
        from the target towards the camera, degrees CCW from +x).
    target_xy : (2,) float
        Ground point the optical axis aims at.
    hfov, height_m : float, optional
        The lens (degrees) and mount height (metres), already chosen (:func:`choose_camera`
        keeps them over its candidates); drawn here when None.
    """
    def draw(key: str, default: tuple[float, float]) -> float:
        lo, hi = camera_range(ranges, key) or default
        return float(rng.uniform(lo, hi))

    h = draw("height_m", MAST_HEIGHT_M) if height_m is None else float(height_m)
    pitch = draw("pitch_deg", (15.0, 60.0))
    hfov = draw_hfov(ranges, rng) if hfov is None else float(hfov)
    roll = draw("roll_deg", (-3.0, 3.0))
    azimuth = draw("azimuth_deg", (0.0, 360.0))
    distance = h / np.tan(np.radians(pitch))
    direction = np.array([np.cos(np.radians(azimuth)), np.sin(np.radians(azimuth))])
    position = np.array([*(np.asarray(target_xy, dtype=float) + distance * direction), h])
    yaw = (azimuth + 180.0) % 360.0  # look back at the target
    return Camera(width, height, hfov, position, yaw, pitch, roll)


def sample_handheld_camera(width: int, height: int, ranges: Any, rng: np.random.Generator) -> Camera:
    """Draw an eye-height handheld camera (indoor presets, ``[camera] mode = "handheld"``).

    Parameters
    ----------
    ranges : CameraRanges or dict
        ``region`` (polygon where the operator stands), ``target`` (polygon
        looked towards), ``height_m``, ``pitch_deg`` (downward positive),
        ``hfov_deg``, ``roll_deg`` ([lo, hi] each).
    """
    def draw(key: str, default: tuple[float, float]) -> float:
        lo, hi = camera_range(ranges, key) or default
        return float(rng.uniform(lo, hi))

    xy = sample_in_polygon(np.asarray(camera_range(ranges, "region"), dtype=float), 1, rng)[0]
    look = sample_in_polygon(np.asarray(camera_range(ranges, "target"), dtype=float), 1, rng)[0]
    yaw = float(np.degrees(np.arctan2(look[1] - xy[1], look[0] - xy[0])) + rng.normal(0.0, 8.0))
    position = np.array([xy[0], xy[1], draw("height_m", (1.3, 1.8))])
    return Camera(width, height, draw("hfov_deg", (55.0, 65.0)), position, yaw % 360.0,
                  draw("pitch_deg", (-5.0, 25.0)), draw("roll_deg", (-4.0, 4.0)), "handheld")


#: Default ``[camera] height_m`` of the ``mast`` mount, metres.
MAST_HEIGHT_M = (3.0, 12.0)

#: Camera mounts, in the order of a preset's ``[camera] mounts`` weights.
MOUNTS: tuple[str, ...] = ("mast", "pole", "corner", "handheld")

#: Default ranges of the mounts besides ``mast`` (whose ranges are ``[camera]``'s own):
#: ``height_m`` above the ground, ``pitch_deg`` downward, ``distance_m`` horizontal distance
#: to the aimed-at point.
MOUNT_DEFAULTS: dict[str, dict[str, tuple[float, float]]] = {
    "pole": {"height_m": (2.5, 4.0), "pitch_deg": (-2.0, 8.0), "distance_m": (6.0, 40.0)},
    "corner": {"height_m": (3.5, 9.0), "pitch_deg": (4.0, 22.0), "distance_m": (8.0, 70.0)},
    "handheld": {"height_m": (1.5, 1.8), "pitch_deg": (-4.0, 6.0), "distance_m": (3.0, 25.0)},
}


def mount_range(ranges: Any, mount: str, key: str) -> tuple[float, float]:
    """The ``[lo, hi]`` range ``key`` of ``mount``: the preset's ``[camera.MOUNT]`` value or the default."""
    lo, hi = camera_range(camera_range(ranges, mount), key) or MOUNT_DEFAULTS[mount][key]
    return float(lo), float(hi)


def mount_height_range(ranges: Any, mount: str) -> tuple[float, float]:
    """The ``[lo, hi]`` height range of ``mount``, metres (``mast``: ``[camera] height_m``)."""
    if mount == "mast":
        lo, hi = camera_range(ranges, "height_m") or MAST_HEIGHT_M
        return float(lo), float(hi)
    return mount_range(ranges, mount, "height_m")


def sample_mount_camera(mount: str, width: int, height: int, ranges: Any, target_xy: np.ndarray,
                        rng: np.random.Generator, corners: np.ndarray | None = None,
                        hfov: float | None = None, height_m: float | None = None) -> Camera | None:
    """Draw a camera of ``mount`` that looks at ``target_xy``.

    ``mast`` is :func:`sample_cctv_camera`.  ``pole`` and ``handheld`` stand ``distance_m``
    from the target in a direction drawn from ``azimuth_deg`` and look towards it, nearly
    level.  ``corner`` hangs 0.5 m out from one of ``corners`` (rows ``x, y, dx, dy, wall``
    from :class:`synthgen.scene.model.Environment`) that has the target ``distance_m`` away
    and within 60 degrees of its outward diagonal (so it looks away from its own walls), below the wall's top; ``None`` when no
    corner qualifies.  ``hfov_deg`` and ``roll_deg`` come from ``[camera]`` for every mount.
    ``hfov`` and ``height_m``, when given, are the lens and mount height already chosen
    (a corner camera still hangs below its wall's top).
    """
    if mount == "mast":
        return sample_cctv_camera(width, height, ranges, target_xy, rng, hfov, height_m)

    def draw(key: str, default: tuple[float, float]) -> float:
        lo, hi = camera_range(ranges, key) or default
        return float(rng.uniform(lo, hi))

    hfov = draw_hfov(ranges, rng) if hfov is None else float(hfov)
    roll = draw("roll_deg", (-3.0, 3.0))
    h = float(rng.uniform(*mount_range(ranges, mount, "height_m"))) if height_m is None else float(height_m)
    pitch = float(rng.uniform(*mount_range(ranges, mount, "pitch_deg")))
    d_lo, d_hi = mount_range(ranges, mount, "distance_m")
    target = np.asarray(target_xy, dtype=float)
    if mount == "corner":
        if corners is None or len(corners) == 0:
            return None
        to_target = target[None, :] - corners[:, :2]
        dist = np.hypot(to_target[:, 0], to_target[:, 1])
        cos = np.einsum("ij,ij->i", to_target / np.maximum(dist, 1e-9)[:, None], corners[:, 2:4])
        ok = np.nonzero((dist >= d_lo) & (dist <= d_hi) & (cos >= np.cos(np.radians(60.0)))
                        & (corners[:, 4] >= 2.5))[0]
        if len(ok) == 0:
            return None
        row = corners[ok[rng.integers(len(ok))]]
        xy = row[:2] + 0.5 * row[2:4]
        h = min(h, float(row[4]) - 0.3)
    else:
        azimuth = np.radians(draw("azimuth_deg", (0.0, 360.0)))
        xy = target + float(rng.uniform(d_lo, d_hi)) * np.array([np.cos(azimuth), np.sin(azimuth)])
    look = target - xy
    yaw = (float(np.degrees(np.arctan2(look[1], look[0]))) + float(rng.normal(0.0, 6.0))) % 360.0
    return Camera(width, height, hfov, np.array([xy[0], xy[1], h]), yaw, pitch, roll, mount)
