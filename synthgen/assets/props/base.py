"""Building blocks of every prop: the placed result, the mesh-part builder, mesh primitives, transforms.

All primitives return ``trimesh.Trimesh`` built with ``process=False`` (vertex
order is part of the output) in metres, z up.  Colours are sRGB in ``[0, 1]``.
The palettes here are the ones several topics share; a topic's own palettes
live in its module.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import trimesh

from synthgen.core.geometry import LightSpec, MeshPart, color_mesh, concatenate
from synthgen.core.polygons import polygon_area

__all__ = ["PropGeometry", "MeshBuilder"]

# shared palettes (sRGB 0-1)
GALVANISED = (0.64, 0.66, 0.68)
CONCRETE = (0.56, 0.55, 0.52)
WOOD = (0.55, 0.38, 0.22)
DARK_METAL = (0.16, 0.17, 0.18)
STRIPES = ((0.78, 0.12, 0.12), (0.12, 0.28, 0.66), (0.10, 0.45, 0.22), (0.95, 0.62, 0.08), (0.20, 0.20, 0.22))
BANNERS = ((0.85, 0.16, 0.38), (0.10, 0.36, 0.72), (0.98, 0.72, 0.10), (0.15, 0.55, 0.45), (0.45, 0.18, 0.62), (0.92, 0.42, 0.10))
GREENS = ((0.20, 0.36, 0.14), (0.26, 0.42, 0.16), (0.16, 0.30, 0.12), (0.30, 0.40, 0.18), (0.22, 0.33, 0.20))
WARM_LIGHT = np.array([1.0, 0.78, 0.52])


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
        Convex, counter-clockwise polygons in world xy (metres) that people
        must not stand in.
    height : float
        Top of the prop above the ground in metres.
    """

    parts: list[MeshPart]
    lights: list[LightSpec] = field(default_factory=list)
    footprints: list[np.ndarray] = field(default_factory=list)
    height: float = 0.0

    @property
    def triangle_count(self) -> int:
        """Number of triangles over all parts."""
        return int(sum(len(p.mesh.faces) for p in self.parts))


# --------------------------------------------------------------------------
# mesh primitives
# --------------------------------------------------------------------------
def make_mesh(vertices, faces) -> trimesh.Trimesh:
    """Unprocessed mesh from ``(V, 3)`` vertices and ``(F, 3)`` faces (vertex order kept)."""
    return trimesh.Trimesh(np.asarray(vertices, dtype=np.float64), np.asarray(faces, dtype=np.int64), process=False)


def box(extents, center=(0.0, 0.0, 0.0), yaw: float = 0.0) -> trimesh.Trimesh:
    """Axis-aligned (optionally yawed) box with ``extents`` centred at ``center``."""
    m = np.eye(4)
    if yaw:
        c, s = math.cos(yaw), math.sin(yaw)
        m[:2, :2] = [[c, -s], [s, c]]
    m[:3, 3] = center
    tm = trimesh.creation.box(extents=extents, transform=m)
    return make_mesh(tm.vertices, tm.faces)


def obox(extents, center, rot: np.ndarray) -> trimesh.Trimesh:
    """Box with ``extents`` centred at ``center``, rotated by the 3x3 ``rot``."""
    m = np.eye(4)
    m[:3, :3] = rot
    m[:3, 3] = center
    tm = trimesh.creation.box(extents=extents, transform=m)
    return make_mesh(tm.vertices, tm.faces)


def slab(corners, thickness: float = 0.02) -> trimesh.Trimesh:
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
    return make_mesh(np.vstack([top, bot]), faces)


def quad_slab(origin, u, v, thickness: float = 0.02) -> trimesh.Trimesh:
    """Slab over the parallelogram ``origin + [0,1]u + [0,1]v``."""
    o, u, v = (np.asarray(a, dtype=float) for a in (origin, u, v))
    return slab([o, o + u, o + u + v, o + v], thickness)


