"""People from boxes: a person's depth and position from a depth map and a 2D box (numpy only).

The estimator (documented in ``docs/training.md``, *People on a real camera*):

``person depth``
    A robust statistic of the depth map inside the box, over the valid pixels only
    (finite and > 0: a sparse LiDAR map has holes).  ``band-median`` (default): the median of
    the central band, the columns ``ceil(x0 + m w) .. floor(x1 - m w)`` and rows likewise with
    ``m = (1 - band) / 2`` (``band = 1/3``: the central third, the rule ``street_people``'s
    ``lidar_z`` uses); an empty band falls back to the nearest pixel of the box centre.
    ``box-median``: the median of the whole box.  ``band-p25``: the 25th percentile of the band
    (leans to the person in front of a background).  When the band has no valid pixel the whole box
    is used; when the box has none the person has no depth (NaN, left out of that method's numbers).
``position``
    The ray through the box centre ``((x0 + x1) / 2, (y0 + y1) / 2)``, undistorted with the
    frame's ``dist`` (:func:`synthgen.core.lens.undistort_pixels`), scaled to that depth
    (``X_cam = K^-1 [u, v, 1] z``).  With ``world_from_camera`` the point goes to the world
    and its ``x, y`` are the ground position (the vertical through the body centre).
``truth``
    The depth is ``centre_cam``'s z; the 3D error is ``|X_cam - centre_cam|``; the ground error
    is ``|xy - ground_xy|`` (``ground_xy`` defaults to the world x, y of ``centre_cam``).

``height depth``
    The depth at which a standing person of ``person_height_m`` (1.70 m by default, an adult
    average) spans the box's height: ``f_y H / h`` for a level camera and a person on the optical
    axis, refined for any other ray and for a pitched camera (world up from the frame's pose, else
    the image's up) by projecting an upright block ``H`` tall and 0.15 m deep through the box
    centre (:func:`box_height_depths`).  It needs the box and ``K`` only: no depth map and no ground truth.

Alignments (:data:`ALIGNMENTS`) scale the person depths before the errors: ``metric`` (none),
``heights`` (one scale per camera, the median of ``z_height / z_est`` over its people whose boxes
are not cut by the image's top or bottom edge, and who are at least 90 % visible where the file
gives ``visible_fraction``: a self-calibration from the people a camera sees, with no ground
truth), ``camera`` (one scale per camera, the median of ``z_true / z_est`` over all
people of that camera: what one calibration against known distances gives) and ``frame`` (a
per-frame median scale, computed by the caller: ``median(gt) / median(pred)`` over the frame's
valid depth pixels when the frame has a depth file, else the median ratio over the frame's people).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np

ALIGNMENTS: tuple[str, ...] = ("metric", "heights", "camera", "frame")
#: The ``heights`` alignment's and the ``people-height`` baseline's standing height (metres).
PERSON_HEIGHT_M = 1.70
#: The front-to-back depth of the height depth's standing person (metres), hips to toes.
PERSON_DEPTH_M = 0.15
#: The ``heights`` alignment keeps people at least this visible (where ``visible_fraction`` is known):
#: an occluded person's box is shorter than the person, and reads too far.
HEIGHTS_MIN_VISIBLE = 0.9
#: :func:`fuse_heights` keeps a person's height depth unless it reads more than this much farther
#: than the depth map (a box shorter than the person: occluded or cut), then takes the map's.
FUSE_TOLERANCE = 0.1
STATISTICS: tuple[str, ...] = ("band-median", "box-median", "band-p25")
DISTANCE_BINS: tuple[tuple[str, float, float], ...] = (("0-10 m", 0.0, 10.0), ("10-25 m", 10.0, 25.0),
                                                       ("25-50 m", 25.0, 50.0), ("50+ m", 50.0, math.inf))


@dataclass(frozen=True)
class Estimator:
    """How a person's depth is read from a depth map (see the module docstring).

    Attributes
    ----------
    statistic : {"band-median", "box-median", "band-p25"}
    band : float
        Width and height of the central band as a fraction of the box (0 < band <= 1).
    offset_m : float
        Metres added to the statistic: from the visible surface to the body centre.
    person_height_m : float
        The standing height of the height depth (``heights`` alignment, ``people-height`` baseline).
    """

    statistic: str = "band-median"
    band: float = 1.0 / 3.0
    offset_m: float = 0.1
    person_height_m: float = PERSON_HEIGHT_M

    def __post_init__(self) -> None:
        if self.statistic not in STATISTICS:
            raise ValueError(f"person-depth statistic {self.statistic!r}: one of {', '.join(STATISTICS)}")
        if not 0.0 < self.band <= 1.0:
            raise ValueError(f"band {self.band}: must be in (0, 1]")
        if not (math.isfinite(self.offset_m) and abs(self.offset_m) < 2.0):
            raise ValueError(f"offset {self.offset_m}: must be a finite number of metres, |offset| < 2")
        if not (math.isfinite(self.person_height_m) and 1.0 <= self.person_height_m <= 2.3):
            raise ValueError(f"person height {self.person_height_m}: must be 1.0-2.3 metres")


def central_span(lo: float, hi: float, frac: float, size: int) -> tuple[int, int]:
    """Inclusive integer pixel range of the central ``frac`` of ``[lo, hi]``, clipped to ``[0, size)``."""
    m = (1.0 - frac) / 2.0 * (hi - lo)
    a, b = math.ceil(lo + m), math.floor(hi - m)
    if b < a:  # the band holds no pixel centre: the pixel nearest the box centre
        a = b = int(math.floor((lo + hi) / 2.0 + 0.5))
    return max(a, 0), min(b, size - 1)


def person_depth(depth: np.ndarray, bbox: Sequence[float], estimator: Estimator = Estimator()) -> float:
    """The person depth (metres) read from ``depth`` (H, W) inside ``bbox`` ``[x0, y0, x1, y1]``; NaN if none."""
    H, W = depth.shape
    x0, y0, x1, y1 = (float(v) for v in bbox)
    band = 1.0 if estimator.statistic == "box-median" else estimator.band
    for frac in (band, 1.0):
        c0, c1 = central_span(x0, x1, frac, W)
        r0, r1 = central_span(y0, y1, frac, H)
        if c1 < c0 or r1 < r0:
            return math.nan
        vals = depth[r0:r1 + 1, c0:c1 + 1].ravel()
        vals = vals[np.isfinite(vals) & (vals > 0)]
        if vals.size:
            q = 25.0 if estimator.statistic == "band-p25" else 50.0
            return float(np.percentile(vals.astype(np.float64), q)) + estimator.offset_m
    return math.nan


def box_centres(bboxes: np.ndarray) -> np.ndarray:
    """(N, 2) centres of (N, 4) boxes ``[x0, y0, x1, y1]``."""
    b = np.asarray(bboxes, dtype=np.float64).reshape(-1, 4)
    return np.stack([(b[:, 0] + b[:, 2]) / 2.0, (b[:, 1] + b[:, 3]) / 2.0], axis=1)


def pixel_rays(uv: np.ndarray, K: np.ndarray, dist: np.ndarray | None = None) -> np.ndarray:
    """(N, 3) camera rays (z = 1) through pixels ``uv`` (N, 2), undistorted with ``dist`` first."""
    from synthgen.core.lens import undistort_pixels

    uv = np.asarray(uv, dtype=np.float64).reshape(-1, 2)
    if dist is not None and np.any(dist):
        uv = undistort_pixels(uv, K, dist)
    return np.linalg.solve(np.asarray(K, dtype=np.float64), np.vstack([uv.T, np.ones(len(uv))])).T


def centre_rays(bboxes: np.ndarray, K: np.ndarray, dist: np.ndarray | None = None) -> np.ndarray:
    """(N, 3) camera rays (z = 1) through the box centres, undistorted with ``dist`` first."""
    return pixel_rays(box_centres(bboxes), K, dist)


@dataclass
class PeopleTruth:
    """Per-person truth and geometry of a people-v1 file, flattened over frames (N people).

    Attributes
    ----------
    frame : (N,) int        index of the person's frame
    camera : (N,) object    camera identity
    ids : (N,) object       person id
    bbox : (N, 4) float64
    rays : (N, 3) float64   box-centre rays, z = 1
    centre : (N, 3) float64 true body centre, camera metres
    ground : (N, 2) float64 true ground x, y (NaN without a pose)
    pose : list of (4, 4) or None, per frame
    K : (N, 3, 3) float64   the person's frame's intrinsics
    up : (N, 3) float64     world up in camera axes (the pose's, else the image's up, ``-y``)
    cut : (N,) bool         the box touches the image's top or bottom edge (its height is not the person's)
    visible : (N,) float64  the ``visible_fraction`` extra, NaN where the file has none
    """

    frame: np.ndarray
    camera: np.ndarray
    ids: np.ndarray
    bbox: np.ndarray
    rays: np.ndarray
    centre: np.ndarray
    ground: np.ndarray
    pose: list
    K: np.ndarray
    up: np.ndarray
    cut: np.ndarray
    visible: np.ndarray

    @property
    def z(self) -> np.ndarray:
        return self.centre[:, 2]

    @property
    def distance(self) -> np.ndarray:
        return np.linalg.norm(self.centre, axis=1)

    @property
    def has_ground(self) -> bool:
        return bool(len(self.ground)) and bool(np.all(np.isfinite(self.ground)))


def people_truth(frames: Sequence[Any]) -> PeopleTruth:
    """:class:`PeopleTruth` of :class:`synthgen.dataset.people_v1.PeopleFrame` s."""
    fi, cams, ids, boxes, rays, centres, ground = [], [], [], [], [], [], []
    poses, Ks, ups, cuts, visible = [], [], [], [], []
    for i, fr in enumerate(frames):
        poses.append(fr.world_from_camera)
        if not fr.people:
            continue
        b = np.stack([p.bbox for p in fr.people])
        Ks += [np.asarray(fr.K, dtype=np.float64)] * len(b)
        ups += [world_up(fr.world_from_camera)] * len(b)
        cuts.append(box_cut(b, fr.height))
        visible += [float(p.extra.get("visible_fraction") if p.extra.get("visible_fraction") is not None
                          else math.nan) for p in fr.people]
        c = np.stack([p.centre_cam for p in fr.people])
        boxes.append(b)
        centres.append(c)
        rays.append(centre_rays(b, fr.K, fr.dist))
        for p, cc in zip(fr.people, c):
            fi.append(i)
            cams.append(fr.camera)
            ids.append(p.id)
            if p.ground_xy is not None:
                ground.append(p.ground_xy)
            elif fr.world_from_camera is not None:
                ground.append((fr.world_from_camera[:3, :3] @ cc + fr.world_from_camera[:3, 3])[:2])
            else:
                ground.append(np.full(2, np.nan))
    cat = lambda a, w: np.concatenate(a) if a else np.zeros((0, w))  # noqa: E731
    return PeopleTruth(np.asarray(fi, dtype=np.int64), np.asarray(cams, dtype=object),
                       np.asarray(ids, dtype=object), cat(boxes, 4), cat(rays, 3), cat(centres, 3),
                       np.asarray(ground, dtype=np.float64).reshape(-1, 2), poses,
                       np.asarray(Ks, dtype=np.float64).reshape(-1, 3, 3),
                       np.asarray(ups, dtype=np.float64).reshape(-1, 3),
                       np.concatenate(cuts) if cuts else np.zeros(0, dtype=bool),
                       np.asarray(visible, dtype=np.float64))


def world_up(world_from_camera: np.ndarray | None) -> np.ndarray:
    """(3,) world up (+z) in camera axes; the image's up (``-y``) without a pose."""
    if world_from_camera is None:
        return np.array([0.0, -1.0, 0.0])
    return np.asarray(world_from_camera, dtype=np.float64)[:3, :3].T @ np.array([0.0, 0.0, 1.0])


