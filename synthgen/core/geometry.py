"""Renderer-independent geometry shared by every builder and backend.

Every mesh that ends up in a rendered scene is a :class:`MeshPart`: triangles
with per-vertex sRGB colours, a semantic class and a material name.  Backends
(Cycles, raster) only ever see ``MeshPart`` lists, so two backends render the
exact same triangles.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import trimesh

from synthgen.core.materials import MATERIALS  # noqa: F401  (re-exported: the names a backend understands)


@dataclass
class MeshPart:
    """One piece of renderable geometry.

    Attributes
    ----------
    mesh : trimesh.Trimesh
        Triangles in world (or, before placement, object-local) metres, z up.
        ``mesh.visual.vertex_colors`` is an ``(V, 4)`` uint8 sRGB array.
    semantic : str
        A class name from :data:`synthgen.core.labels.CLASS_NAMES`.
    material : str
        One of :data:`synthgen.core.materials.MATERIALS`.
    """

    mesh: trimesh.Trimesh
    semantic: str
    material: str = "matte"

    def transformed(self, matrix: np.ndarray) -> "MeshPart":
        """Return a copy moved by a 4x4 homogeneous ``matrix``."""
        mesh = self.mesh.copy()
        mesh.apply_transform(matrix)
        return MeshPart(mesh, self.semantic, self.material)


@dataclass
class LightSpec:
    """A light source attached to a prop (lamp post, stall, stage).

    Attributes
    ----------
    kind : str
        ``"point"``, ``"spot"`` or ``"area"``.
    position : (3,) float
        World (or prop-local before placement) position in metres.
    direction : (3,) float
        Unit vector the light points along (spot/area); ignored for point.
    color : (3,) float
        Linear RGB in [0, 1].
    power_w : float
        Radiant power in watts, as Blender's light ``energy``.
    size_m : float
        Emitter radius (point/spot) or edge length (area) in metres.
    spot_angle_deg : float
        Full cone angle for spot lights.
    night_only : bool
        Only switched on when the sun is below the horizon.
    """

    kind: str
    position: np.ndarray
    direction: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, -1.0]))
    color: np.ndarray = field(default_factory=lambda: np.array([1.0, 0.85, 0.6]))
    power_w: float = 500.0
    size_m: float = 0.2
    spot_angle_deg: float = 60.0
    night_only: bool = True


def color_mesh(mesh: trimesh.Trimesh, rgb: tuple[float, float, float] | np.ndarray) -> trimesh.Trimesh:
    """Give every vertex of ``mesh`` one sRGB colour (components in [0, 1])."""
    rgba = np.empty((len(mesh.vertices), 4), dtype=np.uint8)
    rgba[:, :3] = np.clip(np.round(np.asarray(rgb, dtype=float)[:3] * 255.0), 0, 255)
    rgba[:, 3] = 255
    mesh.visual = trimesh.visual.ColorVisuals(mesh, vertex_colors=rgba)
    return mesh


def merge_parts(parts: list[MeshPart]) -> list[MeshPart]:
    """Merge parts that share (semantic, material) into one mesh each.

    Fewer, larger meshes are much cheaper for both Blender scene sync and
    raster draw calls.  Vertex colours are preserved.
    """
    groups: dict[tuple[str, str], list[trimesh.Trimesh]] = {}
    for part in parts:
        groups.setdefault((part.semantic, part.material), []).append(part.mesh)
    merged = []
    for (semantic, material), meshes in groups.items():
        merged.append(MeshPart(concatenate(meshes), semantic, material))
    return merged


def concatenate(meshes: list[trimesh.Trimesh]) -> trimesh.Trimesh:
    """Concatenate meshes keeping vertex colours (without trimesh's merging)."""
    vertices, faces, colors, offset = [], [], [], 0
    for mesh in meshes:
        vertices.append(np.asarray(mesh.vertices, dtype=np.float64))
        faces.append(np.asarray(mesh.faces, dtype=np.int64) + offset)
        colors.append(vertex_colors(mesh))
        offset += len(mesh.vertices)
    out = trimesh.Trimesh(np.concatenate(vertices), np.concatenate(faces), process=False)
    out.visual = trimesh.visual.ColorVisuals(out, vertex_colors=np.concatenate(colors))
    return out


def vertex_colors(mesh: trimesh.Trimesh) -> np.ndarray:
    """The ``(V, 4)`` uint8 vertex colours of ``mesh`` (grey if it has none)."""
    visual = mesh.visual
    if isinstance(visual, trimesh.visual.ColorVisuals) and visual.kind == "vertex":
        return np.asarray(visual.vertex_colors, dtype=np.uint8)
    if isinstance(visual, trimesh.visual.ColorVisuals) and visual.kind == "face":
        return np.asarray(visual.face_colors_to_vertex_colors() if hasattr(visual, "face_colors_to_vertex_colors") else visual.vertex_colors, dtype=np.uint8)
    return np.full((len(mesh.vertices), 4), 180, dtype=np.uint8)