def axis_frame(axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors orthogonal to ``axis`` and to each other."""
    a = axis / np.linalg.norm(axis)
    ref = np.array([0.0, 0.0, 1.0]) if abs(a[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    u = np.cross(a, ref)
    u /= np.linalg.norm(u)
    return u, np.cross(a, u)


def tube(p0, p1, r0: float, r1: float | None = None, sides: int = 6, caps: bool = False) -> trimesh.Trimesh:
    """Tube (optionally tapered) from ``p0`` to ``p1``; open ends unless ``caps``."""
    p0, p1 = np.asarray(p0, dtype=float), np.asarray(p1, dtype=float)
    r1 = r0 if r1 is None else r1
    u, v = axis_frame(p1 - p0)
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
    return make_mesh(verts, faces)


def lathe(radii, heights, sections: int = 12, center=(0.0, 0.0), cap_bottom=True, cap_top=True,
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
    return make_mesh(verts, faces)


def noise_dirs(rng: np.random.Generator, n: int = 5, freq: float = 2.5):
    """Random plane waves (directions, phases, amplitudes) that make lumpy foliage spheres."""
    return rng.normal(size=(n, 3)) * freq, rng.uniform(0, 2 * np.pi, n), rng.uniform(0.5, 1.0, n)


def colored(mesh: trimesh.Trimesh, rgb) -> trimesh.Trimesh:
    """``mesh`` with every vertex coloured ``rgb`` (sRGB 0-1)."""
    return color_mesh(mesh, rgb)


def vertex_colored(mesh: trimesh.Trimesh, rgb_per_vertex: np.ndarray) -> trimesh.Trimesh:
    """Give ``mesh`` one sRGB colour per vertex, ``(V, 3)`` in ``[0, 1]``."""
    rgba = np.empty((len(mesh.vertices), 4), dtype=np.uint8)
    rgba[:, :3] = np.clip(np.round(np.asarray(rgb_per_vertex, dtype=float) * 255.0), 0, 255)
    rgba[:, 3] = 255
    mesh.visual = trimesh.visual.ColorVisuals(mesh, vertex_colors=rgba)
    return mesh


def shade(rgb, f: float) -> tuple[float, float, float]:
    """``rgb`` scaled by ``f``, clipped to ``[0, 1]``."""
    return tuple(float(np.clip(c * f, 0.0, 1.0)) for c in rgb)


# --------------------------------------------------------------------------
# the part builder
# --------------------------------------------------------------------------
class MeshBuilder:
    """Collects coloured meshes grouped by (semantic, material)."""

    def __init__(self) -> None:
        self.groups: dict[tuple[str, str], list[trimesh.Trimesh]] = {}

    def add(self, mesh: trimesh.Trimesh, rgb, semantic: str, material: str = "matte") -> None:
        """Add ``mesh`` coloured ``rgb`` (``None``: keep its vertex colours) to its group."""
        if rgb is not None:
            color_mesh(mesh, rgb)
        self.groups.setdefault((semantic, material), []).append(mesh)

    def extend(self, other: "MeshBuilder", matrices: list[np.ndarray] | None = None) -> None:
        """Add every group of ``other``, optionally instanced by 4x4 ``matrices``."""
        for key, meshes in other.groups.items():
            merged = concatenate(meshes)
            if matrices is None:
                self.groups.setdefault(key, []).append(merged)
            else:
                self.groups.setdefault(key, []).append(instances(merged, matrices))

    def parts(self, matrix: np.ndarray | None = None) -> list[MeshPart]:
        """One merged part per group, moved by the 4x4 ``matrix`` if given."""
        out = []
        for (semantic, material), meshes in self.groups.items():
            mesh = concatenate(meshes)
            if matrix is not None:
                transform_inplace(mesh, matrix)
            out.append(MeshPart(mesh, semantic, material))
        return out


# --------------------------------------------------------------------------
# placement transforms and footprint helpers
# --------------------------------------------------------------------------
def transform_inplace(mesh: trimesh.Trimesh, matrix: np.ndarray) -> None:
    """Move ``mesh`` by the 4x4 ``matrix``, keeping its vertex colours."""
    colors = np.asarray(mesh.visual.vertex_colors, dtype=np.uint8).copy()
    v = np.asarray(mesh.vertices)
    mesh.vertices = v @ matrix[:3, :3].T + matrix[:3, 3]
    mesh.visual = trimesh.visual.ColorVisuals(mesh, vertex_colors=colors)


def instances(mesh: trimesh.Trimesh, matrices: list[np.ndarray]) -> trimesh.Trimesh:
    """Concatenate copies of ``mesh`` moved by each 4x4 of ``matrices``."""
    v = np.asarray(mesh.vertices)
    f = np.asarray(mesh.faces)
    c = np.asarray(mesh.visual.vertex_colors, dtype=np.uint8)
    verts = [v @ m[:3, :3].T + m[:3, 3] for m in matrices]
    faces = [f + i * len(v) for i in range(len(matrices))]
    out = make_mesh(np.concatenate(verts), np.concatenate(faces))
    out.visual = trimesh.visual.ColorVisuals(out, vertex_colors=np.tile(c, (len(matrices), 1)))
    return out


def placement_matrix(x: float, y: float, yaw_rad: float, z: float = 0.0) -> np.ndarray:
    """4x4 matrix: rotate by ``yaw_rad`` about +z, then translate to ``(x, y, z)``."""
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    m = np.eye(4)
    m[:2, :2] = [[c, -s], [s, c]]
    m[:3, 3] = [x, y, z]
    return m


def rot_x(angle: float) -> np.ndarray:
    """3x3 rotation by ``angle`` (radians) about +x."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_z(angle: float) -> np.ndarray:
    """3x3 rotation by ``angle`` (radians) about +z."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rect(x0: float, y0: float, x1: float, y1: float) -> np.ndarray:
    """``(4, 2)`` counter-clockwise axis-aligned rectangle."""
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=float)


def ccw(poly: np.ndarray) -> np.ndarray:
    """``poly`` ``(K, 2)`` in counter-clockwise order."""
    poly = np.asarray(poly, dtype=float)
    return poly[::-1].copy() if polygon_area(poly, signed=True) < 0 else poly


def segment_rect(p0, p1, half_width: float, extend: float) -> np.ndarray:
    """``(4, 2)`` CCW rectangle around the segment ``p0``-``p1``, widened and lengthened at both ends."""
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    d = (p1 - p0) / np.linalg.norm(p1 - p0)
    n = np.array([-d[1], d[0]])
    a, b = p0 - d * extend, p1 + d * extend
    return ccw(np.array([a - n * half_width, b - n * half_width, b + n * half_width, a + n * half_width]))