def box_cut(bboxes: np.ndarray, image_height: int) -> np.ndarray:
    """(N,) bool: the box touches the image's top or bottom edge, so its height is not the person's."""
    b = np.asarray(bboxes, dtype=np.float64).reshape(-1, 4)
    return (b[:, 1] <= 0.5) | (b[:, 3] >= image_height - 0.5)


def whole_people(cut: np.ndarray, visible: np.ndarray) -> np.ndarray:
    """(N,) bool: uncut boxes at least :data:`HEIGHTS_MIN_VISIBLE` visible (NaN, unknown, counts as visible)."""
    return ~np.asarray(cut, dtype=bool) & ~(np.asarray(visible, dtype=np.float64) < HEIGHTS_MIN_VISIBLE)


def height_depths(truth: PeopleTruth, person_height_m: float = PERSON_HEIGHT_M) -> np.ndarray:
    """(N,) the height depth (camera z, metres) of every person: see the module docstring."""
    return box_height_depths(truth.bbox, truth.rays, truth.K, truth.up, person_height_m)


def box_height_depths(bboxes: np.ndarray, rays: np.ndarray, K: np.ndarray, up: np.ndarray,
                      person_height_m: float = PERSON_HEIGHT_M) -> np.ndarray:
    """(N,) camera z (metres) at which a standing person of ``person_height_m`` spans each box's height.

    Parameters
    ----------
    bboxes : (N, 4) float   ``[x0, y0, x1, y1]`` pixels
    rays : (N, 3) float     box-centre rays, z = 1 (:func:`centre_rays`)
    K : (3, 3) or (N, 3, 3) float
    up : (3,) or (N, 3) float
        World up in camera axes (``[0, -1, 0]`` for a level camera).

    The person is an upright block ``H`` tall and :data:`PERSON_DEPTH_M` deep along the horizontal
    view direction, centred on the box-centre ray at depth ``z``; its image spans ``h(z)`` rows,
    nearly ``c / z``, so ``z <- z h(z) / h_box``, started at ``f_y H / h_box``, settles in a few
    steps.  (Seen from above, the body's depth adds to its image height: the toes fall below the
    heels.)  NaN where the block would reach behind the camera.
    """
    H = float(person_height_m)
    b, rays = np.asarray(bboxes, dtype=np.float64).reshape(-1, 4), np.asarray(rays, dtype=np.float64)
    K = np.broadcast_to(np.asarray(K, dtype=np.float64), (len(b), 3, 3))
    up = np.broadcast_to(np.asarray(up, dtype=np.float64), (len(b), 3))
    up = up / np.linalg.norm(up, axis=1, keepdims=True)
    along = rays - np.sum(rays * up, axis=1, keepdims=True) * up     # the ray's horizontal direction
    norm = np.linalg.norm(along, axis=1, keepdims=True)
    along = np.divide(along, norm, out=np.zeros_like(along), where=norm > 0)
    offsets = [up * (sh * H / 2.0) + along * (sd * PERSON_DEPTH_M / 2.0) for sh in (1, -1) for sd in (1, -1)]
    h_box = b[:, 3] - b[:, 1]
    z = K[:, 1, 1] * H / h_box
    for _ in range(4):
        X = rays * z[:, None]
        pts = np.stack([np.einsum("nij,nj->ni", K, X + o) for o in offsets])      # (4, N, 3)
        with np.errstate(divide="ignore", invalid="ignore"):
            ok = np.all(pts[..., 2] > 0, axis=0)
            v = pts[..., 1] / pts[..., 2]
            h = v.max(axis=0) - v.min(axis=0)
            z = np.where(ok & (h > 0), z * h / h_box, np.nan)
    return z


