"""Crowd placement: N people on walkable ground, never interpenetrating.

People are placed as discs of their own footprint radius (measured on their
posed mesh) on an occupancy grid: the grid holds the distance to the nearest
obstacle (prop footprints, area outside the walkable polygons), and a spatial
hash keeps every pair of people at least ``r_i + r_j + margin`` apart.

Three groups make the crowd look like a festival entrance rather than noise:
queues in lanes in front of gates, dense clusters (in front of the stage and
stalls, or friends standing together) and sparse walkers.  A share of the
clusters can be *packed*: filled front to back against the stage (or a stall),
as tight as the footprints allow (about 2 people per square metre).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Sequence

import numpy as np
from scipy import ndimage

from synthgen.errors import UsageError
from synthgen.core.polygons import points_in_polygon, polygon_area

if TYPE_CHECKING:
    from synthgen.scene.schema import Goal

CELL = 0.1          # occupancy grid resolution, metres
MARGIN = 0.04       # minimum clearance between two people's footprints, metres


class PlacementError(UsageError):
    """The walkable area cannot hold the requested crowd."""


@dataclass
class Slot:
    """Where one person stands.

    Attributes
    ----------
    position : (2,) float64
        World xy of the centre between the feet, metres.
    heading : float
        Facing direction, radians CCW from +x.
    group : str
        ``"queue"``, ``"cluster"`` or ``"sparse"``.
    """

    position: np.ndarray
    heading: float
    group: str


class FreeSpace:
    """Occupancy of the ground: walkable polygons minus prop footprints, plus placed people."""

    def __init__(self, walkable: list[np.ndarray], footprints: list[np.ndarray], extent: tuple[float, float]):
        half = np.asarray(extent, dtype=float) / 2.0
        self.origin = -half
        self.shape = tuple(int(np.ceil(2 * h / CELL)) for h in half)   # (nx, ny)
        xs = self.origin[0] + (np.arange(self.shape[0]) + 0.5) * CELL
        ys = self.origin[1] + (np.arange(self.shape[1]) + 0.5) * CELL
        free = np.zeros(self.shape, dtype=bool)
        for poly in walkable:
            free |= self._rasterize(poly, xs, ys)
        for poly in footprints:
            free &= ~self._rasterize(poly, xs, ys)
        self.walkable = walkable
        # distance (m) from each free cell to the nearest blocked cell
        self.clearance = ndimage.distance_transform_edt(free) * CELL
        self.positions: list[np.ndarray] = []
        self.radii: list[float] = []
        self._hash: dict[tuple[int, int], list[int]] = {}
        self._free_cells: np.ndarray | None = None

    @staticmethod
    def _rasterize(poly: np.ndarray, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
        poly = np.asarray(poly, dtype=float)
        out = np.zeros((len(xs), len(ys)), dtype=bool)
        lo, hi = poly.min(axis=0), poly.max(axis=0)
        ix = np.nonzero((xs >= lo[0]) & (xs <= hi[0]))[0]
        iy = np.nonzero((ys >= lo[1]) & (ys <= hi[1]))[0]
        if len(ix) == 0 or len(iy) == 0:
            return out
        gx, gy = np.meshgrid(xs[ix], ys[iy], indexing="ij")
        inside = points_in_polygon(np.stack([gx.ravel(), gy.ravel()], axis=1), poly).reshape(gx.shape)
        out[np.ix_(ix, iy)] = inside
        return out

    @property
    def area(self) -> float:
        """Free walkable area, square metres."""
        return float(np.count_nonzero(self.clearance > 0)) * CELL * CELL

    def fits(self, p: np.ndarray, r: float) -> bool:
        """Whether a disc of radius ``r`` at ``p`` is on free ground and clear of everyone placed."""
        i = int((p[0] - self.origin[0]) / CELL)
        j = int((p[1] - self.origin[1]) / CELL)
        if not (0 <= i < self.shape[0] and 0 <= j < self.shape[1]):
            return False
        # the centre must be walkable; the body may overhang the walkable edge
        # but never a prop: clearance counts from both, so require only a little
        if self.clearance[i, j] < min(r, 0.15) + CELL:
            return False
        ci, cj = int(np.floor(p[0])), int(np.floor(p[1]))
        for di in (-2, -1, 0, 1, 2):
            for dj in (-2, -1, 0, 1, 2):
                for k in self._hash.get((ci + di, cj + dj), ()):
                    if np.hypot(*(self.positions[k] - p)) < r + self.radii[k] + MARGIN:
                        return False
        return True

    def add(self, p: np.ndarray, r: float) -> None:
        self._hash.setdefault((int(np.floor(p[0])), int(np.floor(p[1]))), []).append(len(self.positions))
        self.positions.append(np.asarray(p, dtype=float))
        self.radii.append(float(r))

    def sample_free(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """(n, 2) uniform points on free cells."""
        if self._free_cells is None:   # the clearance never changes: find the free cells once
            self._free_cells = np.argwhere(self.clearance > CELL)
        cells = self._free_cells
        pick = cells[rng.integers(0, len(cells), size=n)]
        return self.origin + (pick + rng.uniform(0, 1, size=(n, 2))) * CELL


def place_crowd(radii: np.ndarray, free: FreeSpace, goals: "Sequence[Goal]", rng: np.random.Generator,
                queue_fraction: float = 0.25, cluster_fraction: float = 0.45,
                packed_fraction: float = 0.0) -> list[Slot]:
    """Place one person per entry of ``radii`` (footprint radii, metres).

    ``packed_fraction`` of the people (taken from the cluster share, group ``cluster``)
    pack the front of a stage (or, without one, a stall): see :func:`_place_packed`.
    With ``packed_fraction = 0`` the random draws are those of earlier versions.

    Raises :class:`PlacementError` if the area cannot hold them.  Every
    returned slot satisfies ``|p_i - p_j| >= r_i + r_j + MARGIN``.
    """
    n = len(radii)
    # random placement jams at ~55% area coverage (random sequential adsorption): refuse at once
    covered = float(np.sum(np.pi * (np.asarray(radii) + MARGIN / 2) ** 2))
    if covered > 0.55 * free.area:
        raise PlacementError(f"{n} people need about {covered / 0.55:.0f} m^2 of free ground; "
                             f"the walkable area has {free.area:.0f} m^2, too small for this crowd")
    slots: list[Slot | None] = [None] * n
    order = rng.permutation(n)
    n_queue = int(round(n * queue_fraction)) if any(g.kind == "gate" for g in goals) else 0
    n_cluster = int(round(n * cluster_fraction))
    queue_ids, cluster_ids = order[:n_queue], order[n_queue:n_queue + n_cluster]
    rest = list(order[n_queue + n_cluster:])

    rest += _place_queues(queue_ids, radii, free, goals, rng, slots)
    n_packed = min(len(cluster_ids), int(round(n * packed_fraction)))
    if n_packed:
        packed_ids, cluster_ids = cluster_ids[:n_packed], cluster_ids[n_packed:]
        cluster_ids = np.concatenate([cluster_ids, _place_packed(packed_ids, radii, free, goals, rng, slots)
                                      ]).astype(int)
    rest += _place_clusters(cluster_ids, radii, free, goals, rng, slots)
    failed = _place_sparse(rest, radii, free, goals, rng, slots)
    if failed:
        raise PlacementError(
            f"placed {n - len(failed)} of {n} people: the walkable area ({free.area:.0f} m^2) is too small "
            f"for this crowd")
    return slots  # type: ignore[return-value]


def _facing(src: np.ndarray, dst: np.ndarray) -> float:
    d = np.asarray(dst, dtype=float) - src
    return float(np.arctan2(d[1], d[0]))


def _place_queues(ids, radii, free, goals, rng, slots) -> list[int]:
    gates = [g for g in goals if g.kind == "gate"]
    lanes = []
    for gate in gates:
        pos = np.asarray(gate.position, dtype=float)
        ang = np.radians(gate.queue_direction_deg)
        away = np.array([np.cos(ang), np.sin(ang)])
        side = np.array([-away[1], away[0]])
        n_lanes = int(gate.lanes)
        spacing = float(gate.lane_spacing)
        for k in range(n_lanes):
            offset = (k - (n_lanes - 1) / 2.0) * spacing
            lanes.append({"head": pos + side * offset + away * 1.0, "away": away, "side": side, "dist": 0.0,
                          "target": pos + side * offset})
    leftover = []
    for pid in ids:
        r = radii[pid]
        placed = False
        for lane in rng.permutation(len(lanes)) if lanes else []:
            lane = lanes[lane]
            for _ in range(6):
                gap = r + rng.uniform(0.05, 0.35)
                d = lane["dist"] + gap
                p = lane["head"] + lane["away"] * d + lane["side"] * rng.normal(0, 0.12)
                if free.fits(p, r):
                    free.add(p, r)
                    lane["dist"] = d + r
                    slots[pid] = Slot(p, _facing(p, lane["target"]) + rng.normal(0, 0.15), "queue")
                    placed = True
                    break
                lane["dist"] += 0.3
            if placed:
                break
        if not placed:
            leftover.append(pid)
    return leftover


def _place_clusters(ids, radii, free, goals, rng, slots) -> list[int]:
    if len(ids) == 0:
        return []
    attractors = [g for g in goals if g.kind in ("stage", "stall")]
    n_clusters = max(1, int(np.ceil(len(ids) / rng.uniform(6, 25))))
    centres, focus, sigmas = [], [], []
    for _ in range(n_clusters):
        if attractors and rng.uniform() < 0.6:
            goal = attractors[rng.integers(len(attractors))]
            g = np.asarray(goal.position, dtype=float)
            cand = free.sample_free(rng, 64)
            d = np.hypot(*(cand - g).T)
            c = cand[np.argmin(np.abs(d - rng.uniform(3, 12)))]
            centres.append(c)
            focus.append(g)
        else:
            c = free.sample_free(rng, 1)[0]
            centres.append(c)
            focus.append(None)
        sigmas.append(rng.uniform(1.0, 3.0))
    leftover = []
    for i, pid in enumerate(ids):
        k = i % n_clusters
        r = radii[pid]
        placed = False
        for attempt in range(40):
            spread = sigmas[k] * (1.0 + attempt / 10.0)
            p = centres[k] + rng.normal(0, spread, size=2)
            if free.fits(p, r):
                free.add(p, r)
                target = focus[k] if focus[k] is not None else centres[k] + rng.normal(0, 0.5, 2)
                heading = _facing(p, target) if np.hypot(*(target - p)) > 0.3 else rng.uniform(-np.pi, np.pi)
                slots[pid] = Slot(p, heading + rng.normal(0, 0.35), "cluster")
                placed = True
                break
        if not placed:
            leftover.append(pid)
    return leftover


def _place_packed(ids, radii, free, goals, rng, slots) -> list[int]:
    """Fill the ground in front of one stage (else stall) goal front to back, facing it.

    The audience extends from the goal along its ``queue_direction_deg``; candidate spots
    on a jittered 0.3 m lattice of free ground on that side are tried in order of an
    elliptical distance (twice as wide as deep) plus noise, each person taking the first
    spot that fits.  Returns the ids that found no spot (they join the ordinary clusters).
    """
    goals_ = [g for g in goals if g.kind == "stage"] or [g for g in goals if g.kind == "stall"]
    if len(ids) == 0 or not goals_:
        return list(ids)
    goal = goals_[int(rng.integers(len(goals_)))]
    g = np.asarray(goal.position, dtype=float)
    ang = np.radians(goal.queue_direction_deg)
    away = np.array([np.cos(ang), np.sin(ang)])
    side = np.array([-away[1], away[0]])
    cells = np.argwhere(free.clearance[::3, ::3] > CELL) * 3
    pts = free.origin + (cells + 0.5) * CELL + rng.uniform(-0.12, 0.12, (len(cells), 2))
    rel = pts - g
    along, lateral = rel @ away, rel @ side
    ahead = along > 0.3
    pts, along, lateral = pts[ahead], along[ahead], lateral[ahead]
    order = np.argsort(np.hypot(along, 0.5 * lateral) + rng.uniform(0.0, 1.0, len(pts)))
    pts = pts[order]
    tried = np.zeros(len(pts), dtype=bool)
    start, leftover = 0, []
    for pid in ids:
        r = radii[pid]
        placed = False
        k = start
        while k < len(pts) and k < start + 4000:
            if not tried[k]:
                if free.fits(pts[k], r):
                    free.add(pts[k], r)
                    tried[k] = True
                    slots[pid] = Slot(pts[k].copy(), _facing(pts[k], g) + rng.normal(0, 0.3), "cluster")
                    placed = True
                    break
                tried[k] = True
            k += 1
        while start < len(pts) and tried[start]:
            start += 1
        if not placed:
            leftover.append(pid)
    return leftover


def _place_sparse(ids, radii, free, goals, rng, slots) -> list[int]:
    failed = []
    targets = [np.asarray(g.position, dtype=float) for g in goals]
    misses = 0
    for k, pid in enumerate(ids):
        if misses >= 25:   # 25 people in a row found no room: the area is full, stop trying
            return failed + list(ids[k:])
        r = radii[pid]
        placed = False
        for _ in range(8):
            cands = free.sample_free(rng, 32)
            for p in cands:
                if free.fits(p, r):
                    free.add(p, r)
                    if targets and rng.uniform() < 0.7:
                        heading = _facing(p, targets[rng.integers(len(targets))]) + rng.normal(0, 0.3)
                    else:
                        heading = rng.uniform(-np.pi, np.pi)
                    slots[pid] = Slot(p, float(heading), "sparse")
                    placed = True
                    break
            if placed:
                break
        if placed:
            misses = 0
        else:
            failed.append(pid)
            misses += 1
    return failed


def walkable_area(walkable: list[np.ndarray]) -> float:
    """Total area of the walkable polygons (m^2), ignoring props."""
    return float(sum(polygon_area(p) for p in walkable))
