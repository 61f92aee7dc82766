"""Procedural festival / urban props built from numpy + trimesh primitives.

No downloaded assets: every prop is assembled from boxes, open tubes, lathed
surfaces, thin slabs and displaced icospheres with per-vertex sRGB colours,
sized like the real thing (Heras fence panels, bike-rack barriers, marquees,
food trucks, truss stages, street lamps, ...).

Conventions
-----------
* World metres, z up, ground at z = 0.  Props stand on the ground.
* Point props are modelled in a local frame whose origin is the centre of the
  footprint on the ground; the *front* (open side of a tent, counter of a
  stall, audience side of a stage, arm of a lamp post) faces local ``-y``.
  ``yaw_deg`` rotates the local frame counter-clockwise about +z, so the
  front faces world direction ``yaw_deg + 270``.
* The gate's local ``+y`` points *into* the venue; its queue lanes extend
  along local ``-y`` (world direction ``yaw_deg + 270``), matching a
  ``[[goals]]`` entry with ``queue_direction_deg = yaw_deg + 270``.
* Segment props (``crowd_barrier``, ``fence``) run along ``start``→``end``
  (or the polyline ``points``).
* Indoor props (:data:`INDOOR_KINDS`: ``room`` and furniture) are point
  props too.  Furniture that stands against a wall has its back at local
  ``+y`` (so ``yaw_deg = 0`` puts the back on a wall at larger world y).  A
  ``room`` is a closed box whose interior ``size`` is centred on
  ``position``; the floor is the ground, its footprints are the wall strips
  only, and its ceiling lights (like the floor lamp's) are on day and night
  (``night_only = False``).  A ``rug`` has no footprint.

Every prop's pieces are merged into one mesh per (semantic, material) with
:func:`synthgen.core.geometry.concatenate`, so a prop has only a handful of parts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import trimesh

from synthgen.core.labels import CLASS_NAMES
from synthgen.core.geometry import MATERIALS, LightSpec, MeshPart, color_mesh, concatenate

__all__ = [
    "PROP_KINDS",
    "POINT_KINDS",
    "INDOOR_KINDS",
    "SEGMENT_KINDS",
    "PropGeometry",
    "build_prop",
    "scatter_specs",
    "polygon_area",
    "point_in_polygon",
    "polygons_intersect",
]


@dataclass
class PropGeometry:
    """A placed prop.

    Attributes
    ----------
    parts : list of MeshPart
        Geometry in world coordinates (already placed), one part per
        (semantic, material).
    lights : list of LightSpec
        Lights in world coordinates.
    footprints : list of (K, 2) float arrays
        Convex, counter-clockwise polygons in world xy that people must not
        stand in.
    height : float
        Top of the prop above the ground in metres.
    """

    parts: list[MeshPart]
    lights: list[LightSpec] = field(default_factory=list)
    footprints: list[np.ndarray] = field(default_factory=list)
    height: float = 0.0

    @property
    def triangle_count(self) -> int:
        return int(sum(len(p.mesh.faces) for p in self.parts))


SEGMENT_KINDS: tuple[str, ...] = ("crowd_barrier", "fence")
POINT_KINDS: tuple[str, ...] = (
    "gate",
    "tent",
    "food_stall",
    "stage",
    "lamp_post",
    "tree",
    "building",
    "bin",
    "bench",
    "portable_toilet",
    "flag",
    # indoor (see the "indoor props" section)
    "room",
    "table",
    "chair",
    "sofa",
    "bed",
    "shelf",
    "cabinet",
    "desk",
    "floor_lamp",
    "rug",
    "tv",
    "plant",
)
PROP_KINDS: tuple[str, ...] = SEGMENT_KINDS + POINT_KINDS

# --------------------------------------------------------------------------
# palettes (sRGB 0-1)
# --------------------------------------------------------------------------
_GALVANISED = (0.64, 0.66, 0.68)
_CONCRETE = (0.56, 0.55, 0.52)
_CANVAS_WHITE = (0.92, 0.92, 0.90)
_STRIPES = ((0.78, 0.12, 0.12), (0.12, 0.28, 0.66), (0.10, 0.45, 0.22), (0.95, 0.62, 0.08), (0.20, 0.20, 0.22))
_BANNERS = ((0.85, 0.16, 0.38), (0.10, 0.36, 0.72), (0.98, 0.72, 0.10), (0.15, 0.55, 0.45), (0.45, 0.18, 0.62), (0.92, 0.42, 0.10))
_BODY = ((0.85, 0.20, 0.15), (0.95, 0.80, 0.20), (0.20, 0.45, 0.75), (0.92, 0.92, 0.90), (0.18, 0.50, 0.35), (0.30, 0.30, 0.32), (0.55, 0.35, 0.20))
_WALLS = ((0.78, 0.74, 0.66), (0.68, 0.52, 0.42), (0.82, 0.80, 0.76), (0.55, 0.56, 0.58), (0.72, 0.62, 0.48), (0.60, 0.40, 0.32), (0.88, 0.84, 0.72))
_GREENS = ((0.20, 0.36, 0.14), (0.26, 0.42, 0.16), (0.16, 0.30, 0.12), (0.30, 0.40, 0.18), (0.22, 0.33, 0.20))
_TOILETS = ((0.12, 0.32, 0.68), (0.15, 0.50, 0.25), (0.90, 0.50, 0.10), (0.45, 0.47, 0.50))
_WOOD = (0.55, 0.38, 0.22)
_DARK_METAL = (0.16, 0.17, 0.18)
_WARM_LIGHT = np.array([1.0, 0.78, 0.52])


# --------------------------------------------------------------------------
# mesh helpers (all return trimesh.Trimesh, process=False)
# --------------------------------------------------------------------------
def _mesh(vertices, faces) -> trimesh.Trimesh:
    return trimesh.Trimesh(np.asarray(vertices, dtype=np.float64), np.asarray(faces, dtype=np.int64), process=False)


def _box(extents, center=(0.0, 0.0, 0.0), yaw: float = 0.0) -> trimesh.Trimesh:
    """Axis-aligned (optionally yawed) box with ``extents`` centred at ``center``."""
    m = np.eye(4)
    if yaw:
        c, s = math.cos(yaw), math.sin(yaw)
        m[:2, :2] = [[c, -s], [s, c]]
    m[:3, 3] = center
    box = trimesh.creation.box(extents=extents, transform=m)
    return _mesh(box.vertices, box.faces)


def _slab(corners, thickness: float = 0.02) -> trimesh.Trimesh:
    """A closed thin plate from a planar convex polygon ``corners`` (K, 3)."""
    p = np.asarray(corners, dtype=np.float64)
    k = len(p)
    n = np.cross(p[1] - p[0], p[2] - p[0])
    if np.linalg.norm(n) < 1e-12:
        n = np.cross(p[2] - p[0], p[k - 1] - p[0])
    n = n / np.linalg.norm(n)
    top, bot = p + n * thickness / 2, p - n * thickness / 2
    faces = []
    for i in range(1, k - 1):
        faces.append([0, i, i + 1])
        faces.append([k, k + i + 1, k + i])
    for i in range(k):
        j = (i + 1) % k
        faces.append([k + i, k + j, j])
        faces.append([k + i, j, i])
    return _mesh(np.vstack([top, bot]), faces)


def _quad_slab(origin, u, v, thickness: float = 0.02) -> trimesh.Trimesh:
    """Slab over the parallelogram ``origin + [0,1]u + [0,1]v``."""
    o, u, v = (np.asarray(a, dtype=float) for a in (origin, u, v))
    return _slab([o, o + u, o + u + v, o + v], thickness)


def _frame(axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    a = axis / np.linalg.norm(axis)
    ref = np.array([0.0, 0.0, 1.0]) if abs(a[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    u = np.cross(a, ref)
    u /= np.linalg.norm(u)
    return u, np.cross(a, u)


def _tube(p0, p1, r0: float, r1: float | None = None, sides: int = 6, caps: bool = False) -> trimesh.Trimesh:
    """Tube (optionally tapered) from ``p0`` to ``p1``; open ends unless ``caps``."""
    p0, p1 = np.asarray(p0, dtype=float), np.asarray(p1, dtype=float)
    r1 = r0 if r1 is None else r1
    u, v = _frame(p1 - p0)
    ang = np.arange(sides) * (2 * np.pi / sides)
    ring = np.cos(ang)[:, None] * u + np.sin(ang)[:, None] * v
    verts = [p0 + r0 * ring, p1 + r1 * ring]
    faces = []
    for i in range(sides):
        j = (i + 1) % sides
        faces += [[i, j, sides + j], [i, sides + j, sides + i]]
    verts = np.vstack(verts)
    if caps:
        c0, c1 = len(verts), len(verts) + 1
        verts = np.vstack([verts, p0, p1])
        for i in range(sides):
            j = (i + 1) % sides
            faces += [[c0, j, i], [c1, sides + i, sides + j]]
    return _mesh(verts, faces)


def _lathe(radii, heights, sections: int = 12, center=(0.0, 0.0), cap_bottom=True, cap_top=True,
           jitter: float = 0.0, rng: np.random.Generator | None = None) -> trimesh.Trimesh:
    """Surface of revolution about +z through ``center`` from a (r, z) profile."""
    r = np.asarray(radii, dtype=float)
    z = np.asarray(heights, dtype=float)
    m = len(r)
    ang = np.arange(sections) * (2 * np.pi / sections)
    rr = np.repeat(r[:, None], sections, axis=1)
    if jitter and rng is not None:
        rr = rr * (1.0 + jitter * rng.uniform(-1, 1, size=rr.shape))
    xs = center[0] + rr * np.cos(ang)[None, :]
    ys = center[1] + rr * np.sin(ang)[None, :]
    zs = np.repeat(z[:, None], sections, axis=1)
    verts = np.stack([xs, ys, zs], axis=-1).reshape(-1, 3)
    faces = []
    for i in range(m - 1):
        for a in range(sections):
            b = (a + 1) % sections
            ia, ib, ja, jb = i * sections + a, i * sections + b, (i + 1) * sections + a, (i + 1) * sections + b
            faces += [[ia, ib, jb], [ia, jb, ja]]
    extra = []
    if cap_bottom and r[0] > 0:
        c = len(verts) + len(extra)
        extra.append([center[0], center[1], z[0]])
        faces += [[c, (a + 1) % sections, a] for a in range(sections)]
    if cap_top and r[-1] > 0:
        c = len(verts) + len(extra)
        extra.append([center[0], center[1], z[-1]])
        base = (m - 1) * sections
        faces += [[c, base + a, base + (a + 1) % sections] for a in range(sections)]
    if extra:
        verts = np.vstack([verts, np.asarray(extra)])
    return _mesh(verts, faces)


def _colored(mesh: trimesh.Trimesh, rgb) -> trimesh.Trimesh:
    return color_mesh(mesh, rgb)


def _vertex_colored(mesh: trimesh.Trimesh, rgb_per_vertex: np.ndarray) -> trimesh.Trimesh:
    rgba = np.empty((len(mesh.vertices), 4), dtype=np.uint8)
    rgba[:, :3] = np.clip(np.round(np.asarray(rgb_per_vertex, dtype=float) * 255.0), 0, 255)
    rgba[:, 3] = 255
    mesh.visual = trimesh.visual.ColorVisuals(mesh, vertex_colors=rgba)
    return mesh


def _shade(rgb, f: float) -> tuple[float, float, float]:
    return tuple(float(np.clip(c * f, 0.0, 1.0)) for c in rgb)


class _Builder:
    """Collects coloured meshes grouped by (semantic, material)."""

    def __init__(self) -> None:
        self.groups: dict[tuple[str, str], list[trimesh.Trimesh]] = {}

    def add(self, mesh: trimesh.Trimesh, rgb, semantic: str, material: str = "matte") -> None:
        if rgb is not None:
            color_mesh(mesh, rgb)
        self.groups.setdefault((semantic, material), []).append(mesh)

    def extend(self, other: "_Builder", matrices: list[np.ndarray] | None = None) -> None:
        """Add every group of ``other``, optionally instanced by 4x4 ``matrices``."""
        for key, meshes in other.groups.items():
            merged = concatenate(meshes)
            if matrices is None:
                self.groups.setdefault(key, []).append(merged)
            else:
                self.groups.setdefault(key, []).append(_instances(merged, matrices))

    def parts(self, matrix: np.ndarray | None = None) -> list[MeshPart]:
        out = []
        for (semantic, material), meshes in self.groups.items():
            mesh = concatenate(meshes)
            if matrix is not None:
                _transform_inplace(mesh, matrix)
            out.append(MeshPart(mesh, semantic, material))
        return out


def _transform_inplace(mesh: trimesh.Trimesh, matrix: np.ndarray) -> None:
    colors = np.asarray(mesh.visual.vertex_colors, dtype=np.uint8).copy()
    v = np.asarray(mesh.vertices)
    mesh.vertices = v @ matrix[:3, :3].T + matrix[:3, 3]
    mesh.visual = trimesh.visual.ColorVisuals(mesh, vertex_colors=colors)


def _instances(mesh: trimesh.Trimesh, matrices: list[np.ndarray]) -> trimesh.Trimesh:
    """Concatenate copies of ``mesh`` moved by each 4x4 of ``matrices``."""
    v = np.asarray(mesh.vertices)
    f = np.asarray(mesh.faces)
    c = np.asarray(mesh.visual.vertex_colors, dtype=np.uint8)
    verts = [v @ m[:3, :3].T + m[:3, 3] for m in matrices]
    faces = [f + i * len(v) for i in range(len(matrices))]
    out = _mesh(np.concatenate(verts), np.concatenate(faces))
    out.visual = trimesh.visual.ColorVisuals(out, vertex_colors=np.tile(c, (len(matrices), 1)))
    return out


def _placement(x: float, y: float, yaw_rad: float, z: float = 0.0) -> np.ndarray:
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    m = np.eye(4)
    m[:2, :2] = [[c, -s], [s, c]]
    m[:3, 3] = [x, y, z]
    return m


def _rect(x0: float, y0: float, x1: float, y1: float) -> np.ndarray:
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=float)


def _ccw(poly: np.ndarray) -> np.ndarray:
    poly = np.asarray(poly, dtype=float)
    return poly[::-1].copy() if polygon_area(poly, signed=True) < 0 else poly


def _segment_rect(p0, p1, half_width: float, extend: float) -> np.ndarray:
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    d = (p1 - p0) / np.linalg.norm(p1 - p0)
    n = np.array([-d[1], d[0]])
    a, b = p0 - d * extend, p1 + d * extend
    return _ccw(np.array([a - n * half_width, b - n * half_width, b + n * half_width, a + n * half_width]))


# --------------------------------------------------------------------------
# polygon utilities (numpy only; also used by the tests / layout checks)
# --------------------------------------------------------------------------
def polygon_area(poly, signed: bool = False) -> float:
    """Shoelace area of a simple polygon ``(K, 2)``; positive when CCW if ``signed``."""
    p = np.asarray(poly, dtype=float)
    x, y = p[:, 0], p[:, 1]
    a = 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))
    return a if signed else abs(a)


def point_in_polygon(points, poly) -> np.ndarray:
    """Even-odd test of ``points`` (N, 2) against a simple polygon (K, 2)."""
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    p = np.asarray(poly, dtype=float)
    x, y = pts[:, 0:1], pts[:, 1:2]
    x0, y0 = p[:, 0][None, :], p[:, 1][None, :]
    x1, y1 = np.roll(p[:, 0], -1)[None, :], np.roll(p[:, 1], -1)[None, :]
    cond = (y0 > y) != (y1 > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        xint = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
    crosses = cond & (x < xint)
    return (np.count_nonzero(crosses, axis=1) % 2) == 1


def _segments_cross(a0, a1, b0, b1) -> bool:
    def orient(p, q, r):
        return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])

    d1, d2 = orient(b0, b1, a0), orient(b0, b1, a1)
    d3, d4 = orient(a0, a1, b0), orient(a0, a1, b1)
    return (d1 * d2 < 0) and (d3 * d4 < 0)


def polygons_intersect(a, b) -> bool:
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
        if np.any(point_in_polygon(probe, q)):
            return True
    return False


# --------------------------------------------------------------------------
# spec parsing
# --------------------------------------------------------------------------
def _ctx(spec: dict, index: int | None) -> str:
    kind = spec.get("kind", "?") if isinstance(spec, dict) else "?"
    if index is None and isinstance(spec, dict):
        index = spec.get("_index")
    return f"props[{index}] ({kind})" if index is not None else f"prop ({kind})"


def _num(value, ctx: str, key: str, lo: float | None = None, hi: float | None = None) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{ctx}: {key!r} must be a number, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{ctx}: {key!r} must be finite, got {value!r}")
    if lo is not None and v < lo:
        raise ValueError(f"{ctx}: {key!r} must be >= {lo}, got {v}")
    if hi is not None and v > hi:
        raise ValueError(f"{ctx}: {key!r} must be <= {hi}, got {v}")
    return v


def _get_num(spec, key, ctx, default=None, lo=None, hi=None) -> float:
    if key not in spec:
        if default is None:
            raise ValueError(f"{ctx}: missing required key {key!r}")
        return float(default)
    return _num(spec[key], ctx, key, lo, hi)


def _get_vec(spec, key, n, ctx, default=None, lo=None, hi=None) -> np.ndarray:
    if key not in spec:
        if default is None:
            raise ValueError(f"{ctx}: missing required key {key!r}")
        return np.asarray(default, dtype=float)
    val = spec[key]
    if not isinstance(val, (list, tuple, np.ndarray)) or len(val) != n:
        raise ValueError(f"{ctx}: {key!r} must be a list of {n} numbers, got {val!r}")
    return np.array([_num(v, ctx, key, lo, hi) for v in val], dtype=float)


def _get_color(spec, key, ctx, default):
    if key not in spec:
        return tuple(float(c) for c in default)
    return tuple(_get_vec(spec, key, 3, ctx, lo=0.0, hi=1.0))


def _pick(rng: np.random.Generator, seq):
    return seq[int(rng.integers(len(seq)))]


def _get_choice(spec, key, ctx, options, rng):
    if key in spec:
        if spec[key] not in options:
            raise ValueError(f"{ctx}: {key!r} must be one of {', '.join(map(str, options))}, got {spec[key]!r}")
        return spec[key]
    return _pick(rng, options)


# --------------------------------------------------------------------------
# truss
# --------------------------------------------------------------------------
def _box_truss(b: _Builder, p0, p1, size: float = 0.3, rgb=(0.72, 0.73, 0.75), semantic="pole",
               chord_r: float = 0.025, lace_r: float = 0.01, sides: int = 5) -> None:
    """Square aluminium box truss from ``p0`` to ``p1`` (chords + zig-zag lacing)."""
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    axis = p1 - p0
    length = float(np.linalg.norm(axis))
    u, v = _frame(axis)
    h = size / 2
    offs = [(u + v) * h, (u - v) * h, (-u - v) * h, (-u + v) * h]
    meshes = [_tube(p0 + o, p1 + o, chord_r, sides=sides) for o in offs]
    nseg = max(1, int(round(length / size)))
    inset = axis / length * 0.03  # keep the lacing inside the chords' span
    q0 = p0 + inset
    step = (axis - 2 * inset) / nseg
    for f in range(4):
        oa, ob = offs[f], offs[(f + 1) % 4]
        for k in range(nseg):
            s, e = (oa, ob) if k % 2 == 0 else (ob, oa)
            meshes.append(_tube(q0 + step * k + s, q0 + step * (k + 1) + e, lace_r, sides=3))
    b.add(concatenate([_colored(m, rgb) for m in meshes]), None, semantic, "metal")


# --------------------------------------------------------------------------
# segment props
# --------------------------------------------------------------------------
def _segment_points(spec: dict, ctx: str) -> np.ndarray:
    if "points" in spec:
        pts = spec["points"]
        if not isinstance(pts, (list, tuple)) or len(pts) < 2:
            raise ValueError(f"{ctx}: 'points' must be a list of at least 2 [x, y] points")
        out = []
        for i, p in enumerate(pts):
            if not isinstance(p, (list, tuple)) or len(p) != 2:
                raise ValueError(f"{ctx}: points[{i}] must be [x, y], got {p!r}")
            out.append([_num(p[0], ctx, f"points[{i}]"), _num(p[1], ctx, f"points[{i}]")])
        pts = np.asarray(out)
    else:
        for key in ("start", "end"):
            if key not in spec:
                raise ValueError(f"{ctx}: missing required key {key!r} (or a 'points' polyline)")
        pts = np.vstack([_get_vec(spec, "start", 2, ctx), _get_vec(spec, "end", 2, ctx)])
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    if np.any(seg < 0.3):
        raise ValueError(f"{ctx}: segment shorter than 0.3 m (points {pts.tolist()})")
    return pts


def _barrier_panel(length: float, rgb) -> _Builder:
    """One bike-rack crowd barrier panel in panel-local coords (x along, 0..length)."""
    b = _Builder()
    ms = []
    x0, x1 = 0.08, length - 0.08
    top, bot = 1.08, 0.20
    ms.append(_tube((x0, 0, 0.03), (x0, 0, top), 0.019, sides=6))
    ms.append(_tube((x1, 0, 0.03), (x1, 0, top), 0.019, sides=6))
    ms.append(_tube((x0, 0, top), (x1, 0, top), 0.019, sides=6))
    ms.append(_tube((x0, 0, bot), (x1, 0, bot), 0.016, sides=6))
    nbar = max(2, int(round((x1 - x0) / 0.135)) - 1)
    for x in np.linspace(x0, x1, nbar + 2)[1:-1]:
        ms.append(_tube((x, 0, bot), (x, 0, top), 0.009, sides=3))
    # flat steel feet under both uprights + interlocking hooks
    for x in (x0, x1):
        ms.append(_box((0.05, 0.72, 0.012), (x, 0, 0.006)))
        ms.append(_tube((x, -0.34, 0.012), (x, 0, 0.12), 0.008, sides=4))
        ms.append(_tube((x, 0.34, 0.012), (x, 0, 0.12), 0.008, sides=4))
    ms.append(_box((0.08, 0.02, 0.03), (length - 0.02, 0, top - 0.05)))
    b.add(concatenate([_colored(m, rgb) for m in ms]), None, "fence", "metal")
    return b


def _heras_panel(length: float, rgb, scrim_rgb) -> _Builder:
    """One Heras mesh construction-fence panel (x along 0..length) with a concrete foot at x=0."""
    b = _Builder()
    ms = []
    x0, x1, z0, z1 = 0.04, length - 0.04, 0.10, 2.05
    for a, c in (((x0, 0, z0), (x0, 0, z1)), ((x1, 0, z0), (x1, 0, z1)), ((x0, 0, z1), (x1, 0, z1)), ((x0, 0, z0), (x1, 0, z0))):
        ms.append(_tube(a, c, 0.02, sides=6))
    for x in np.arange(x0 + 0.2, x1 - 0.05, 0.2):
        ms.append(_tube((x, 0, z0), (x, 0, z1), 0.0035, sides=3))
    for z in np.linspace(z0, z1, 9)[1:-1]:
        ms.append(_tube((x0, 0, z), (x1, 0, z), 0.0035, sides=3))
    # couplers at the joint
    for z in (0.35, 1.80):
        ms.append(_box((0.10, 0.07, 0.06), (0.0, 0.0, z)))
    b.add(concatenate([_colored(m, rgb) for m in ms]), None, "fence", "metal")
    foot = _box((0.70, 0.22, 0.14), (0.0, 0.0, 0.07))
    b.add(foot, _CONCRETE, "fence", "matte")
    if scrim_rgb is not None:
        scrim = _quad_slab((x0, 0.035, z0 + 0.05), (x1 - x0, 0, 0), (0, 0, z1 - z0 - 0.1), 0.006)
        b.add(scrim, scrim_rgb, "fence", "fabric")
    return b


def _segment_row(points: np.ndarray, panel_fn, pitch: float, half_width: float, end_extend: float,
                 final_foot: _Builder | None = None) -> tuple[_Builder, list[np.ndarray]]:
    """Lay panels along a polyline (in whatever frame ``points`` are given)."""
    out = _Builder()
    footprints = []
    for p0, p1 in zip(points[:-1], points[1:]):
        d = p1 - p0
        seg_len = float(np.linalg.norm(d))
        n = max(1, int(math.ceil(seg_len / pitch - 0.15)))
        plen = seg_len / n
        yaw = math.atan2(d[1], d[0])
        panel = panel_fn(plen)
        mats = [_placement(p0[0] + d[0] * k / n, p0[1] + d[1] * k / n, yaw) for k in range(n)]
        out.extend(panel, mats)
        if final_foot is not None:
            out.extend(final_foot, [_placement(p1[0], p1[1], yaw)])
        footprints.append(_segment_rect(p0, p1, half_width, end_extend))
    return out, footprints


def _build_crowd_barrier(spec, rng, ctx):
    pts = _segment_points(spec, ctx)
    rgb = _get_color(spec, "color", ctx, _GALVANISED)
    b, fps = _segment_row(pts, lambda L: _barrier_panel(L, rgb), 2.4, 0.40, 0.05)
    return b.parts(), [], fps


def _build_fence(spec, rng, ctx):
    pts = _segment_points(spec, ctx)
    rgb = _get_color(spec, "frame_color", ctx, _GALVANISED)
    scrim = spec.get("scrim", "color" in spec)
    if not isinstance(scrim, bool):
        raise ValueError(f"{ctx}: 'scrim' must be true or false, got {scrim!r}")
    scrim_rgb = _get_color(spec, "color", ctx, (0.12, 0.26, 0.17)) if scrim else None
    last_foot = _Builder()
    last_foot.add(_box((0.70, 0.22, 0.14), (0.0, 0.0, 0.07)), _CONCRETE, "fence", "matte")
    b, fps = _segment_row(pts, lambda L: _heras_panel(L, rgb, scrim_rgb), 3.5, 0.30, 0.40, last_foot)
    return b.parts(), [], fps


# --------------------------------------------------------------------------
# point props (local frame: origin at footprint centre, front towards -y)
# --------------------------------------------------------------------------
def _build_gate(spec, rng, ctx):
    width = _get_num(spec, "width", ctx, lo=1.0, hi=60.0)
    lanes = spec.get("lanes", 4)
    if isinstance(lanes, bool) or not isinstance(lanes, int) or not 1 <= lanes <= 20:
        raise ValueError(f"{ctx}: 'lanes' must be an integer in 1..20, got {lanes!r}")
    lane_length = _get_num(spec, "lane_length", ctx, 10.0, lo=0.0, hi=100.0)
    height = _get_num(spec, "height", ctx, 4.8, lo=2.5, hi=15.0)
    banner_rgb = _get_color(spec, "color", ctx, _pick(rng, _BANNERS))
    b = _Builder()
    fps = []
    ts = 0.3
    xt = width / 2 + ts / 2 + 0.05
    for sx in (-1, 1):
        _box_truss(b, (sx * xt, 0, 0.0), (sx * xt, 0, height), ts)
        b.add(_box((0.6, 0.6, 0.02), (sx * xt, 0, 0.01)), (0.35, 0.35, 0.37), "pole", "metal")
        # ballast block behind the tower
        b.add(_box((0.5, 0.5, 0.5), (sx * xt, 0.55, 0.25)), _CONCRETE, "pole", "matte")
        fps.append(_rect(sx * xt - 0.35, -0.35, sx * xt + 0.35, 0.85))
    ztop = height - ts / 2
    _box_truss(b, (-xt - ts / 2, 0, ztop), (xt + ts / 2, 0, ztop), ts)
    # banners on both faces of the top truss: main colour with a lighter print band
    bw, bh = 2 * xt + ts, 1.3
    light = _shade(banner_rgb, 1.0) if max(banner_rgb) > 0.9 else tuple(min(1.0, c * 0.4 + 0.6) for c in banner_rgb)
    for sy in (-1, 1):
        y = sy * (ts / 2 + 0.02)
        z0 = ztop + ts / 2 + 0.05 - bh
        b.add(_quad_slab((-bw / 2, y, z0), (bw, 0, 0), (0, 0, bh), 0.01), banner_rgb, "prop", "fabric")
        b.add(_quad_slab((-bw / 2 + 0.5, y + sy * 0.01, z0 + 0.35), (bw - 1.0, 0, 0), (0, 0, bh - 0.7), 0.004), light, "prop", "fabric")
    # queue-lane separators: barrier rows along -y at every lane boundary
    if lane_length > 0.3:
        barrier_rgb = _get_color(spec, "barrier_color", ctx, _GALVANISED)
        for i in range(lanes + 1):
            x = -width / 2 + i * width / lanes
            pts = np.array([[x, -0.45], [x, -0.45 - lane_length]])
            row, rfps = _segment_row(pts, lambda L: _barrier_panel(L, barrier_rgb), 2.4, 0.40, 0.05)
            b.extend(row)
            fps += rfps
        # ticket-scanner podiums at the lane heads, on the separator lines
        for i in range(1, lanes):
            x = -width / 2 + i * width / lanes
            b.add(_box((0.25, 0.25, 1.1), (x, -0.2, 0.55)), (0.2, 0.2, 0.22), "prop", "matte")
            b.add(_box((0.22, 0.05, 0.16), (x, -0.3, 1.05)), (0.1, 0.3, 0.5), "prop", "glossy")
            fps.append(_rect(x - 0.2, -0.45, x + 0.2, 0.0))
    return b, [], fps


def _build_tent(spec, rng, ctx):
    w, d, h = _get_vec(spec, "size", 3, ctx, default=(6.0, 4.0, 3.5), lo=1.0, hi=50.0)
    main = _get_color(spec, "color", ctx, _CANVAS_WHITE)
    striped = spec.get("striped", bool(rng.random() < 0.5))
    stripe = _get_color(spec, "stripe_color", ctx, _pick(rng, _STRIPES)) if striped else main
    roof = _get_choice(spec, "roof", ctx, ("gable", "pyramid"), rng) if "roof" in spec else ("pyramid" if max(w, d) <= 4.5 else "gable")
    eave = float(min(2.4, max(1.8, 0.62 * h)))
    if h < eave + 0.3:
        eave = max(1.2, h - 0.3)
    b = _Builder()
    col = lambda k: stripe if k % 2 else main  # noqa: E731
    t = 0.012
    # corner / side poles
    pole_rgb = (0.78, 0.79, 0.80)
    nx, ny = max(1, int(math.ceil(w / 3.0))), max(1, int(math.ceil(d / 3.0)))
    poles = set()
    for i in range(nx + 1):
        for yy in (-d / 2, d / 2):
            poles.add((round(-w / 2 + i * w / nx, 4), yy))
    for j in range(ny + 1):
        for xx in (-w / 2, w / 2):
            poles.add((xx, round(-d / 2 + j * d / ny, 4)))
    for (px, py) in sorted(poles):
        b.add(_tube((px, py, 0), (px, py, eave), 0.03, sides=6, caps=True), pole_rgb, "tent", "metal")
        b.add(_box((0.16, 0.16, 0.01), (px, py, 0.005)), pole_rgb, "tent", "metal")
    ov = 0.12  # roof overhang
    if roof == "gable":
        # ridge along y; two sloped planes striped from ridge to eave
        nstrip = max(2, int(round(d / 0.8)))
        ys = np.linspace(-d / 2 - ov, d / 2 + ov, nstrip + 1)
        for sx in (-1, 1):
            for k in range(nstrip):
                a = np.array([sx * (w / 2 + ov), ys[k], eave - 0.06])
                c = np.array([0.0, ys[k], h])
                corners = [a, a + [0, ys[k + 1] - ys[k], 0], c + [0, ys[k + 1] - ys[k], 0], c]
                b.add(_slab(corners, t), col(k), "tent", "fabric")
        for sy in (-1, 1):  # gable triangles
            y = sy * d / 2
            b.add(_slab([(-w / 2, y, eave), (w / 2, y, eave), (0.0, y, h - 0.02)], t), main, "tent", "fabric")
    else:
        apex = np.array([0.0, 0.0, h])
        cs = [(-w / 2 - ov, -d / 2 - ov), (w / 2 + ov, -d / 2 - ov), (w / 2 + ov, d / 2 + ov), (-w / 2 - ov, d / 2 + ov)]
        for k in range(4):
            (x0, y0), (x1, y1) = cs[k], cs[(k + 1) % 4]
            for s in range(2):  # two panels per side for stripes
                pa = np.array([x0 + (x1 - x0) * s / 2, y0 + (y1 - y0) * s / 2, eave - 0.06])
                pb = np.array([x0 + (x1 - x0) * (s + 1) / 2, y0 + (y1 - y0) * (s + 1) / 2, eave - 0.06])
                b.add(_slab([pa, pb, apex], t), col(s), "tent", "fabric")
        # valance all round
        for k in range(4):
            (x0, y0), (x1, y1) = cs[k], cs[(k + 1) % 4]
            b.add(_quad_slab((x0, y0, eave - 0.3), (x1 - x0, y1 - y0, 0), (0, 0, 0.25), t), stripe, "tent", "fabric")
    # walls: back and both sides (vertical stripes), open front with valance
    wall_top = eave - 0.02
    def wall(p0, p1):
        p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
        length = np.linalg.norm(p1 - p0)
        n = max(1, int(round(length / 0.8)))
        for k in range(n):
            a = p0 + (p1 - p0) * k / n
            e = (p1 - p0) / n
            b.add(_quad_slab((a[0], a[1], 0.0), (e[0], e[1], 0.0), (0, 0, wall_top), t), col(k), "tent", "fabric")
    walls = spec.get("walls", "back" if roof == "pyramid" else "three")
    if walls not in ("none", "back", "three"):
        raise ValueError(f"{ctx}: 'walls' must be 'none', 'back' or 'three', got {walls!r}")
    if walls in ("back", "three"):
        wall((-w / 2, d / 2, 0), (w / 2, d / 2, 0))
    if walls == "three":
        wall((-w / 2, -d / 2, 0), (-w / 2, d / 2, 0))
        wall((w / 2, d / 2, 0), (w / 2, -d / 2, 0))
    if roof == "gable":
        b.add(_quad_slab((-w / 2, -d / 2 - 0.02, eave - 0.35), (w, 0, 0), (0, 0, 0.35), t), stripe, "tent", "fabric")
    # a trestle table with a cloth inside (merch / info tent)
    tw = min(w - 0.6, 2.4)
    if tw > 0.8 and d > 1.6:
        cloth = _pick(rng, _BANNERS)
        b.add(_box((tw, 0.75, 0.76), (0, d / 2 - 0.9, 0.38)), cloth, "prop", "fabric")
        b.add(_box((0.5, 0.4, 0.3), (-tw / 4, d / 2 - 0.9, 0.91)), (0.65, 0.5, 0.32), "prop", "matte")
    return b, [], [_rect(-w / 2 - 0.12, -d / 2 - 0.12, w / 2 + 0.12, d / 2 + 0.12)]


def _build_food_stall(spec, rng, ctx):
    style = _get_choice(spec, "style", ctx, ("truck", "stall"), rng)
    default = (6.0, 2.4, 3.2) if style == "truck" else (3.5, 2.5, 3.0)
    w, d, h = _get_vec(spec, "size", 3, ctx, default=default, lo=1.0, hi=20.0)
    body_rgb = _get_color(spec, "color", ctx, _pick(rng, _BODY))
    canopy_rgb = _get_color(spec, "canopy_color", ctx, _pick(rng, _STRIPES))
    sign_rgb = _get_color(spec, "sign_color", ctx, _pick(rng, ((1.0, 0.85, 0.45), (1.0, 0.62, 0.38), (0.65, 0.9, 1.0), (1.0, 0.95, 0.82))))
    b = _Builder()
    lights = []
    dark = (0.13, 0.11, 0.10)
    if style == "truck":
        clear = 0.45
        cab = min(1.7, 0.3 * w)
        bx0, bx1 = -w / 2, w / 2 - cab
        b.add(_box((bx1 - bx0, d, h - clear), ((bx0 + bx1) / 2, 0, clear + (h - clear) / 2)), body_rgb, "prop", "glossy")
        ch = min(h - 0.2, 2.4)
        b.add(_box((cab - 0.05, d - 0.1, ch - clear), (bx1 + cab / 2, 0, clear + (ch - clear) / 2)), body_rgb, "prop", "glossy")
        # windscreen and side windows of the cab
        b.add(_quad_slab((w / 2 + 0.005, -d / 2 + 0.2, clear + 0.9), (0, d - 0.4, 0), (0, 0, ch - clear - 1.05), 0.01), (0.12, 0.15, 0.18), "prop", "glossy")
        b.add(_quad_slab((bx1 + 0.2, -d / 2 + 0.05 - 0.005, clear + 0.9), (cab - 0.45, 0, 0), (0, 0, ch - clear - 1.1), 0.01), (0.12, 0.15, 0.18), "prop", "glossy")
        b.add(_box((0.08, d - 0.2, 0.25), (w / 2 + 0.02, 0, clear + 0.2)), (0.2, 0.2, 0.2), "prop", "metal")
        # chassis + wheels
        b.add(_box((w - 0.4, d - 0.3, 0.25), (0, 0, clear - 0.05)), _DARK_METAL, "prop", "matte")
        for wx in (-w / 2 + 0.9, w / 2 - 0.8):
            for sy in (-1, 1):
                y = sy * (d / 2 - 0.25)
                b.add(_tube((wx, y - 0.13, 0.42), (wx, y + 0.13, 0.42), 0.42, sides=12, caps=True), (0.08, 0.08, 0.08), "prop", "matte")
        # serving hatch (dark interior), counter shelf, awning flap
        hx0, hx1 = bx0 + 0.4, bx1 - 0.3
        hz0, hz1 = 1.2, min(h - 0.35, 2.5)
        b.add(_quad_slab((hx0, -d / 2 - 0.006, hz0), (hx1 - hx0, 0, 0), (0, 0, hz1 - hz0), 0.01), dark, "prop", "matte")
        b.add(_box((hx1 - hx0, 0.35, 0.05), ((hx0 + hx1) / 2, -d / 2 - 0.17, hz0)), (0.75, 0.75, 0.76), "prop", "metal")
        ang = math.radians(18)
        flap = 1.1
        b.add(_quad_slab((hx0 - 0.1, -d / 2, hz1 + 0.05), (hx1 - hx0 + 0.2, 0, 0), (0, -flap * math.cos(ang), flap * math.sin(ang)), 0.02), canopy_rgb, "tent", "fabric")
        sign_w, sign_z = (hx1 - hx0), h
        light_pos = np.array([(hx0 + hx1) / 2, -d / 2 - 0.5, hz1 - 0.05])
        light_size = hx1 - hx0
        fp = _rect(-w / 2 - 0.05, -d / 2 - 0.4, w / 2 + 0.1, d / 2 + 0.05)
        # roof sign on a frame, glowing face towards the front
        b.add(_box((sign_w, 0.1, 0.55), ((hx0 + hx1) / 2, -d / 2 + 0.35, sign_z + 0.35)), _DARK_METAL, "prop", "matte")
        b.add(_quad_slab(((hx0 + hx1) / 2 - sign_w / 2 + 0.05, -d / 2 + 0.29, sign_z + 0.12), (sign_w - 0.1, 0, 0), (0, 0, 0.46), 0.01), sign_rgb, "prop", "emissive")
        b.add(_box((0.05, 0.05, 0.12), ((hx0 + hx1) / 2, -d / 2 + 0.35, sign_z + 0.04)), _DARK_METAL, "prop", "matte")
    else:
        ch = 1.0
        # counter at the front, back cabinet, side panels
        b.add(_box((w, 0.6, ch), (0, -d / 2 + 0.3, ch / 2)), body_rgb, "prop", "matte")
        b.add(_box((w + 0.04, 0.7, 0.04), (0, -d / 2 + 0.3, ch + 0.02)), _WOOD, "prop", "matte")
        b.add(_box((w, 0.5, 1.6), (0, d / 2 - 0.25, 0.8)), _shade(body_rgb, 0.8), "prop", "matte")
        eave = h - 0.45
        for sx in (-1, 1):
            b.add(_quad_slab((sx * w / 2, -d / 2, 0), (0, d, 0), (0, 0, 1.9), 0.03), _shade(body_rgb, 0.9), "prop", "matte")
        for sx in (-1, 1):
            for py in (-d / 2 + 0.05, d / 2 - 0.05):
                b.add(_tube((sx * (w / 2 - 0.05), py, 0), (sx * (w / 2 - 0.05), py, eave + 0.1), 0.035, sides=6, caps=True), _WOOD, "prop", "matte")
        # striped canopy sloping down to the front, overhanging the counter
        n = max(3, int(round(w / 0.5)))
        xs = np.linspace(-w / 2 - 0.15, w / 2 + 0.15, n + 1)
        yb, yf = d / 2 + 0.1, -d / 2 - 0.7
        for k in range(n):
            c = canopy_rgb if k % 2 == 0 else (0.95, 0.94, 0.9)
            b.add(_slab([(xs[k], yf, eave - 0.25), (xs[k + 1], yf, eave - 0.25), (xs[k + 1], yb, h), (xs[k], yb, h)], 0.015), c, "tent", "fabric")
            b.add(_quad_slab((xs[k], yf, eave - 0.5), (xs[k + 1] - xs[k], 0, 0), (0, 0, 0.25), 0.012), c, "tent", "fabric")
        # sign board above the canopy front
        b.add(_box((w * 0.8, 0.08, 0.5), (0, -d / 2 + 0.1, h + 0.2)), _DARK_METAL, "prop", "matte")
        b.add(_quad_slab((-w * 0.38, -d / 2 + 0.055, h - 0.02), (w * 0.76, 0, 0), (0, 0, 0.42), 0.01), sign_rgb, "prop", "emissive")
        light_pos = np.array([0.0, -d / 2 - 0.2, eave - 0.55])
        light_size = w * 0.8
        # goods on the counter
        for k in range(3):
            gx = -w / 2 + (k + 0.5) * w / 3
            b.add(_box((0.35, 0.3, 0.25), (gx, -d / 2 + 0.3, ch + 0.16)), _pick(rng, _BANNERS), "prop", "matte")
        fp = _rect(-w / 2 - 0.2, -d / 2 - 0.05, w / 2 + 0.2, d / 2 + 0.15)
    lights.append(LightSpec("area", light_pos, np.array([0.0, 0.0, -1.0]), _WARM_LIGHT.copy(),
                            power_w=float(_get_num(spec, "light_power_w", ctx, 250.0, lo=0.0)), size_m=float(light_size), night_only=True))
    return b, lights, [fp]


def _build_stage(spec, rng, ctx):
    w, d, h = _get_vec(spec, "size", 3, ctx, default=(16.0, 10.0, 9.0), lo=2.0, hi=60.0)
    deck = _get_num(spec, "deck_height", ctx, min(1.6, 0.18 * h), lo=0.2, hi=4.0)
    back_rgb = _get_color(spec, "color", ctx, (0.06, 0.06, 0.07))
    b = _Builder()
    black = (0.07, 0.07, 0.08)
    # deck with skirt, and a darker floor plate
    b.add(_box((w, d, deck), (0, 0, deck / 2)), (0.10, 0.10, 0.11), "stage", "fabric")
    b.add(_box((w - 0.1, d - 0.1, 0.04), (0, 0, deck + 0.02)), (0.22, 0.20, 0.18), "stage", "matte")
    # stairs at the back right
    for k in range(int(deck / 0.2)):
        zt = (k + 1) * 0.2
        b.add(_box((1.2, 0.3, zt), (w / 2 - 1.0, d / 2 + 0.15 + (int(deck / 0.2) - 1 - k) * 0.3, zt / 2)), (0.25, 0.25, 0.26), "stage", "metal")
    stairs_depth = int(deck / 0.2) * 0.3
    # four truss towers and the roof grid
    ts = 0.4
    tx, ty = w / 2 - 0.3, d / 2 - 0.3
    for sx in (-1, 1):
        for sy in (-1, 1):
            _box_truss(b, (sx * tx, sy * ty, 0.0), (sx * tx, sy * ty, h), ts, semantic="stage")
    zr = h - ts / 2
    for sy in (-1, 1):
        _box_truss(b, (-tx - ts / 2, sy * ty, zr), (tx + ts / 2, sy * ty, zr), ts, semantic="stage")
    for sx in (-1, 1):
        _box_truss(b, (sx * tx, -ty + ts / 2, zr), (sx * tx, ty - ts / 2, zr), ts, semantic="stage")
    # pitched roof membrane
    ridge = h + 0.9
    for sy in (-1, 1):
        b.add(_slab([(-w / 2 - 0.3, sy * (d / 2 + 0.3), h), (w / 2 + 0.3, sy * (d / 2 + 0.3), h), (w / 2 + 0.3, 0, ridge), (-w / 2 - 0.3, 0, ridge)], 0.03), (0.12, 0.12, 0.13), "stage", "fabric")
    for sx in (-1, 1):
        b.add(_slab([(sx * (w / 2 + 0.3), -d / 2 - 0.3, h), (sx * (w / 2 + 0.3), d / 2 + 0.3, h), (sx * (w / 2 + 0.3), 0, ridge)], 0.03), (0.12, 0.12, 0.13), "stage", "fabric")
    # back wall (backdrop) and side scrims
    b.add(_quad_slab((-tx, ty + 0.25, deck), (2 * tx, 0, 0), (0, 0, zr - deck - 0.2), 0.03), back_rgb, "stage", "fabric")
    for sx in (-1, 1):
        b.add(_quad_slab((sx * (tx + 0.25), -ty + 1.0, deck), (0, 2 * ty - 1.0, 0), (0, 0, zr - deck - 0.2), 0.03), black, "stage", "fabric")
    # front banner on the header truss
    ban = _get_color(spec, "banner_color", ctx, _pick(rng, _BANNERS))
    b.add(_quad_slab((-tx + 1.0, -ty - 0.25, zr - 0.6), (2 * tx - 2.0, 0, 0), (0, 0, 1.0), 0.02), ban, "stage", "fabric")
    # line arrays hanging from the header, ground subs in front of the deck
    grill = (0.16, 0.16, 0.17)
    for sx in (-1, 1):
        x = sx * (w / 2 + 0.9)
        z = zr - 0.6
        for k in range(8):
            tilt = math.radians(2.5 * k)
            y = -ty - 0.2 - 0.25 * math.sin(tilt) * k
            b.add(_box((1.0, 0.55, 0.3), (x, y, z - 0.15)), black, "stage", "matte")
            b.add(_quad_slab((x - 0.48, y - 0.281, z - 0.28), (0.96, 0, 0), (0, 0, 0.26), 0.005), grill, "stage", "matte")
            z -= 0.32
        b.add(_tube((x, -ty - 0.2, zr - 0.6), (x, -ty, zr), 0.012, sides=3), (0.5, 0.5, 0.5), "stage", "metal")
        for col in range(2):
            for row in range(2):
                cx = sx * (w / 2 - 0.7 - col * 1.2)
                b.add(_box((1.15, 0.9, 0.7), (cx, -d / 2 - 0.5, 0.35 + row * 0.72)), black, "stage", "matte")
                b.add(_quad_slab((cx - 0.5, -d / 2 - 0.955, 0.08 + row * 0.72), (1.0, 0, 0), (0, 0, 0.55), 0.005), grill, "stage", "matte")
    # light fixtures on the front header and their spot lights
    lights = []
    cols = [(1.0, 0.1, 0.6), (0.1, 0.6, 1.0), (1.0, 0.55, 0.1), (0.3, 0.2, 1.0), (0.1, 1.0, 0.4), (1.0, 0.95, 0.85)]
    nl = 6
    for k in range(nl):
        x = -tx + (k + 0.5) * (2 * tx) / nl
        pos = np.array([x, -ty - 0.05, zr - ts / 2 - 0.35])
        target = np.array([x * 0.5, 0.3 * d, deck + 1.0])
        dirn = (target - pos) / np.linalg.norm(target - pos)
        b.add(_tube(pos - dirn * 0.25, pos + dirn * 0.15, 0.14, 0.16, sides=8, caps=True), black, "stage", "metal")
        b.add(_tube((x, -ty - 0.05, zr - ts / 2), pos - dirn * 0.1, 0.02, sides=4), black, "stage", "metal")
        lights.append(LightSpec("spot", pos + dirn * 0.16, dirn, np.array(cols[k % len(cols)], dtype=float),
                                power_w=1500.0, size_m=0.12, spot_angle_deg=28.0, night_only=True))
    fp = _rect(-w / 2 - 0.05, -d / 2 - 1.0, w / 2 + 0.05, d / 2 + max(0.5, stairs_depth + 0.05))
    return b, lights, [fp]


def _build_lamp_post(spec, rng, ctx):
    h = _get_num(spec, "height", ctx, 6.0, lo=3.0, hi=14.0)
    arms = spec.get("arms", 1)
    if arms not in (1, 2):
        raise ValueError(f"{ctx}: 'arms' must be 1 or 2, got {arms!r}")
    rgb = _get_color(spec, "color", ctx, (0.20, 0.22, 0.23))
    power = _get_num(spec, "power_w", ctx, 700.0, lo=0.0, hi=5000.0)
    b = _Builder()
    b.add(_lathe([0.16, 0.16, 0.11, 0.09, 0.05], [0.0, 0.5, 0.62, 1.0, h], sections=10), rgb, "pole", "metal")
    lights = []
    for k in range(arms):
        sy = -1 if k == 0 else 1
        reach = 1.1
        p0 = np.array([0, 0, h - 0.35])
        p1 = np.array([0, sy * reach, h + 0.05])
        b.add(_tube(p0, p1, 0.035, sides=6), rgb, "pole", "metal")
        b.add(_tube((0, 0, h - 0.9), (0, sy * 0.5, h - 0.2), 0.015, sides=4), rgb, "pole", "metal")
        head = np.array([0, sy * (reach + 0.25), h + 0.05])
        b.add(_box((0.3, 0.65, 0.13), head), (0.28, 0.29, 0.30), "pole", "metal")
        lens = _quad_slab((-0.12, head[1] - 0.26, head[2] - 0.07), (0.24, 0, 0), (0, 0.52, 0), 0.012)
        b.add(lens, (1.0, 0.9, 0.72), "pole", "emissive")
        lights.append(LightSpec("spot", head + [0, 0, -0.09], np.array([0.0, 0.0, -1.0]), _WARM_LIGHT.copy(),
                                power_w=float(power), size_m=0.18, spot_angle_deg=120.0, night_only=True))
    b.add(_lathe([0.06, 0.0], [h, h + 0.1], sections=8, cap_bottom=False), rgb, "pole", "metal")
    return b, lights, [_rect(-0.22, -0.22, 0.22, 0.22)]


def _noise_dirs(rng, n=5, freq=2.5):
    return rng.normal(size=(n, 3)) * freq, rng.uniform(0, 2 * np.pi, n), rng.uniform(0.5, 1.0, n)


def _build_tree(spec, rng, ctx):
    h = _get_num(spec, "height", ctx, float(rng.uniform(5.0, 10.0)), lo=2.0, hi=30.0)
    style = _get_choice(spec, "style", ctx, ("deciduous", "deciduous", "conifer"), rng) if "style" not in spec else spec["style"]
    if style not in ("deciduous", "conifer"):
        raise ValueError(f"{ctx}: 'style' must be 'deciduous' or 'conifer', got {style!r}")
    base_green = _get_color(spec, "color", ctx, _pick(rng, _GREENS))
    base_green = np.asarray(base_green) * rng.uniform(0.85, 1.15, 3)
    bark = np.array([0.30, 0.23, 0.17]) * rng.uniform(0.8, 1.2)
    b = _Builder()
    tr = float(np.clip(0.028 * h, 0.12, 0.4))
    if style == "conifer":
        b.add(_lathe([tr * 1.2, tr, tr * 0.3], [0.0, 0.3, 0.75 * h], sections=7, cap_bottom=False), bark, "vegetation", "matte")
        # stacked, jagged tiers
        tiers = 4
        crown_r = 0.22 * h
        z0 = 0.18 * h
        radii, heights = [], []
        for k in range(tiers):
            f = k / tiers
            zb = z0 + (h - z0) * f
            rb = crown_r * (1.0 - 0.75 * f)
            radii += [rb, rb * 0.45]
            heights += [zb, zb + (h - z0) / tiers * 1.15]
        radii[-1] = 0.0
        heights[-1] = h
        crown = _lathe(radii, heights, sections=14, jitter=0.12, rng=rng)
        lump_shade = [np.ones(len(crown.vertices))]
    else:
        crown_r = float(rng.uniform(0.28, 0.38) * h)
        zc = h - crown_r * 0.95
        trunk_top = zc
        b.add(_lathe([tr * 1.35, tr, tr * 0.6], [0.0, 0.35, trunk_top], sections=7, cap_bottom=False), bark, "vegetation", "matte")
        for _ in range(3):
            a = rng.uniform(0, 2 * np.pi)
            zb = rng.uniform(0.45, 0.7) * zc
            tip = np.array([math.cos(a) * crown_r * 0.6, math.sin(a) * crown_r * 0.6, zc + rng.uniform(-0.2, 0.3) * crown_r])
            b.add(_tube((0, 0, zb), tip, tr * 0.45, tr * 0.2, sides=5), bark, "vegetation", "matte")
        lumps = int(rng.integers(4, 7))
        meshes, lump_shade = [], []
        for k in range(lumps):
            if k == 0:
                c, r = np.array([0, 0, zc]), crown_r * 0.78
            else:
                a = rng.uniform(0, 2 * np.pi)
                rad = rng.uniform(0.35, 0.6) * crown_r
                c = np.array([math.cos(a) * rad, math.sin(a) * rad, zc + rng.uniform(-0.35, 0.45) * crown_r])
                r = crown_r * rng.uniform(0.45, 0.65)
            sph = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
            dirs = np.asarray(sph.vertices)
            f, ph, amp = _noise_dirs(rng)
            noise = (np.sin(dirs @ f.T + ph) * amp).sum(1) / amp.sum()
            verts = c + dirs * r * (1.0 + 0.16 * noise + 0.06 * rng.uniform(-1, 1, len(dirs)))[:, None]
            verts[:, 2] = np.maximum(verts[:, 2], zc - crown_r * 0.95)
            meshes.append(_mesh(verts, sph.faces))
            lump_shade.append(np.full(len(verts), rng.uniform(0.82, 1.12)))
        crown = concatenate([color_mesh(m, (0, 0, 0)) for m in meshes])
    v = np.asarray(crown.vertices)
    zf = (v[:, 2] - v[:, 2].min()) / max(1e-6, np.ptp(v[:, 2]))
    rgb = base_green[None, :] * (0.65 + 0.45 * zf[:, None]) * rng.uniform(0.88, 1.12, (len(v), 1))
    rgb = rgb * np.concatenate(lump_shade)[:, None]
    rgb = rgb * rng.uniform(0.93, 1.07, (len(v), 3))
    b.add(_vertex_colored(crown, np.clip(rgb, 0, 1)), None, "vegetation", "foliage")
    half = max(0.3, tr * 1.35 + 0.15)
    return b, [], [_rect(-half, -half, half, half)]


def _build_building(spec, rng, ctx):
    w, d, h = _get_vec(spec, "size", 3, ctx, default=(float(rng.uniform(12, 25)), float(rng.uniform(10, 16)), float(rng.uniform(8, 20))), lo=2.0, hi=300.0)
    wall_rgb = _get_color(spec, "color", ctx, _pick(rng, _WALLS))
    glass = np.array((0.18, 0.23, 0.28)) * rng.uniform(0.8, 1.2)
    frame_rgb = _shade(wall_rgb, 0.7)
    b = _Builder()
    b.add(_box((w, d, h), (0, 0, h / 2)), wall_rgb, "building", "matte")
    b.add(_box((w - 0.6, d - 0.6, 0.06), (0, 0, h + 0.03)), (0.30, 0.30, 0.31), "building", "matte")
    # parapet
    for sx in (-1, 1):
        b.add(_box((0.25, d, 0.6), (sx * (w / 2 - 0.125), 0, h + 0.3)), _shade(wall_rgb, 0.9), "building", "matte")
    for sy in (-1, 1):
        b.add(_box((w - 0.5, 0.25, 0.6), (0, sy * (d / 2 - 0.125), h + 0.3)), _shade(wall_rgb, 0.9), "building", "matte")
    # rooftop plant
    for _ in range(int(rng.integers(1, 4))):
        ux, uy = rng.uniform(-0.3, 0.3) * w, rng.uniform(-0.3, 0.3) * d
        b.add(_box((rng.uniform(1.5, 3.0), rng.uniform(1.0, 2.0), rng.uniform(0.8, 1.6)), (ux, uy, h + 0.5)), (0.6, 0.6, 0.6), "building", "metal")
    floor_h = 3.2
    floors = max(1, int((h - 0.5) // floor_h))
    shop = bool(rng.random() < 0.6) and floors >= 2
    win_w, win_h = float(rng.uniform(1.1, 1.6)), float(rng.uniform(1.3, 1.8))
    pitch = win_w + float(rng.uniform(0.9, 1.6))
    lit = []
    # faces: (origin corner, along unit, outward normal, length)
    faces = [((-w / 2, -d / 2), (1, 0), (0, -1), w), ((w / 2, -d / 2), (0, 1), (1, 0), d),
             ((w / 2, d / 2), (-1, 0), (0, 1), w), ((-w / 2, d / 2), (0, -1), (-1, 0), d)]
    for (ox, oy), (ax, ay), (nx, ny), length in faces:
        ncol = int((length - 1.0) // pitch)
        if ncol < 1:
            continue
        margin = (length - ncol * pitch) / 2 + (pitch - win_w) / 2
        along, normal = np.array([ax, ay, 0.0]), np.array([nx, ny, 0.0])
        origin = np.array([ox, oy, 0.0]) + normal * 0.02
        for f in range(floors):
            if f == 0 and shop:
                # shop-front band
                p = origin + along * 0.6 + [0, 0, 0.3]
                b.add(_quad_slab(p, along * (length - 1.2), [0, 0, 2.6], 0.05), glass * 0.8, "building", "glossy")
                b.add(_quad_slab(p + [0, 0, 2.7] + normal * 0.05, along * (length - 1.2), [0, 0, 0.5], 0.06), _pick(rng, _BANNERS), "building", "matte")
                continue
            z0 = f * floor_h + 0.9
            for c in range(ncol):
                p = origin + along * (margin + c * pitch) + [0, 0, z0]
                g = glass * (1.6 if rng.random() < 0.12 else 1.0)
                b.add(_quad_slab(p, along * win_w, [0, 0, win_h], 0.05), np.clip(g, 0, 1), "building", "glossy")
                b.add(_quad_slab(p - [0, 0, 0.1] + normal * 0.03, along * win_w, [0, 0, 0.08], 0.08), frame_rgb, "building", "matte")
        if not shop:
            p = origin + along * (length / 2 - 0.8)
            b.add(_quad_slab(p, along * 1.6, [0, 0, 2.3], 0.05), (0.25, 0.2, 0.16), "building", "matte")
    return b, lit, [_rect(-w / 2 - 0.05, -d / 2 - 0.05, w / 2 + 0.05, d / 2 + 0.05)]


def _build_bin(spec, rng, ctx):
    style = _get_choice(spec, "style", ctx, ("round", "wheelie"), rng)
    rgb = _get_color(spec, "color", ctx, _pick(rng, ((0.12, 0.32, 0.18), (0.25, 0.26, 0.27), (0.10, 0.10, 0.11), (0.15, 0.30, 0.55))))
    b = _Builder()
    if style == "round":
        b.add(_lathe([0.26, 0.29, 0.29], [0.0, 0.85, 0.9], sections=12), rgb, "prop", "matte")
        b.add(_lathe([0.31, 0.31, 0.12, 0.0], [0.88, 0.96, 1.02, 1.03], sections=12, cap_bottom=True), _shade(rgb, 0.7), "prop", "matte")
        half = 0.33
    else:
        b.add(_box((0.58, 0.72, 0.98), (0, 0, 0.49 + 0.02)), rgb, "prop", "matte")
        b.add(_box((0.62, 0.80, 0.06), (0, -0.02, 1.04)), _shade(rgb, 0.8), "prop", "matte")
        for sx in (-1, 1):
            b.add(_tube((sx * 0.3, 0.3, 0.1), (sx * 0.22, 0.3, 0.1), 0.1, sides=10, caps=True), (0.05, 0.05, 0.05), "prop", "matte")
        half = 0.45
    return b, [], [_rect(-half, -half, half, half)]


def _build_bench(spec, rng, ctx):
    length = _get_num(spec, "length", ctx, 1.8, lo=0.6, hi=6.0)
    wood = _get_color(spec, "color", ctx, _WOOD)
    b = _Builder()
    for k in range(3):
        b.add(_box((length, 0.12, 0.04), (0, -0.18 + k * 0.14, 0.45)), _shade(wood, 0.9 + 0.1 * k), "prop", "matte")
    for k in range(2):
        z = 0.62 + k * 0.16
        b.add(_box((length, 0.035, 0.11), (0, 0.2 + 0.03 * k, z)), wood, "prop", "matte")
    for sx in (-1, 1):
        x = sx * (length / 2 - 0.15)
        b.add(_box((0.05, 0.5, 0.05), (x, 0, 0.41)), _DARK_METAL, "prop", "metal")
        b.add(_box((0.05, 0.05, 0.41), (x, -0.2, 0.205)), _DARK_METAL, "prop", "metal")
        b.add(_box((0.05, 0.05, 0.85), (x, 0.2, 0.425)), _DARK_METAL, "prop", "metal")
        b.add(_box((0.05, 0.35, 0.04), (x, -0.05, 0.66)), _DARK_METAL, "prop", "metal")
    return b, [], [_rect(-length / 2 - 0.05, -0.3, length / 2 + 0.05, 0.3)]


def _build_portable_toilet(spec, rng, ctx):
    rgb = _get_color(spec, "color", ctx, _pick(rng, _TOILETS))
    w, d, h = 1.12, 1.22, 2.25
    b = _Builder()
    b.add(_box((w + 0.04, d + 0.04, 0.12), (0, 0, 0.06)), _shade(rgb, 0.6), "prop", "matte")
    b.add(_box((w, d, h - 0.22), (0, 0, 0.12 + (h - 0.22) / 2)), rgb, "prop", "matte")
    b.add(_lathe([0.66, 0.62, 0.3, 0.0], [h - 0.12, h - 0.06, h + 0.06, h + 0.08], sections=8), (0.90, 0.90, 0.88), "prop", "matte")
    # door panel, vent louvres and latch on the front (-y)
    b.add(_quad_slab((-0.42, -d / 2 - 0.012, 0.18), (0.84, 0, 0), (0, 0, 1.85), 0.02), _shade(rgb, 0.82), "prop", "matte")
    b.add(_quad_slab((-0.35, -d / 2 - 0.025, 1.78), (0.7, 0, 0), (0, 0, 0.15), 0.01), _shade(rgb, 0.5), "prop", "matte")
    b.add(_box((0.08, 0.04, 0.05), (0.3, -d / 2 - 0.03, 1.05)), (0.8, 0.15, 0.1), "prop", "matte")
    for sx in (-1, 1):
        for sy in (-1, 1):
            b.add(_box((0.06, 0.06, h - 0.3), (sx * w / 2, sy * d / 2, 0.12 + (h - 0.3) / 2)), _shade(rgb, 0.75), "prop", "matte")
    b.add(_tube((0.3, 0.35, h - 0.1), (0.3, 0.35, h + 0.35), 0.05, sides=6, caps=True), (0.15, 0.15, 0.15), "prop", "matte")
    return b, [], [_rect(-w / 2 - 0.08, -d / 2 - 0.08, w / 2 + 0.08, d / 2 + 0.08)]


def _build_flag(spec, rng, ctx):
    h = _get_num(spec, "height", ctx, 6.0, lo=1.5, hi=20.0)
    c1 = _get_color(spec, "color", ctx, _pick(rng, _BANNERS))
    c2 = _get_color(spec, "stripe_color", ctx, _pick(rng, ((0.95, 0.95, 0.95), (0.1, 0.1, 0.12), (0.98, 0.8, 0.1))))
    b = _Builder()
    b.add(_lathe([0.06, 0.05, 0.03], [0.0, 0.3, h], sections=8, cap_bottom=False), (0.82, 0.83, 0.84), "pole", "metal")
    b.add(_box((0.4, 0.4, 0.03), (0, 0, 0.015)), (0.5, 0.5, 0.5), "pole", "metal")
    b.add(trimesh.creation.icosphere(subdivisions=1, radius=0.06).apply_translation((0, 0, h + 0.04)), (0.85, 0.7, 0.2), "pole", "metal")
    fw = float(min(3.0, 0.25 * h))
    fh = fw * 0.62
    nu, nv = 10, 4
    phase = rng.uniform(0, 2 * np.pi)
    us = np.linspace(0, 1, nu + 1)
    vs = np.linspace(0, 1, nv + 1)
    U, V = np.meshgrid(us, vs, indexing="ij")
    x = 0.04 + U * fw
    y = 0.12 * fw * U * np.sin(2.5 * np.pi * U + phase)
    z = h - 0.08 - (1 - V) * fh - 0.05 * fw * U
    grid = np.stack([x, y, z], -1).reshape(-1, 3)
    idx = np.arange((nu + 1) * (nv + 1)).reshape(nu + 1, nv + 1)
    faces = []
    for i in range(nu):
        for j in range(nv):
            a, bb, c, d = idx[i, j], idx[i + 1, j], idx[i + 1, j + 1], idx[i, j + 1]
            faces += [[a, bb, c], [a, c, d]]
    faces = np.asarray(faces)
    off = np.array([0.0, 0.004, 0.0])
    verts = np.vstack([grid + off, grid - off])
    allf = np.vstack([faces, faces[:, ::-1] + len(grid)])
    cloth = _mesh(verts, allf)
    band = np.tile(V.reshape(-1), 2)
    rgb = np.where(((band > 0.33) & (band < 0.67))[:, None], np.asarray(c2)[None, :], np.asarray(c1)[None, :])
    b.add(_vertex_colored(cloth, rgb), None, "prop", "fabric")
    return b, [], [_rect(-0.25, -0.25, 0.25, 0.25)]


# --------------------------------------------------------------------------
# indoor props (rooms and furniture; local frame as above: origin at the
# footprint centre on the floor, front towards -y, back (wall side) at +y)
# --------------------------------------------------------------------------
_ROOM_WALLS = ((0.91, 0.90, 0.86), (0.88, 0.88, 0.86), (0.80, 0.80, 0.78), (0.86, 0.82, 0.72), (0.78, 0.84, 0.79),
               (0.80, 0.84, 0.90), (0.90, 0.83, 0.76), (0.70, 0.71, 0.71), (0.89, 0.86, 0.73), (0.84, 0.78, 0.80))
_CEILING = (0.94, 0.94, 0.92)
_TRIM = (0.93, 0.92, 0.89)
_WOODS = ((0.55, 0.38, 0.22), (0.38, 0.24, 0.14), (0.72, 0.56, 0.38), (0.26, 0.17, 0.11), (0.80, 0.68, 0.50),
          (0.62, 0.44, 0.28))
_PAINTED = ((0.90, 0.89, 0.86), (0.15, 0.15, 0.16), (0.55, 0.57, 0.58), (0.78, 0.76, 0.70), (0.30, 0.38, 0.45))
_FABRICS = ((0.45, 0.47, 0.50), (0.30, 0.34, 0.42), (0.62, 0.56, 0.48), (0.25, 0.27, 0.28), (0.48, 0.28, 0.22),
            (0.30, 0.40, 0.34), (0.70, 0.68, 0.64), (0.20, 0.28, 0.45), (0.55, 0.45, 0.35))
_BEDDING = ((0.92, 0.92, 0.90), (0.80, 0.85, 0.90), (0.85, 0.80, 0.72), (0.65, 0.70, 0.72), (0.88, 0.78, 0.78),
            (0.55, 0.62, 0.55))
_BOOKS = ((0.55, 0.10, 0.10), (0.10, 0.20, 0.45), (0.12, 0.35, 0.20), (0.85, 0.80, 0.70), (0.15, 0.15, 0.15),
          (0.75, 0.55, 0.15), (0.45, 0.25, 0.45), (0.86, 0.86, 0.84), (0.20, 0.45, 0.55), (0.60, 0.30, 0.15),
          (0.90, 0.45, 0.10), (0.35, 0.35, 0.38))
_RUGS = ((0.55, 0.20, 0.18), (0.25, 0.30, 0.45), (0.70, 0.65, 0.55), (0.35, 0.35, 0.36), (0.60, 0.50, 0.30),
         (0.30, 0.42, 0.40), (0.80, 0.78, 0.74))
_POTS = ((0.62, 0.33, 0.20), (0.90, 0.90, 0.88), (0.35, 0.36, 0.37), (0.12, 0.12, 0.12), (0.25, 0.35, 0.50),
         (0.75, 0.70, 0.60))
_SCREEN_OFF = (0.03, 0.03, 0.035)
_LAMP_LIGHT = np.array([1.0, 0.80, 0.58])
_CEILING_LIGHT = np.array([1.0, 0.93, 0.82])
_ROOM_WALL_NAMES = ("front", "right", "back", "left")
_WALL_T = 0.12       # wall thickness (outside the interior)
_WALL_STRIP = 0.04   # how far wall-mounted trim reaches into the room (footprint strip inward part)


def _obox(extents, center, rot: np.ndarray) -> trimesh.Trimesh:
    """Box with ``extents`` centred at ``center``, rotated by the 3x3 ``rot``."""
    m = np.eye(4)
    m[:3, :3] = rot
    m[:3, 3] = center
    box = trimesh.creation.box(extents=extents, transform=m)
    return _mesh(box.vertices, box.faces)


def _rot_x(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _rot_z(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _get_style(spec, ctx, options, rng, weights=None) -> str:
    """``spec["style"]`` checked against ``options``, else a (weighted) random pick."""
    if "style" in spec:
        if spec["style"] not in options:
            raise ValueError(f"{ctx}: 'style' must be one of {', '.join(options)}, got {spec['style']!r}")
        return spec["style"]
    p = None if weights is None else np.asarray(weights, float) / float(np.sum(weights))
    return str(options[int(rng.choice(len(options), p=p))])


def _get_bool(spec, key, ctx, default: bool) -> bool:
    if key not in spec:
        return bool(default)
    if not isinstance(spec[key], bool):
        raise ValueError(f"{ctx}: {key!r} must be true or false, got {spec[key]!r}")
    return spec[key]


def _jitter(rgb, rng, amount: float = 0.06) -> tuple[float, float, float]:
    return tuple(float(np.clip(c * (1.0 + rng.uniform(-amount, amount)), 0.0, 1.0)) for c in rgb)


def _wood_material(rng) -> str:
    return "glossy" if rng.random() < 0.4 else "matte"


def _legs(b, xs, ys, z0, z1, size, rgb, material, round_legs: bool = False, taper: float = 1.0) -> None:
    for x in xs:
        for y in ys:
            if round_legs:
                b.add(_tube((x, y, z0), (x, y, z1), size / 2 * taper, size / 2, sides=6, caps=True), rgb, "prop", material)
            else:
                b.add(_box((size, size, z1 - z0), (x, y, (z0 + z1) / 2)), rgb, "prop", material)


def _clutter(b: _Builder, rng, x0: float, x1: float, y0: float, y1: float, z: float, n: int) -> None:
    """Up to ``n`` small objects (books, mugs, bowls, vases, boxes) on a surface at height ``z``."""
    if n <= 0 or x1 - x0 < 0.15 or y1 - y0 < 0.1:
        return
    slots = np.linspace(x0, x1, n + 1)
    for k in range(n):
        xa, xb = slots[k] + 0.03, slots[k + 1] - 0.03
        if xb - xa < 0.08:
            continue
        x = float(rng.uniform(xa + 0.04, xb - 0.04)) if xb - xa > 0.1 else (xa + xb) / 2
        y = float(rng.uniform(y0 + 0.06, y1 - 0.06)) if y1 - y0 > 0.14 else (y0 + y1) / 2
        kind = int(rng.integers(5))
        room_x = xb - xa
        if kind == 0:   # stack of books
            zz = z
            for _ in range(int(rng.integers(1, 4))):
                bw, bd, bh = min(room_x, rng.uniform(0.15, 0.25)), rng.uniform(0.12, min(0.2, y1 - y0)), rng.uniform(0.02, 0.045)
                b.add(_box((bw, bd, bh), (x, y, zz + bh / 2), yaw=float(rng.uniform(-0.3, 0.3))),
                      _jitter(_pick(rng, _BOOKS), rng), "prop", "matte")
                zz += bh
        elif kind == 1:   # mug
            r = 0.04
            b.add(_lathe([r, r, r * 1.05], [z, z + 0.09, z + 0.095], sections=8, center=(x, y), cap_top=False), _pick(rng, _POTS), "prop", "glossy")
        elif kind == 2:   # bowl
            r = min(0.12, room_x / 2)
            b.add(_lathe([r * 0.45, r * 0.85, r], [z, z + 0.04, z + 0.07], sections=10, center=(x, y), cap_top=False),
                  _pick(rng, _POTS), "prop", "glossy")
        elif kind == 3:   # vase
            r = 0.06
            hv = float(rng.uniform(0.15, 0.3))
            b.add(_lathe([r * 0.8, r, r * 0.5, r * 0.6], [z, z + hv * 0.4, z + hv * 0.85, z + hv], sections=8, center=(x, y), cap_top=False),
                  _pick(rng, _POTS), "prop", "glossy")
        else:   # storage box
            bw, bd, bh = min(room_x, rng.uniform(0.12, 0.3)), rng.uniform(0.1, min(0.25, y1 - y0)), rng.uniform(0.06, 0.15)
            b.add(_box((bw, bd, bh), (x, y, z + bh / 2)), _jitter(_pick(rng, _PAINTED + _FABRICS), rng), "prop", "matte")


def _room_window_specs(spec, rng, ctx, lengths: dict, door) -> list[dict]:
    """Normalised window tables ``{wall, offset, width, height, sill, curtains}``."""
    out = []
    raw = spec.get("windows", None)
    if raw is None or (isinstance(raw, int) and not isinstance(raw, bool)):
        count = int(rng.integers(1, 4)) if raw is None else raw
        if not 0 <= count <= 12:
            raise ValueError(f"{ctx}: 'windows' must be 0..12 or a list of window tables, got {raw!r}")
        walls = [w for w in _ROOM_WALL_NAMES if door is None or w != door[0]]
        order = [walls[int(i)] for i in rng.permutation(len(walls))][: (1 if count <= 2 else 2)]
        per_wall = {w: 0 for w in order}
        for k in range(count):
            per_wall[order[k % len(order)]] += 1
        for wall, n in per_wall.items():
            length = lengths[wall]
            if n == 0:
                continue
            width = float(min(rng.uniform(0.9, 1.5), length / n - 0.7))
            if width < 0.5:
                continue
            height, curtains = float(rng.uniform(1.2, 1.5)), bool(rng.random() < 0.5)
            for i in range(n):
                out.append({"wall": wall, "offset": -length / 2 + (i + 0.5) * length / n, "width": width,
                            "height": height, "sill": 0.9, "curtains": curtains})
        return out
    if not isinstance(raw, (list, tuple)):
        raise ValueError(f"{ctx}: 'windows' must be a count or a list of window tables, got {raw!r}")
    for i, win in enumerate(raw):
        wctx = f"{ctx}: windows[{i}]"
        if not isinstance(win, dict):
            raise ValueError(f"{wctx} must be a table with 'wall' and 'offset'")
        wall = win.get("wall")
        if wall not in _ROOM_WALL_NAMES:
            raise ValueError(f"{wctx}: 'wall' must be one of {', '.join(_ROOM_WALL_NAMES)}, got {wall!r}")
        width = _get_num(win, "width", wctx, 1.2, lo=0.3, hi=10.0)
        offset = _get_num(win, "offset", wctx, 0.0)
        if abs(offset) + width / 2 > lengths[wall] / 2 - 0.1:
            raise ValueError(f"{wctx}: window (offset {offset}, width {width}) does not fit the {wall} wall "
                             f"({lengths[wall]:.2f} m)")
        out.append({"wall": wall, "offset": offset, "width": width,
                    "height": _get_num(win, "height", wctx, 1.3, lo=0.3, hi=5.0),
                    "sill": _get_num(win, "sill", wctx, 0.9, lo=0.0, hi=3.0),
                    "curtains": _get_bool(win, "curtains", wctx, False)})
    return out


def _build_room(spec, rng, ctx):
    """A closed box room: interior ``size`` = [w, d, h] centred on ``position``.

    Walls (12 cm thick, outside the interior), ceiling, skirting, a door in a
    frame, windows (light-blue emissive panes in white frames, optional
    curtains), sockets and a switch, and 1-3 ceiling lights (area lights
    pointing down, on day and night).  The floor is the preset's ground.
    Footprints are the wall strips only (wall plus 4 cm of trim inside).
    Keys: ``size``, ``color`` (walls), ``door`` (bool), ``door_wall``
    (``front``/``right``/``back``/``left``: local -y/+x/+y/-x), ``door_offset``
    (local x for front/back, local y for left/right), ``door_width``,
    ``door_color``, ``windows`` (count or list of ``{wall, offset, width,
    height, sill, curtains}``), ``lights`` (0-6), ``light_power_w`` (each).
    """
    w, d, h = _get_vec(spec, "size", 3, ctx, default=(float(rng.uniform(4.0, 8.0)), float(rng.uniform(4.0, 8.0)),
                                                       float(rng.uniform(2.5, 3.2))), lo=1.5, hi=30.0)
    if h > 6.0:
        raise ValueError(f"{ctx}: room height must be <= 6 m, got {h}")
    wall_rgb = _get_color(spec, "color", ctx, _pick(rng, _ROOM_WALLS))
    t = _WALL_T
    lengths = {"front": w, "back": w, "left": d, "right": d}

    def wall_box(wall, s0, s1, z0, z1, i0, i1):
        """Box on the inner face of ``wall``: along [s0, s1] (local x or y), height [z0, z1], inset [i0, i1]."""
        if wall in ("front", "back"):
            sy = -1 if wall == "front" else 1
            y0, y1 = sy * (d / 2 - i0), sy * (d / 2 - i1)
            return _box((s1 - s0, abs(y1 - y0), z1 - z0), ((s0 + s1) / 2, (y0 + y1) / 2, (z0 + z1) / 2))
        sx = -1 if wall == "left" else 1
        x0, x1 = sx * (w / 2 - i0), sx * (w / 2 - i1)
        return _box((abs(x1 - x0), s1 - s0, z1 - z0), ((x0 + x1) / 2, (s0 + s1) / 2, (z0 + z1) / 2))

    def wall_point(wall, s, z, inset):
        if wall in ("front", "back"):
            return np.array([s, (-1 if wall == "front" else 1) * (d / 2 - inset), z])
        return np.array([(-1 if wall == "left" else 1) * (w / 2 - inset), s, z])

    b = _Builder()
    # shell: walls outside the interior, ceiling slab on top
    for sy in (-1, 1):
        b.add(_box((w + 2 * t, t, h), (0, sy * (d / 2 + t / 2), h / 2)), wall_rgb, "building", "matte")
    for sx in (-1, 1):
        b.add(_box((t, d, h), (sx * (w / 2 + t / 2), 0, h / 2)), wall_rgb, "building", "matte")
    b.add(_box((w + 2 * t, d + 2 * t, 0.1), (0, 0, h + 0.05)), _CEILING, "building", "matte")

    # door
    door = None
    if _get_bool(spec, "door", ctx, True):
        wall = _get_choice(spec, "door_wall", ctx, _ROOM_WALL_NAMES, rng)
        dw = _get_num(spec, "door_width", ctx, 0.9, lo=0.6, hi=2.0)
        length = lengths[wall]
        room = length / 2 - dw / 2 - 0.15
        if room < 0:
            raise ValueError(f"{ctx}: a {dw} m door does not fit the {wall} wall ({length:.2f} m)")
        off = _get_num(spec, "door_offset", ctx, float(rng.uniform(-room, room)))
        if abs(off) > room:
            raise ValueError(f"{ctx}: 'door_offset' {off} puts the door outside the {wall} wall "
                             f"(|offset| <= {room:.2f})")
        door = (wall, off, dw)
        dh = float(min(2.05, h - 0.25))
        door_rgb = _get_color(spec, "door_color", ctx, _pick(rng, _WOODS[:3] + _PAINTED[:1] * 3))
        b.add(wall_box(wall, off - dw / 2, off + dw / 2, 0.005, dh, 0.0, 0.015), door_rgb, "building", "matte")
        for k in range(2):   # raised panels on the leaf
            z0 = 0.15 + k * (dh - 0.15) / 2
            b.add(wall_box(wall, off - dw / 2 + 0.12, off + dw / 2 - 0.12, z0 + 0.05, z0 + (dh - 0.15) / 2 - 0.08, 0.015, 0.022),
                  _shade(door_rgb, 0.93), "building", "matte")
        for sgn in (-1, 1):   # casing
            s = off + sgn * (dw / 2 + 0.035)
            b.add(wall_box(wall, s - 0.035, s + 0.035, 0.0, dh + 0.07, 0.0, 0.03), _TRIM, "building", "matte")
        b.add(wall_box(wall, off - dw / 2 - 0.07, off + dw / 2 + 0.07, dh, dh + 0.07, 0.0, 0.03), _TRIM, "building", "matte")
        hs = off + dw / 2 - 0.09
        b.add(wall_box(wall, hs - 0.02, hs + 0.02, 1.0, 1.04, 0.015, 0.07), (0.75, 0.75, 0.74), "building", "metal")
        b.add(wall_box(wall, hs - 0.13, hs + 0.02, 1.01, 1.03, 0.06, 0.08), (0.75, 0.75, 0.74), "building", "metal")
        # light switch beside the door (on the far side from the hinge)
        ss = off + dw / 2 + 0.25 if off + dw / 2 + 0.35 < length / 2 else off - dw / 2 - 0.25
        b.add(wall_box(wall, ss - 0.04, ss + 0.04, 1.06, 1.14, 0.0, 0.012), _TRIM, "building", "matte")

    # skirting (broken at the door)
    skirt_rgb = _TRIM if rng.random() < 0.7 else _shade(wall_rgb, 0.7)
    for wall in _ROOM_WALL_NAMES:
        L = lengths[wall]
        spans = [(-L / 2, L / 2)]
        if door is not None and door[0] == wall:
            spans = [(-L / 2, door[1] - door[2] / 2 - 0.07), (door[1] + door[2] / 2 + 0.07, L / 2)]
        for s0, s1 in spans:
            if s1 - s0 > 0.02:
                b.add(wall_box(wall, s0, s1, 0.0, 0.08, 0.0, 0.015), skirt_rgb, "building", "matte")
    # a few sockets
    for k in range(int(rng.integers(1, 4))):
        wall = _pick(rng, _ROOM_WALL_NAMES)
        s = float(rng.uniform(-lengths[wall] / 2 + 0.3, lengths[wall] / 2 - 0.3))
        if door is not None and door[0] == wall and abs(s - door[1]) < door[2] / 2 + 0.3:
            continue
        b.add(wall_box(wall, s - 0.04, s + 0.04, 0.26, 0.34, 0.0, 0.012), _TRIM, "building", "matte")

    # windows
    pane_base = np.array([0.70, 0.81, 0.93]) * rng.uniform(0.92, 1.05)
    curtain_rgb = _pick(rng, _FABRICS + _BEDDING)
    for win in _room_window_specs(spec, rng, ctx, lengths, door):
        wall, off, ww = win["wall"], win["offset"], win["width"]
        if door is not None and door[0] == wall and abs(off - door[1]) < (ww + door[2]) / 2 + 0.1:
            raise ValueError(f"{ctx}: a window at {wall} offset {off} overlaps the door")
        z0 = win["sill"]
        z1 = float(min(z0 + win["height"], h - 0.18))
        if z1 - z0 < 0.3:
            raise ValueError(f"{ctx}: window on the {wall} wall is too tall for a {h} m room")
        s0, s1 = off - ww / 2, off + ww / 2
        b.add(wall_box(wall, s0, s1, z0, z1, 0.0, 0.008), np.clip(pane_base * rng.uniform(0.95, 1.05), 0, 1), "building", "emissive")
        fw = 0.06
        for a, c in ((s0 - fw, s0), (s1, s1 + fw)):
            b.add(wall_box(wall, a, c, z0 - fw, z1 + fw, 0.0, 0.045), _TRIM, "building", "matte")
        b.add(wall_box(wall, s0, s1, z1, z1 + fw, 0.0, 0.045), _TRIM, "building", "matte")
        b.add(wall_box(wall, s0 - 0.1, s1 + 0.1, z0 - 0.05, z0, 0.0, 0.06), _TRIM, "building", "matte")
        if ww > 0.8:
            b.add(wall_box(wall, off - 0.022, off + 0.022, z0, z1, 0.0, 0.035), _TRIM, "building", "matte")
        b.add(wall_box(wall, s0, s1, z0 + 0.72 * (z1 - z0) - 0.02, z0 + 0.72 * (z1 - z0) + 0.02, 0.0, 0.035),
              _TRIM, "building", "matte")
        if win["curtains"]:
            ztop = float(min(z1 + 0.16, h - 0.03))
            rod0, rod1 = wall_point(wall, s0 - 0.45, ztop, 0.03), wall_point(wall, s1 + 0.45, ztop, 0.03)
            b.add(_tube(rod0, rod1, 0.01, sides=6, caps=True), (0.55, 0.55, 0.55), "prop", "metal")
            for sgn in (-1, 1):
                edge = s0 if sgn < 0 else s1
                lim = lengths[wall] / 2 - 0.01
                ss = np.clip(np.linspace(edge + sgn * 0.42, edge - sgn * 0.02, 9), -lim, lim)
                zc0 = max(0.3, z0 - 0.25)
                for k in range(8):
                    i0 = 0.006 + (0.018 if k % 2 else 0.0)
                    p = wall_point(wall, ss[k], zc0, i0)
                    q = wall_point(wall, ss[k + 1], zc0, 0.006 + (0.0 if k % 2 else 0.018))
                    b.add(_quad_slab(p, q - p, (0, 0, ztop - 0.02 - zc0), 0.008), _jitter(curtain_rgb, rng, 0.04), "prop", "fabric")

    # ceiling lights: area lights pointing down under flush panel / dome fixtures
    n_default = 1 if w * d < 18 else (2 if w * d < 36 else 3)
    n_lights = spec.get("lights", n_default)
    if isinstance(n_lights, bool) or not isinstance(n_lights, int) or not 0 <= n_lights <= 6:
        raise ValueError(f"{ctx}: 'lights' must be an integer in 0..6, got {n_lights!r}")
    power = _get_num(spec, "light_power_w", ctx, float(rng.uniform(150.0, 300.0)), lo=0.0, hi=2000.0)
    fixture = _pick(rng, ("panel", "dome"))
    tint = _CEILING_LIGHT * rng.uniform(0.97, 1.0, 3)
    lights = []
    for k in range(n_lights):
        if w >= d:
            x, y = -w / 2 + (k + 0.5) * w / n_lights, 0.0
        else:
            x, y = 0.0, -d / 2 + (k + 0.5) * d / n_lights
        if fixture == "panel":
            b.add(_box((0.5, 0.5, 0.03), (x, y, h - 0.015)), (0.85, 0.85, 0.85), "prop", "metal")
            b.add(_box((0.46, 0.46, 0.012), (x, y, h - 0.036)), (1.0, 0.97, 0.92), "prop", "emissive")
            z_light = h - 0.045
        else:
            b.add(_lathe([0.2, 0.18, 0.12, 0.0], [h, h - 0.05, h - 0.1, h - 0.11], sections=12, center=(x, y),
                         cap_bottom=False, cap_top=False), (1.0, 0.97, 0.92), "prop", "emissive")
            z_light = h - 0.115
        lights.append(LightSpec("area", np.array([x, y, z_light]), np.array([0.0, 0.0, -1.0]), tint.copy(),
                                power_w=float(power), size_m=0.45, night_only=False))
    s, o = _WALL_STRIP, t + 0.01   # strips reach 4 cm inside and 1 cm beyond the outer wall face
    fps = [_rect(-w / 2 - o, -d / 2 - o, w / 2 + o, -d / 2 + s), _rect(w / 2 - s, -d / 2 - o, w / 2 + o, d / 2 + o),
           _rect(-w / 2 - o, d / 2 - s, w / 2 + o, d / 2 + o), _rect(-w / 2 - o, -d / 2 - o, -w / 2 + s, d / 2 + o)]
    return b, lights, fps


def _build_table(spec, rng, ctx):
    """Dining / coffee table: ``size`` [w, d, h] (round: w is the diameter), ``style`` rect/round, ``items``."""
    style = _get_style(spec, ctx, ("rect", "round"), rng, (3, 1))
    default = (float(rng.uniform(1.2, 1.8)), float(rng.uniform(0.75, 0.95)), float(rng.uniform(0.72, 0.76)))
    w, d, h = _get_vec(spec, "size", 3, ctx, default=default, lo=0.3, hi=4.0)
    if style == "round":
        d = w
    wood = _get_color(spec, "color", ctx, _pick(rng, _WOODS + _PAINTED[:2]))
    mat = _wood_material(rng)
    metal_legs = bool(rng.random() < 0.35)
    leg_rgb = (0.2, 0.2, 0.21) if metal_legs else _shade(wood, 0.92)
    leg_mat = "metal" if metal_legs else mat
    top = 0.035 if h > 0.55 else 0.04
    b = _Builder()
    if style == "round":
        r = w / 2
        b.add(_lathe([r, r], [h - top, h], sections=20), wood, "prop", mat)
        b.add(_tube((0, 0, 0.03), (0, 0, h - top), 0.04, sides=8), leg_rgb, "prop", leg_mat)
        b.add(_lathe([min(0.28, 0.6 * r), min(0.25, 0.55 * r), 0.0], [0.0, 0.03, 0.035], sections=12), leg_rgb, "prop", leg_mat)
    else:
        b.add(_box((w, d, top), (0, 0, h - top / 2)), wood, "prop", mat)
        ls = 0.05 if h > 0.55 else 0.045
        ix, iy = w / 2 - 0.06 - ls / 2, d / 2 - 0.06 - ls / 2
        _legs(b, (-ix, ix), (-iy, iy), 0.0, h - top, ls, leg_rgb, leg_mat)
        if h > 0.55:   # apron
            for sy in (-1, 1):
                b.add(_box((2 * ix, 0.02, 0.08), (0, sy * iy, h - top - 0.04)), leg_rgb, "prop", leg_mat)
            for sx in (-1, 1):
                b.add(_box((0.02, 2 * iy, 0.08), (sx * ix, 0, h - top - 0.04)), leg_rgb, "prop", leg_mat)
        else:          # coffee table: lower shelf
            b.add(_box((2 * ix, 2 * iy, 0.02), (0, 0, 0.12)), _shade(wood, 0.9), "prop", mat)
    if _get_bool(spec, "items", ctx, rng.random() < 0.7):
        hw = (w / 2 - 0.12) / (1.0 if style == "rect" else math.sqrt(2))
        hd = (d / 2 - 0.1) / (1.0 if style == "rect" else math.sqrt(2))
        _clutter(b, rng, -hw, hw, -hd, hd, h, int(rng.integers(1, 4)))
    return b, [], [_rect(-w / 2 - 0.02, -d / 2 - 0.02, w / 2 + 0.02, d / 2 + 0.02)]


def _build_chair(spec, rng, ctx):
    """Dining / desk chair, seat facing -y: ``style`` wood/metal/upholstered/office, ``color``, ``seat_color``."""
    style = _get_style(spec, ctx, ("wood", "metal", "upholstered", "office"), rng)
    frame = _get_color(spec, "color", ctx, _pick(rng, _WOODS + _PAINTED[:2]) if style != "office" else (0.12, 0.12, 0.13))
    seat_rgb = _get_color(spec, "seat_color", ctx, _pick(rng, _FABRICS) if style in ("upholstered", "office") else frame)
    sw, sd, sh = 0.44, 0.44, 0.46
    b = _Builder()
    mat = _wood_material(rng)
    if style == "office":
        # five-star base on casters, gas column, padded seat and back
        for k in range(5):
            a = 2 * math.pi * k / 5 + 0.3
            tip = (0.3 * math.cos(a), 0.3 * math.sin(a), 0.07)
            b.add(_tube((0, 0, 0.1), tip, 0.018, sides=4), (0.1, 0.1, 0.1), "prop", "metal")
            b.add(_lathe([0.025, 0.025], [0.0, 0.05], sections=6, center=(tip[0], tip[1])), (0.05, 0.05, 0.05), "prop", "matte")
        b.add(_tube((0, 0, 0.1), (0, 0, sh - 0.06), 0.025, sides=8, caps=True), (0.5, 0.5, 0.52), "prop", "metal")
        b.add(_box((0.48, 0.48, 0.08), (0, 0, sh - 0.02)), seat_rgb, "prop", "fabric")
        b.add(_obox((0.44, 0.07, 0.52), (0, 0.25, sh + 0.38), _rot_x(-0.12)), seat_rgb, "prop", "fabric")
        b.add(_box((0.05, 0.05, 0.2), (0, 0.25, sh + 0.08)), (0.1, 0.1, 0.1), "prop", "metal")
        for sx in (-1, 1):
            b.add(_box((0.05, 0.26, 0.03), (sx * 0.25, 0.0, sh + 0.2)), (0.1, 0.1, 0.1), "prop", "matte")
            b.add(_box((0.03, 0.03, 0.2), (sx * 0.25, 0.06, sh + 0.1)), (0.1, 0.1, 0.1), "prop", "metal")
        return b, [], [_rect(-0.33, -0.33, 0.33, 0.33)]
    leg_rgb, leg_mat = (frame, mat) if style != "metal" else ((0.65, 0.66, 0.68), "metal")
    seat_mat = "fabric" if style == "upholstered" else ("matte" if style == "metal" else mat)
    ls = 0.035 if style != "metal" else 0.022
    ix, iy = sw / 2 - ls / 2 - 0.01, sd / 2 - ls / 2 - 0.01
    _legs(b, (-ix, ix), (-iy,), 0.0, sh - 0.03, ls, leg_rgb, leg_mat, round_legs=style == "metal")
    back_h = float(rng.uniform(0.82, 0.95))
    for sx in (-ix, ix):   # rear legs run up into the back
        if style == "metal":
            b.add(_tube((sx, iy, 0.001), (sx, iy + 0.04, back_h), ls / 2, sides=6, caps=True), leg_rgb, "prop", leg_mat)
        else:
            b.add(_obox((ls, ls, back_h), (sx, iy + 0.02, back_h / 2 + 0.002), _rot_x(-0.045)), leg_rgb, "prop", leg_mat)
    b.add(_box((sw, sd, 0.05 if style == "upholstered" else 0.03), (0, 0, sh - 0.015 + (0.01 if style == "upholstered" else 0.0))),
          seat_rgb, "prop", seat_mat)
    if style == "upholstered":
        b.add(_obox((sw - 0.04, 0.05, back_h - sh - 0.1), (0, iy + 0.03, (sh + back_h) / 2 + 0.03), _rot_x(-0.045)),
              seat_rgb, "prop", "fabric")
    else:
        nslat = int(rng.integers(1, 4))
        for k in range(nslat):
            z = back_h - 0.06 - k * 0.12
            b.add(_box((2 * ix, 0.02, 0.07 if nslat > 1 else 0.14), (0, iy + 0.04 * (z / back_h), z)), frame, "prop",
                  mat if style != "metal" else "matte")
    if style != "metal":   # stretchers
        b.add(_box((2 * ix, 0.02, 0.02), (0, -iy, 0.16)), leg_rgb, "prop", leg_mat)
        b.add(_box((2 * ix, 0.02, 0.02), (0, iy + 0.005, 0.16)), leg_rgb, "prop", leg_mat)
    return b, [], [_rect(-sw / 2 - 0.02, -sd / 2 - 0.02, sw / 2 + 0.02, sd / 2 + 0.06)]


def _build_sofa(spec, rng, ctx):
    """Upholstered sofa facing -y: ``size`` [w, d, h], ``color``, ``seats`` (1-4 cushions)."""
    default = (float(rng.uniform(1.8, 2.4)), float(rng.uniform(0.85, 0.95)), float(rng.uniform(0.78, 0.9)))
    w, d, h = _get_vec(spec, "size", 3, ctx, default=default, lo=0.6, hi=5.0)
    rgb = _get_color(spec, "color", ctx, _pick(rng, _FABRICS))
    seats = spec.get("seats", 2 if w < 1.9 else 3)
    if isinstance(seats, bool) or not isinstance(seats, int) or not 1 <= seats <= 4:
        raise ValueError(f"{ctx}: 'seats' must be an integer in 1..4, got {seats!r}")
    b = _Builder()
    leg_rgb = _pick(rng, ((0.12, 0.12, 0.12), (0.35, 0.24, 0.15), (0.6, 0.6, 0.62)))
    lz = 0.08
    _legs(b, (-w / 2 + 0.08, w / 2 - 0.08), (-d / 2 + 0.08, d / 2 - 0.08), 0.0, lz, 0.04, leg_rgb, "metal", round_legs=True, taper=0.7)
    arm_w, back_d = 0.16, 0.2
    seat_z = 0.42
    b.add(_box((w - 2 * arm_w, d - back_d, seat_z - lz), (0, -back_d / 2, (lz + seat_z) / 2)), _shade(rgb, 0.9), "prop", "fabric")
    b.add(_box((w, back_d, h - lz), (0, d / 2 - back_d / 2, (lz + h) / 2)), _shade(rgb, 0.95), "prop", "fabric")
    arm_h = min(0.64, h - 0.1)
    for sx in (-1, 1):
        b.add(_box((arm_w, d, arm_h - lz), (sx * (w / 2 - arm_w / 2), 0, (lz + arm_h) / 2)), rgb, "prop", "fabric")
    inner = w - 2 * arm_w
    cw = inner / seats
    for k in range(seats):
        x = -inner / 2 + (k + 0.5) * cw
        b.add(_box((cw - 0.01, d - back_d - 0.02, 0.12), (x, -back_d / 2 - 0.01, seat_z + 0.06)), _jitter(rgb, rng, 0.03), "prop", "fabric")
        bc_h = min(0.42, h - seat_z - 0.15)
        b.add(_obox((cw - 0.02, 0.16, bc_h), (x, d / 2 - back_d - 0.07, seat_z + 0.12 + bc_h / 2), _rot_x(-0.18)),
              _jitter(rgb, rng, 0.03), "prop", "fabric")
    accent = _pick(rng, _FABRICS + _BEDDING)
    for sx in (-1, 1):
        if rng.random() < 0.6:
            ph = float(min(0.38, h - seat_z - 0.16))
            b.add(_obox((0.4, 0.12, ph), (sx * (inner / 2 - 0.25), d / 2 - back_d - 0.2, seat_z + 0.12 + 0.5 * ph),
                        _rot_z(sx * 0.25) @ _rot_x(-0.3)), accent, "prop", "fabric")
    return b, [], [_rect(-w / 2 - 0.02, -d / 2 - 0.02, w / 2 + 0.02, d / 2 + 0.02)]


def _build_bed(spec, rng, ctx):
    """Bed with the headboard at +y: ``size`` [w, l, h] (h = mattress top), ``color`` (frame), ``bedding_color``."""
    default = (float(_pick(rng, (0.9, 1.4, 1.6, 1.8))), float(rng.uniform(1.95, 2.1)), float(rng.uniform(0.5, 0.6)))
    w, length, h = _get_vec(spec, "size", 3, ctx, default=default, lo=0.5, hi=3.0)
    frame = _get_color(spec, "color", ctx, _pick(rng, _WOODS + _PAINTED[:2]))
    bedding = _get_color(spec, "bedding_color", ctx, _pick(rng, _BEDDING))
    mat = _wood_material(rng)
    b = _Builder()
    fz = max(0.15, h - 0.22)     # frame top / mattress bottom
    _legs(b, (-w / 2 + 0.03, w / 2 - 0.03), (-length / 2 + 0.03, length / 2 - 0.03), 0.0, 0.12, 0.06, frame, mat)
    b.add(_box((w + 0.04, length + 0.04, fz - 0.12), (0, 0, (0.12 + fz) / 2)), frame, "prop", mat)
    hb_h = float(rng.uniform(0.9, 1.2))
    b.add(_box((w + 0.1, 0.06, hb_h), (0, length / 2 + 0.05, hb_h / 2)), _shade(frame, 0.95), "prop", mat)
    b.add(_box((w, length, h - fz), (0, 0, (fz + h) / 2)), (0.93, 0.93, 0.91), "prop", "fabric")
    # duvet over the lower 70 %, hanging over the sides
    dl = 0.72 * length
    dy = -length / 2 + dl / 2 - 0.02
    b.add(_box((w + 0.06, dl, 0.05), (0, dy, h + 0.02)), bedding, "prop", "fabric")
    for sx in (-1, 1):
        b.add(_box((0.02, dl, 0.28), (sx * (w / 2 + 0.04), dy, h - 0.11)), _shade(bedding, 0.92), "prop", "fabric")
    b.add(_box((w + 0.06, 0.02, 0.28), (0, -length / 2 - 0.04, h - 0.11)), _shade(bedding, 0.92), "prop", "fabric")
    b.add(_obox((w + 0.06, 0.12, 0.06), (0, dy + dl / 2 - 0.02, h + 0.03), _rot_x(0.3)), _shade(bedding, 0.97), "prop", "fabric")
    n_pillows = 1 if w < 1.2 else 2
    pw = min(0.7, (w - 0.1) / n_pillows - 0.04)
    for k in range(n_pillows):
        x = -w / 2 + (k + 0.5) * w / n_pillows
        b.add(_obox((pw, 0.4, 0.13), (x, length / 2 - 0.25, h + 0.08), _rot_x(0.25)), (0.95, 0.95, 0.94), "prop", "fabric")
    return b, [], [_rect(-w / 2 - 0.07, -length / 2 - 0.07, w / 2 + 0.07, length / 2 + 0.09)]


def _build_shelf(spec, rng, ctx):
    """Bookshelf, open front at -y: ``size`` [w, d, h], ``color``, ``fill`` (0-1, share of shelf length with books)."""
    default = (float(rng.uniform(0.8, 1.2)), float(rng.uniform(0.28, 0.36)), float(rng.uniform(1.6, 2.0)))
    w, d, h = _get_vec(spec, "size", 3, ctx, default=default, lo=0.3, hi=4.0)
    rgb = _get_color(spec, "color", ctx, _pick(rng, _WOODS + _PAINTED[:3]))
    fill = _get_num(spec, "fill", ctx, float(rng.uniform(0.55, 0.95)), lo=0.0, hi=1.0)
    mat = _wood_material(rng)
    b = _Builder()
    bt = 0.02
    for sx in (-1, 1):
        b.add(_box((bt, d, h), (sx * (w / 2 - bt / 2), 0, h / 2)), rgb, "prop", mat)
    b.add(_box((w, d, bt), (0, 0, h - bt / 2)), rgb, "prop", mat)
    b.add(_box((w - 2 * bt, 0.015, h - bt), (0, d / 2 - 0.0075, (h - bt) / 2)), _shade(rgb, 0.85), "prop", mat)
    plinth = 0.07
    b.add(_box((w - 2 * bt, d - 0.02, plinth), (0, -0.01, plinth / 2)), _shade(rgb, 0.9), "prop", mat)
    n_rows = max(2, int(round((h - plinth - bt) / 0.34)))
    gap = (h - plinth - bt) / n_rows
    inner = w - 2 * bt
    books = 0
    for r in range(n_rows):
        z0 = plinth + r * gap
        if r > 0:
            b.add(_box((inner, d - 0.02, bt), (0, -0.01, z0 + bt / 2)), rgb, "prop", mat)
        zb = z0 + (bt if r > 0 else 0.0)
        avail = gap - bt - 0.01
        row_len = inner * fill * rng.uniform(0.7, 1.2)
        if rng.random() < 0.15:
            _clutter(b, rng, -inner / 2, inner / 2, -d / 2 + 0.02, d / 2 - 0.03, zb, int(rng.integers(1, 3)))
            continue
        x = -inner / 2 + 0.005 if rng.random() < 0.5 else -inner / 2 + (inner - min(row_len, inner))
        end = min(inner / 2 - 0.005, x + row_len)
        while x < end - 0.02 and books < 110:
            bw = float(rng.uniform(0.018, 0.055))
            if x + bw > end:
                break
            bh = float(min(avail, rng.uniform(0.55, 0.95) * avail))
            bd = float(min(d - 0.04, rng.uniform(0.15, 0.24)))
            b.add(_box((bw, bd, bh), (x + bw / 2, -d / 2 + 0.02 + bd / 2, zb + bh / 2)), _jitter(_pick(rng, _BOOKS), rng, 0.1), "prop", "matte")
            books += 1
            x += bw + (0.001 if rng.random() < 0.9 else float(rng.uniform(0.02, 0.08)))
    if h < 1.3:
        _clutter(b, rng, -w / 2 + 0.05, w / 2 - 0.05, -d / 2 + 0.05, d / 2 - 0.05, h, int(rng.integers(1, 3)))
    return b, [], [_rect(-w / 2 - 0.02, -d / 2 - 0.02, w / 2 + 0.02, d / 2 + 0.02)]


def _doors(b, rng, x0, x1, z0, z1, y, n, rgb, mat, drawers: int = 0) -> None:
    """Cabinet fronts on the plane ``y`` (facing -y): ``drawers`` rows on top, ``n`` doors below."""
    handle = (0.72, 0.72, 0.72) if rng.random() < 0.7 else (0.12, 0.12, 0.12)
    width = (x1 - x0) / n
    zd = z1
    if drawers:
        dh = 0.16
        for k in range(drawers):
            za, zb = z1 - (k + 1) * dh, z1 - k * dh
            for j in range(n):
                xa, xb = x0 + j * width + 0.003, x0 + (j + 1) * width - 0.003
                b.add(_box((xb - xa, 0.018, zb - za - 0.006), ((xa + xb) / 2, y - 0.009, (za + zb) / 2)), rgb, "prop", mat)
                b.add(_box((min(0.12, (xb - xa) * 0.4), 0.025, 0.015), ((xa + xb) / 2, y - 0.03, (za + zb) / 2)), handle, "prop", "metal")
        zd = z1 - drawers * dh
    if zd - z0 < 0.1:
        return
    for j in range(n):
        xa, xb = x0 + j * width + 0.003, x0 + (j + 1) * width - 0.003
        b.add(_box((xb - xa, 0.018, zd - z0 - 0.006), ((xa + xb) / 2, y - 0.009, (z0 + zd) / 2)), rgb, "prop", mat)
        hx = xb - 0.05 if j % 2 == 0 else xa + 0.05
        hz = zd - 0.12 if zd - z0 < 1.2 else z0 + (zd - z0) * 0.5
        b.add(_box((0.015, 0.025, min(0.14, 0.4 * (zd - z0))), (hx, y - 0.03, hz)), handle, "prop", "metal")


def _build_cabinet(spec, rng, ctx):
    """Storage furniture, doors at -y: ``style`` sideboard / wardrobe / kitchen, ``size`` [w, d, h], ``color``.

    ``kitchen`` is a base-unit run with a worktop, a sink and (``upper = true``)
    wall cabinets above, so it must stand against a wall.
    """
    style = _get_style(spec, ctx, ("sideboard", "wardrobe", "kitchen"), rng, (3, 1, 1))
    defaults = {"sideboard": (float(rng.uniform(1.0, 1.8)), 0.45, float(rng.uniform(0.75, 0.9))),
                "wardrobe": (float(rng.uniform(0.9, 1.6)), 0.6, float(rng.uniform(1.9, 2.1))),
                "kitchen": (float(rng.uniform(1.6, 3.0)), 0.6, 0.9)}
    w, d, h = _get_vec(spec, "size", 3, ctx, default=defaults[style], lo=0.3, hi=6.0)
    rgb = _get_color(spec, "color", ctx, _pick(rng, _WOODS + _PAINTED))
    mat = "glossy" if rng.random() < 0.35 else "matte"
    b = _Builder()
    plinth = 0.08 if style != "sideboard" else 0.12
    body = _shade(rgb, 0.92)
    if style == "sideboard":
        _legs(b, (-w / 2 + 0.05, w / 2 - 0.05), (-d / 2 + 0.05, d / 2 - 0.05), 0.0, plinth, 0.035, (0.15, 0.15, 0.15), "metal")
    else:
        b.add(_box((w - 0.04, d - 0.06, plinth), (0, 0.02, plinth / 2)), (0.15, 0.15, 0.15), "prop", "matte")
    top_t = 0.03
    b.add(_box((w, d - 0.02, h - plinth - top_t), (0, 0.01, (plinth + h - top_t) / 2)), body, "prop", mat)
    n = max(1, int(round(w / (0.5 if style != "wardrobe" else 0.55))))
    if style == "kitchen":
        work = _pick(rng, ((0.85, 0.85, 0.83), (0.2, 0.2, 0.21), (0.55, 0.4, 0.25), (0.6, 0.6, 0.6)))
        b.add(_box((w + 0.02, d + 0.03, 0.04), (0, -0.005, h - 0.02)), work, "prop", "glossy")
        _doors(b, rng, -w / 2, w / 2, plinth, h - 0.04, -d / 2 + 0.02, n, rgb, mat, drawers=1)
        # sink and tap
        sx = float(rng.uniform(-w / 2 + 0.45, w / 2 - 0.45)) if w > 1.0 else 0.0
        b.add(_box((0.5, 0.4, 0.005), (sx, -0.02, h + 0.001)), (0.7, 0.7, 0.72), "prop", "metal")
        b.add(_box((0.42, 0.32, 0.004), (sx, -0.02, h + 0.005)), (0.35, 0.35, 0.37), "prop", "metal")
        b.add(_tube((sx, 0.22, h), (sx, 0.22, h + 0.28), 0.012, sides=6), (0.75, 0.75, 0.77), "prop", "metal")
        b.add(_tube((sx, 0.22, h + 0.28), (sx, 0.06, h + 0.26), 0.01, sides=6, caps=True), (0.75, 0.75, 0.77), "prop", "metal")
        if _get_bool(spec, "upper", ctx, True):
            uz0, uz1, ud = h + 0.55, min(h + 1.3, 2.3), 0.34
            b.add(_box((w, ud, uz1 - uz0), (0, d / 2 - ud / 2, (uz0 + uz1) / 2)), body, "prop", mat)
            _doors(b, rng, -w / 2, w / 2, uz0, uz1, d / 2 - ud, n, rgb, mat)
        else:
            _clutter(b, rng, -w / 2 + 0.05, sx - 0.3, -d / 2 + 0.08, d / 2 - 0.08, h, 2)
    else:
        b.add(_box((w, d, top_t), (0, 0, h - top_t / 2)), rgb, "prop", mat)
        drawers = 1 if style == "sideboard" and rng.random() < 0.6 else 0
        _doors(b, rng, -w / 2 + 0.01, w / 2 - 0.01, plinth + 0.01, h - top_t - 0.01, -d / 2 + 0.02, n, rgb, mat, drawers)
        if style == "sideboard" and _get_bool(spec, "items", ctx, rng.random() < 0.8):
            _clutter(b, rng, -w / 2 + 0.05, w / 2 - 0.05, -d / 2 + 0.05, d / 2 - 0.05, h, int(rng.integers(1, 4)))
    return b, [], [_rect(-w / 2 - 0.02, -d / 2 - 0.04, w / 2 + 0.02, d / 2 + 0.02)]


def _monitor(b, rng, x, y, z, width, on: bool, yaw: float = 0.0) -> None:
    """Flat screen on a foot, facing -y, standing on the surface at height ``z``."""
    sh = width * 0.5625
    c, s = math.cos(yaw), math.sin(yaw)
    rot = _rot_z(yaw)

    def at(lx, ly, lz):
        return (x + c * lx - s * ly, y + s * lx + c * ly, z + lz)

    dark = (0.08, 0.08, 0.09)
    b.add(_obox((0.22, 0.18, 0.012), at(0, 0.02, 0.006), rot), dark, "prop", "metal")
    b.add(_obox((0.05, 0.025, 0.12 + sh * 0.25), at(0, 0.06, (0.12 + sh * 0.25) / 2), rot), dark, "prop", "metal")
    zc = 0.12 + sh * 0.5
    b.add(_obox((width + 0.02, 0.025, sh + 0.02), at(0, 0.035, zc), rot), dark, "prop", "matte")
    screen = (0.22, 0.32, 0.48) if on else _SCREEN_OFF
    b.add(_obox((width, 0.004, sh), at(0, 0.021, zc), rot), screen, "prop", "emissive" if on else "glossy")


def _build_desk(spec, rng, ctx):
    """Office desk (user side at -y) with a monitor, keyboard and a drawer pedestal: ``size``, ``color``, ``monitors`` (0-2), ``screen_on``."""
    default = (float(rng.uniform(1.2, 1.6)), float(rng.uniform(0.6, 0.75)), float(rng.uniform(0.72, 0.76)))
    w, d, h = _get_vec(spec, "size", 3, ctx, default=default, lo=0.5, hi=4.0)
    rgb = _get_color(spec, "color", ctx, _pick(rng, _WOODS + _PAINTED[:3]))
    monitors = spec.get("monitors", 2 if rng.random() < 0.2 else 1)
    if isinstance(monitors, bool) or not isinstance(monitors, int) or not 0 <= monitors <= 2:
        raise ValueError(f"{ctx}: 'monitors' must be 0, 1 or 2, got {monitors!r}")
    on = _get_bool(spec, "screen_on", ctx, rng.random() < 0.3)
    mat = _wood_material(rng)
    b = _Builder()
    top = 0.03
    b.add(_box((w, d, top), (0, 0, h - top / 2)), rgb, "prop", mat)
    frame = (0.2, 0.2, 0.21) if rng.random() < 0.5 else None
    if frame is not None:   # metal frame: legs and a modesty panel
        _legs(b, (-w / 2 + 0.05, w / 2 - 0.05), (-d / 2 + 0.05, d / 2 - 0.05), 0.0, h - top, 0.045, frame, "metal")
        b.add(_box((w - 0.1, 0.015, 0.3), (0, d / 2 - 0.08, h - top - 0.15)), frame, "prop", "metal")
    else:                   # wood panel ends
        for sx in (-1, 1):
            b.add(_box((0.025, d - 0.04, h - top), (sx * (w / 2 - 0.03), 0, (h - top) / 2)), _shade(rgb, 0.92), "prop", mat)
        b.add(_box((w - 0.1, 0.015, 0.35), (0, d / 2 - 0.06, h - top - 0.2)), _shade(rgb, 0.92), "prop", mat)
    if w >= 1.1 and rng.random() < 0.7:   # drawer pedestal
        px = (w / 2 - 0.29) * (1 if rng.random() < 0.5 else -1)
        b.add(_box((0.4, d - 0.12, h - top - 0.05), (px, 0.02, (h - top - 0.05) / 2 + 0.02)), _shade(rgb, 0.95), "prop", mat)
        _doors(b, rng, px - 0.2, px + 0.2, 0.04, h - top - 0.04, -d / 2 + 0.08, 1, rgb, mat, drawers=3)
    mw = float(rng.uniform(0.5, 0.62))
    my = d / 2 - 0.2
    xs = [0.0] if monitors == 1 else ([-mw / 2 - 0.02, mw / 2 + 0.02] if monitors == 2 else [])
    for k, x in enumerate(xs):
        _monitor(b, rng, x, my, h, mw, on, yaw=0.0 if monitors == 1 else (0.2 if k == 0 else -0.2))
    if monitors:
        b.add(_box((0.44, 0.14, 0.02), (0.0, -d / 2 + 0.2, h + 0.01)), (0.12, 0.12, 0.13), "prop", "matte")
        b.add(_box((0.06, 0.1, 0.03), (0.32, -d / 2 + 0.2, h + 0.015)), (0.12, 0.12, 0.13), "prop", "matte")
    ext = 0.0 if not monitors else (mw / 2 + 0.01 if monitors == 1 else mw + 0.08)
    x0 = max(ext, 0.38) + 0.03
    if rng.random() < 0.7 and w / 2 - 0.05 - x0 > 0.15:
        side = 1 if rng.random() < 0.5 else -1
        xa, xb = sorted((side * x0, side * (w / 2 - 0.05)))
        _clutter(b, rng, xa, xb, -d / 2 + 0.05, d / 2 - 0.05, h, 1)
    return b, [], [_rect(-w / 2 - 0.02, -d / 2 - 0.02, w / 2 + 0.02, d / 2 + 0.02)]


def _build_floor_lamp(spec, rng, ctx):
    """Standing lamp with a fabric shade and a warm point light (on day and night): ``height``, ``power_w``, ``color`` (shade)."""
    h = _get_num(spec, "height", ctx, float(rng.uniform(1.4, 1.7)), lo=0.8, hi=2.5)
    power = _get_num(spec, "power_w", ctx, float(rng.uniform(30.0, 70.0)), lo=0.0, hi=500.0)
    shade_rgb = _get_color(spec, "color", ctx, _pick(rng, ((0.92, 0.88, 0.78), (0.95, 0.95, 0.93), (0.80, 0.72, 0.60), (0.3, 0.3, 0.32))))
    metal = _pick(rng, ((0.12, 0.12, 0.12), (0.75, 0.75, 0.76), (0.72, 0.58, 0.32)))
    b = _Builder()
    b.add(_lathe([0.15, 0.15, 0.1, 0.0], [0.0, 0.02, 0.03, 0.032], sections=14), metal, "prop", "metal")
    sh = 0.3
    b.add(_tube((0, 0, 0.03), (0, 0, h - sh + 0.06), 0.011, sides=6), metal, "prop", "metal")
    b.add(_lathe([0.22, 0.15], [h - sh, h], sections=16, cap_bottom=False, cap_top=False), shade_rgb, "prop", "fabric")
    bulb = np.array([0.0, 0.0, h - sh + 0.1])
    b.add(trimesh.creation.icosphere(subdivisions=1, radius=0.04).apply_translation(bulb), (1.0, 0.92, 0.75), "prop", "emissive")
    for k in range(3):   # shade spider
        a = 2 * math.pi * k / 3
        b.add(_tube(bulb + [0, 0, 0.02], (0.15 * math.cos(a), 0.15 * math.sin(a), h - 0.005), 0.003, sides=3), metal, "prop", "metal")
    lights = [LightSpec("point", bulb, np.array([0.0, 0.0, -1.0]), _LAMP_LIGHT.copy(), power_w=float(power), size_m=0.04,
                        night_only=False)]
    return b, lights, [_rect(-0.2, -0.2, 0.2, 0.2)]


def _build_rug(spec, rng, ctx):
    """A 1 cm rug on the floor (people walk on it: no footprint): ``size`` [w, d], ``color``, ``border_color``."""
    w, d = _get_vec(spec, "size", 2, ctx, default=(float(rng.uniform(1.4, 2.6)), float(rng.uniform(1.0, 1.8))), lo=0.3, hi=10.0)
    rgb = _get_color(spec, "color", ctx, _pick(rng, _RUGS))
    border = _get_color(spec, "border_color", ctx, _shade(rgb, float(rng.choice([0.6, 1.35]))))
    b = _Builder()
    b.add(_box((w, d, 0.01), (0, 0, 0.005)), border, "prop", "fabric")
    bw = float(min(0.12, 0.1 * min(w, d)))
    b.add(_box((w - 2 * bw, d - 2 * bw, 0.001), (0, 0, 0.0105)), rgb, "prop", "fabric")
    if rng.random() < 0.5:   # a few pattern bands
        n = int(rng.integers(2, 5))
        for k in range(n):
            y = -d / 2 + bw + (k + 0.5) * (d - 2 * bw) / n
            b.add(_box((w - 2 * bw - 0.1, 0.05, 0.001), (0, y, 0.0115)), border, "prop", "fabric")
    return b, [], []


def _build_tv(spec, rng, ctx):
    """Flat TV on a low media console, screen facing -y: ``size`` [w, d, h] (console), ``screen_in`` (diagonal inches), ``screen_on``."""
    default = (float(rng.uniform(1.2, 1.8)), float(rng.uniform(0.38, 0.45)), float(rng.uniform(0.42, 0.55)))
    w, d, h = _get_vec(spec, "size", 3, ctx, default=default, lo=0.4, hi=4.0)
    inches = _get_num(spec, "screen_in", ctx, float(rng.choice([40.0, 43.0, 50.0, 55.0, 65.0])), lo=15.0, hi=100.0)
    rgb = _get_color(spec, "color", ctx, _pick(rng, _WOODS + _PAINTED[:3]))
    on = _get_bool(spec, "screen_on", ctx, rng.random() < 0.2)
    mat = _wood_material(rng)
    b = _Builder()
    _legs(b, (-w / 2 + 0.05, w / 2 - 0.05), (-d / 2 + 0.05, d / 2 - 0.05), 0.0, 0.1, 0.035, _shade(rgb, 0.8), mat)
    b.add(_box((w, d, h - 0.1), (0, 0, (0.1 + h) / 2)), _shade(rgb, 0.94), "prop", mat)
    n = max(2, int(round(w / 0.45)))
    _doors(b, rng, -w / 2 + 0.01, w / 2 - 0.01, 0.11, h - 0.01, -d / 2, n, rgb, mat)
    sw = inches * 0.0254 * 0.8716
    sh = inches * 0.0254 * 0.4903
    dark = (0.06, 0.06, 0.065)
    y = 0.05
    b.add(_box((min(0.5, w * 0.4), 0.22, 0.015), (0, y, h + 0.0075)), dark, "prop", "metal")
    b.add(_box((0.06, 0.03, 0.12), (0, y + 0.02, h + 0.07)), dark, "prop", "metal")
    zc = h + 0.08 + sh / 2
    b.add(_box((sw + 0.02, 0.04, sh + 0.02), (0, y, zc)), dark, "prop", "matte")
    b.add(_box((sw, 0.004, sh), (0, y - 0.021, zc)), (0.2, 0.3, 0.45) if on else _SCREEN_OFF, "prop", "emissive" if on else "glossy")
    if rng.random() < 0.5:   # soundbar
        b.add(_box((min(sw * 0.8, w - 0.1), 0.09, 0.07), (0, -d / 2 + 0.07, h + 0.035)), (0.1, 0.1, 0.11), "prop", "matte")
    side = (w - sw) / 2
    if side > 0.25:
        _clutter(b, rng, -w / 2 + 0.03, -sw / 2 - 0.02, -d / 2 + 0.05, d / 2 - 0.05, h, 1)
        _clutter(b, rng, sw / 2 + 0.02, w / 2 - 0.03, -d / 2 + 0.05, d / 2 - 0.05, h, 1)
    return b, [], [_rect(-w / 2 - 0.02, -d / 2 - 0.02, w / 2 + 0.02, d / 2 + 0.02)]


def _build_plant(spec, rng, ctx):
    """Potted house plant (all ``vegetation``): ``style`` bush / tall / leaves, ``height``, ``color`` (pot)."""
    style = _get_style(spec, ctx, ("bush", "tall", "leaves"), rng)
    h = _get_num(spec, "height", ctx, float(rng.uniform(0.5, 1.0) if style == "bush" else rng.uniform(0.9, 1.7)), lo=0.2, hi=3.0)
    pot_rgb = _get_color(spec, "color", ctx, _pick(rng, _POTS))
    green = np.asarray(_pick(rng, _GREENS)) * rng.uniform(0.9, 1.25, 3)
    b = _Builder()
    pr = float(np.clip(0.14 * h + 0.05, 0.1, 0.28))
    ph = float(np.clip(0.25 * h, 0.18, 0.45))
    b.add(_lathe([pr * 0.72, pr, pr, pr * 0.92], [0.0, ph * 0.92, ph, ph], sections=12, cap_top=False), pot_rgb, "vegetation",
          "glossy" if rng.random() < 0.5 else "matte")
    b.add(_lathe([pr * 0.92, 0.0], [ph - 0.03, ph - 0.029], sections=12, cap_bottom=False), (0.18, 0.12, 0.08), "vegetation", "matte")
    meshes = []
    if style == "leaves":
        n = int(rng.integers(9, 15))
        for k in range(n):
            a = rng.uniform(0, 2 * np.pi)
            tilt = rng.uniform(0.05, 0.38)
            length = (h - ph) * rng.uniform(0.6, 1.0)
            lw = rng.uniform(0.04, 0.08)
            base = np.array([math.cos(a) * pr * 0.4, math.sin(a) * pr * 0.4, ph - 0.03])
            axis = np.array([math.sin(tilt) * math.cos(a), math.sin(tilt) * math.sin(a), math.cos(tilt)])
            side = np.array([-math.sin(a), math.cos(a), 0.0]) * lw
            p1, p2 = base + axis * length * 0.45, base + axis * length
            meshes.append(_slab([base - side * 0.3, base + side * 0.3, p1 + side, p2, p1 - side][::1], 0.006))
    else:
        if style == "tall":
            top = h * 0.55
            b.add(_tube((0, 0, ph - 0.03), (0, 0, top + 0.1), 0.015, 0.01, sides=5), (0.33, 0.24, 0.15), "vegetation", "matte")
            cz, cr, lumps = top + (h - top) * 0.5, (h - top) * 0.55, int(rng.integers(3, 5))
        else:
            cz, cr, lumps = ph + (h - ph) * 0.5, max(pr * 1.3, (h - ph) * 0.55), int(rng.integers(3, 6))
        for k in range(lumps):
            if k == 0:
                c, r = np.array([0.0, 0.0, cz]), cr * 0.8
            else:
                a = rng.uniform(0, 2 * np.pi)
                c = np.array([math.cos(a) * cr * 0.45, math.sin(a) * cr * 0.45, cz + rng.uniform(-0.3, 0.4) * cr])
                r = cr * rng.uniform(0.45, 0.65)
            sph = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
            dirs = np.asarray(sph.vertices)
            f, phs, amp = _noise_dirs(rng, freq=4.0)
            noise = (np.sin(dirs @ f.T + phs) * amp).sum(1) / amp.sum()
            verts = c + dirs * r * (1.0 + 0.2 * noise + 0.1 * rng.uniform(-1, 1, len(dirs)))[:, None]
            verts[:, 2] = np.clip(verts[:, 2], ph + 0.01, h)
            meshes.append(_mesh(verts, sph.faces))
    crown = concatenate([color_mesh(m, (0, 0, 0)) for m in meshes])
    v = np.asarray(crown.vertices)
    zf = (v[:, 2] - v[:, 2].min()) / max(1e-6, float(np.ptp(v[:, 2])))
    rgb = green[None, :] * (0.6 + 0.5 * zf[:, None]) * rng.uniform(0.85, 1.15, (len(v), 1))
    b.add(_vertex_colored(crown, np.clip(rgb, 0, 1)), None, "vegetation", "foliage")
    spread = float(np.abs(v[:, :2]).max()) if len(v) else 0.0
    half = max(pr + 0.05, min(0.6, 0.85 * spread))
    return b, [], [_rect(-half, -half, half, half)]


INDOOR_KINDS: tuple[str, ...] = ("room", "table", "chair", "sofa", "bed", "shelf", "cabinet", "desk", "floor_lamp",
                                 "rug", "tv", "plant")
_INDOOR_BUILDERS = {
    "room": _build_room,
    "table": _build_table,
    "chair": _build_chair,
    "sofa": _build_sofa,
    "bed": _build_bed,
    "shelf": _build_shelf,
    "cabinet": _build_cabinet,
    "desk": _build_desk,
    "floor_lamp": _build_floor_lamp,
    "rug": _build_rug,
    "tv": _build_tv,
    "plant": _build_plant,
}


_POINT_BUILDERS = {
    "gate": _build_gate,
    "tent": _build_tent,
    "food_stall": _build_food_stall,
    "stage": _build_stage,
    "lamp_post": _build_lamp_post,
    "tree": _build_tree,
    "building": _build_building,
    "bin": _build_bin,
    "bench": _build_bench,
    "portable_toilet": _build_portable_toilet,
    "flag": _build_flag,
}
_POINT_BUILDERS.update(_INDOOR_BUILDERS)
assert set(INDOOR_KINDS) <= set(POINT_KINDS) and set(POINT_KINDS) == set(_POINT_BUILDERS)
_SEGMENT_BUILDERS = {"crowd_barrier": _build_crowd_barrier, "fence": _build_fence}


def _height(parts: list[MeshPart]) -> float:
    return float(max((np.asarray(p.mesh.vertices)[:, 2].max() for p in parts), default=0.0))


def build_prop(spec: dict, rng: np.random.Generator, index: int | None = None) -> PropGeometry:
    """Build the prop described by one ``[[props]]`` table of a preset.

    Parameters
    ----------
    spec : dict
        Must have ``"kind"`` (one of :data:`PROP_KINDS`).  Point props need
        ``"position"`` ``[x, y]`` and accept ``"yaw_deg"`` plus kind-specific
        keys (``"size"``, ``"height"``, ``"color"``, ...); segment props need
        ``"start"`` and ``"end"`` or a ``"points"`` polyline; the gate also
        needs ``"width"`` (and takes ``"lanes"``, ``"lane_length"``).
    rng : numpy.random.Generator
        The only source of randomness (shape / colour choices).
    index : int, optional
        Index of the entry in the preset, used in error messages.

    Raises
    ------
    ValueError
        One line naming the prop index/kind and the problem.
    """
    if not isinstance(spec, dict):
        raise ValueError(f"props[{index}]: a prop must be a table, got {type(spec).__name__}")
    ctx = _ctx(spec, index)
    if "kind" not in spec:
        raise ValueError(f"{ctx}: missing required key 'kind' (one of {', '.join(PROP_KINDS)})")
    kind = spec["kind"]
    if kind not in PROP_KINDS:
        raise ValueError(f"{ctx}: unknown prop kind {kind!r}; known: {', '.join(PROP_KINDS)}")
    if kind in _SEGMENT_BUILDERS:
        parts, lights, fps = _SEGMENT_BUILDERS[kind](spec, rng, ctx)
    else:
        pos = _get_vec(spec, "position", 2, ctx)
        yaw = math.radians(_get_num(spec, "yaw_deg", ctx, 0.0))
        builder, lights_local, fps_local = _POINT_BUILDERS[kind](spec, rng, ctx)
        m = _placement(pos[0], pos[1], yaw)
        parts = builder.parts(m)
        lights = []
        for li in lights_local:
            lights.append(LightSpec(li.kind, m[:3, :3] @ np.asarray(li.position, float) + m[:3, 3],
                                    m[:3, :3] @ np.asarray(li.direction, float), np.asarray(li.color, float),
                                    li.power_w, li.size_m, li.spot_angle_deg, li.night_only))
        fps = [_ccw(fp @ m[:2, :2].T + m[:2, 3]) for fp in fps_local]
    for p in parts:
        assert p.semantic in CLASS_NAMES and p.material in MATERIALS, (p.semantic, p.material)
    return PropGeometry(parts=parts, lights=lights, footprints=fps, height=_height(parts))


# --------------------------------------------------------------------------
# scatter
# --------------------------------------------------------------------------
_DEFAULT_SPACING = {"tree": 4.0, "building": 20.0, "tent": 7.0, "food_stall": 6.0, "stage": 25.0,
                    "lamp_post": 6.0, "bin": 2.0, "bench": 2.5, "portable_toilet": 1.6, "flag": 2.0, "gate": 20.0,
                    "room": 10.0, "table": 2.0, "chair": 0.7, "sofa": 2.5, "bed": 2.5, "shelf": 1.3, "cabinet": 1.8,
                    "desk": 1.8, "floor_lamp": 1.0, "rug": 2.5, "tv": 2.0, "plant": 0.8}
_SCATTER_KEYS = {"kind", "count", "region", "min_spacing", "margin", "yaw_deg"}


def _dist_to_edges(p: np.ndarray, poly: np.ndarray) -> float:
    a = poly
    b = np.roll(poly, -1, axis=0)
    ab = b - a
    t = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-12), 0, 1)
    proj = a + ab * t[:, None]
    return float(np.min(np.linalg.norm(proj - p, axis=1)))


def scatter_specs(scatter: dict, rng: np.random.Generator, index: int | None = None) -> list[dict]:
    """Expand one ``[[scatter]]`` table into point-prop specs inside its region.

    Keys: ``kind`` (a point kind), ``count``, ``region`` (polygon
    ``[[x, y], ...]``), optional ``min_spacing`` (m between centres),
    ``margin`` (min distance of a centre from the region boundary, default
    0.5 m), ``yaw_deg`` (``[lo, hi]`` range, default ``[0, 360]``).  Any other
    key is copied to every spec; a numeric key given as ``[lo, hi]`` (e.g.
    ``height = [5.0, 11.0]``) is sampled uniformly per prop, and ``size`` may
    be ``[[wlo, whi], [dlo, dhi], [hlo, hhi]]``.  Rejection sampling; if the
    region is too crowded fewer than ``count`` props are returned.
    """
    ctx = f"scatter[{index}] ({scatter.get('kind', '?')})" if index is not None else f"scatter ({scatter.get('kind', '?')})"
    for key in ("kind", "count", "region"):
        if key not in scatter:
            raise ValueError(f"{ctx}: missing required key {key!r}")
    kind = scatter["kind"]
    if kind not in POINT_KINDS:
        raise ValueError(f"{ctx}: scatter kind must be a point prop ({', '.join(POINT_KINDS)}), got {kind!r}")
    count = scatter["count"]
    if isinstance(count, bool) or not isinstance(count, int) or count < 0:
        raise ValueError(f"{ctx}: 'count' must be a non-negative integer, got {count!r}")
    try:
        region = np.asarray(scatter["region"], dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{ctx}: 'region' must be a list of [x, y] points") from None
    if region.ndim != 2 or region.shape[1] != 2 or len(region) < 3 or polygon_area(region) < 1e-6:
        raise ValueError(f"{ctx}: 'region' must be a polygon of at least 3 [x, y] points with positive area")
    spacing = _get_num(scatter, "min_spacing", ctx, _DEFAULT_SPACING.get(kind, 2.0), lo=0.0)
    margin = _get_num(scatter, "margin", ctx, 0.5, lo=0.0)
    yaw_range = _get_vec(scatter, "yaw_deg", 2, ctx, default=(0.0, 360.0))
    lo, hi = region.min(0), region.max(0)
    placed: list[np.ndarray] = []
    out: list[dict] = []
    attempts = 0
    while len(out) < count and attempts < 200 * max(1, count):
        attempts += 1
        p = rng.uniform(lo, hi)
        if not point_in_polygon(p, region)[0] or (margin > 0 and _dist_to_edges(p, region) < margin):
            continue
        if placed and np.min(np.linalg.norm(np.asarray(placed) - p, axis=1)) < spacing:
            continue
        placed.append(p)
        spec = {"kind": kind, "position": [float(p[0]), float(p[1])], "yaw_deg": float(rng.uniform(*yaw_range))}
        for key, val in scatter.items():
            if key in _SCATTER_KEYS:
                continue
            if key == "size" and isinstance(val, (list, tuple)) and val and all(isinstance(v, (list, tuple)) for v in val):
                spec["size"] = [float(rng.uniform(float(a), float(b_))) for a, b_ in val]
            elif (key != "color" and isinstance(val, (list, tuple)) and len(val) == 2
                  and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in val)):
                spec[key] = float(rng.uniform(float(val[0]), float(val[1])))
            else:
                spec[key] = val
        out.append(spec)
    return out