def fuse_heights(z_map: np.ndarray, z_height: np.ndarray, tolerance: float = FUSE_TOLERANCE) -> np.ndarray:
    """(N,) per person the height depth, or the map's depth where the height depth is the farther by > ``tolerance``.

    ``z_map`` should already carry the camera's ``heights`` scale (:func:`height_scales`), so the
    two agree on the whole people.  A box shorter than its person (occluded, cut by the image
    edge, a detector clipping the feet) only ever reads too far, so the rule keeps the geometry
    where the box is whole and the depth map's order where it is not; a missing height depth
    falls back to the map.
    """
    z_map, z_height = np.asarray(z_map, dtype=np.float64), np.asarray(z_height, dtype=np.float64)
    use_height = np.isfinite(z_height) & ~(z_height > (1.0 + tolerance) * z_map)
    return np.where(use_height, z_height, z_map)


def height_scales(truth: PeopleTruth, z_est: np.ndarray, person_height_m: float = PERSON_HEIGHT_M) -> np.ndarray:
    """(N,) the ``heights`` alignment: per camera the median of ``z_height / z_est`` over its whole people.

    Whole: the box is not cut by the image edge, and ``visible >= HEIGHTS_MIN_VISIBLE`` where known.
    Uses no ground truth.  A camera without a whole person falls back to all its people.
    """
    z_h = height_depths(truth, person_height_m)
    scale = np.full(len(z_est), np.nan)
    ok = np.isfinite(z_est) & (z_est > 0) & np.isfinite(z_h)
    whole = whole_people(truth.cut, truth.visible)
    for cam in np.unique(truth.camera):
        sel = (truth.camera == cam) & ok
        use = sel & whole if (sel & whole).any() else sel
        r = z_h[use] / z_est[use]
        scale[truth.camera == cam] = float(np.median(r)) if r.size else np.nan
    return scale


