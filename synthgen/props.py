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

Every prop's pieces are merged into one mesh per (semantic, material) with
:func:`synthgen.geometry.concatenate`, so a prop has only a handful of parts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import trimesh

from synthgen.classes import CLASS_NAMES
from synthgen.geometry import MATERIALS, LightSpec, MeshPart, color_mesh, concatenate

__all__ = [
    "PROP_KINDS",
    "POINT_KINDS",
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
                    "lamp_post": 6.0, "bin": 2.0, "bench": 2.5, "portable_toilet": 1.6, "flag": 2.0, "gate": 20.0}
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
