"""Tiny hand-made scenes for tests and for checking a backend by hand (numpy/trimesh only).

Geometry whose ground truth is known analytically: axis-aligned quads (walls, ground) and box
"people", plus a bare :class:`synthgen.scene.Scene` around a given camera.
"""

from __future__ import annotations

import numpy as np
import trimesh

from .camera import Camera
from .geometry import MeshPart, color_mesh
from .scene import PersonGeometry, Scene
from .timeofday import Site


def bare_scene(camera: Camera, sun_elevation: float = 40.0) -> Scene:
    """A scene with only a camera and a sun (no preset geometry, no people)."""
    return Scene(preset={"name": "test"}, seed=0, camera=camera, hour=12.0, sun_elevation=sun_elevation,
                 sun_azimuth=180.0, site=Site(), people=[], frames=[[]])


def quad(corners, semantic: str = "building", color=(0.5, 0.5, 0.5)) -> MeshPart:
    """A two-triangle quad through four (x, y, z) ``corners`` in order."""
    mesh = trimesh.Trimesh(np.asarray(corners, dtype=float), [[0, 1, 2], [0, 2, 3]], process=False)
    return MeshPart(color_mesh(mesh, color), semantic, "matte")


def wall(x: float, half: float = 50.0) -> MeshPart:
    """A wall in the plane world x = ``x``, facing a camera on the -x side."""
    return quad([[x, -half, -half], [x, half, -half], [x, half, half], [x, -half, half]])


def ground(size: float = 400.0) -> MeshPart:
    """A square of ground at z = 0 centred on the origin."""
    s = size / 2
    return quad([[-s, -s, 0], [s, -s, 0], [s, s, 0], [-s, s, 0]], "ground", (0.3, 0.4, 0.2))


def box_person(pid: int, centre, size) -> PersonGeometry:
    """An axis-aligned box standing in for person ``pid`` (instance id)."""
    box = trimesh.creation.box(extents=size)
    box.apply_translation(centre)
    color_mesh(box, (0.8, 0.2, 0.2))
    return PersonGeometry(pid, np.asarray(box.vertices), np.asarray(box.faces),
                          np.asarray(box.visual.vertex_colors), np.zeros(len(box.faces), dtype=np.int64),
                          ["matte"], {})