def camera_scales(truth: PeopleTruth, z_est: np.ndarray) -> np.ndarray:
    """(N,) the ``camera`` alignment: per camera the median of ``z_true / z_est`` over its people."""
    scale = np.full(len(z_est), np.nan)
    ok = np.isfinite(z_est) & (z_est > 0)
    for cam in np.unique(truth.camera):
        sel = truth.camera == cam
        r = truth.z[sel & ok] / z_est[sel & ok]
        scale[sel] = float(np.median(r)) if r.size else np.nan
    return scale


def people_frame_scales(truth: PeopleTruth, z_est: np.ndarray) -> dict[int, float]:
    """Per frame, the median of ``z_true / z_est`` over its people (the ``frame`` alignment without depth)."""
    out = {}
    ok = np.isfinite(z_est) & (z_est > 0)
    for f in np.unique(truth.frame):
        sel = (truth.frame == f) & ok
        if sel.any():
            out[int(f)] = float(np.median(truth.z[sel] / z_est[sel]))
    return out


def scales_for(truth: PeopleTruth, z_est: np.ndarray, align: str,
               frame_scales: Mapping[int, float] | None = None,
               person_height_m: float = PERSON_HEIGHT_M) -> np.ndarray:
    """(N,) scale of every person's depth under ``align`` (:data:`ALIGNMENTS`)."""
    if align == "metric":
        return np.ones(len(z_est))
    if align == "heights":
        return height_scales(truth, z_est, person_height_m)
    if align == "camera":
        return camera_scales(truth, z_est)
    if align == "frame":
        fs = dict(people_frame_scales(truth, z_est))
        fs.update(frame_scales or {})
        return np.asarray([fs.get(int(f), np.nan) for f in truth.frame], dtype=np.float64)
    raise ValueError(f"alignment {align!r}: one of {', '.join(ALIGNMENTS)}")


def person_errors(truth: PeopleTruth, z_est: np.ndarray) -> dict[str, np.ndarray]:
    """Per-person errors of estimated depths ``z_est`` (N,): ``depth_rel``, ``error_3d_m``, ``ground_error_m``.

    NaN where a person has no estimate (or no ground truth for the ground error).
    """
    z = np.asarray(z_est, dtype=np.float64)
    X = truth.rays * z[:, None]
    out = {"z_est": z, "depth_rel": np.abs(z - truth.z) / truth.z,
           "error_3d_m": np.linalg.norm(X - truth.centre, axis=1)}
    ground = np.full(len(z), np.nan)
    for f in np.unique(truth.frame):
        T = truth.pose[int(f)]
        if T is None:
            continue
        sel = truth.frame == f
        world = X[sel] @ T[:3, :3].T + T[:3, 3]
        ground[sel] = np.linalg.norm(world[:, :2] - truth.ground[sel], axis=1)
    out["ground_error_m"] = ground
    return out


def spearman(a: np.ndarray, b: np.ndarray) -> float:
    """Spearman's rank correlation of two (N,) arrays (average ranks for ties); NaN for N < 3."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    if len(a) < 3:
        return math.nan

    def ranks(x: np.ndarray) -> np.ndarray:
        order = np.argsort(x, kind="mergesort")
        r = np.empty(len(x))
        r[order] = np.arange(len(x), dtype=np.float64)
        _, inv, counts = np.unique(x, return_inverse=True, return_counts=True)
        sums = np.bincount(inv, weights=r)
        return sums[inv] / counts[inv]

    ra, rb = ranks(a), ranks(b)
    ra, rb = ra - ra.mean(), rb - rb.mean()
    den = math.sqrt(float((ra * ra).sum() * (rb * rb).sum()))
    return float((ra * rb).sum() / den) if den > 0 else math.nan
