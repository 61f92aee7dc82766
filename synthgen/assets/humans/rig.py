"""Posed people: the reusable :class:`HumanRig`, :class:`PersonMesh` and the build functions.

Frames and units: the person-local frame is in metres, origin on the ground
(``z = 0`` is the shoe sole) below the pelvis, ``+z`` up, facing ``+x``, left
side ``+y``.  Vertex counts, faces and vertex colours depend only on the
:class:`~.appearance.Appearance`, never on the :class:`~.pose.Pose`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import trimesh

from synthgen.core.geometry import MeshPart, vertex_colors
from synthgen.core.labels import JOINT_NAMES

from .appearance import Appearance
from .pieces import PART_MATERIALS, slot_palette
from .pose import Pose, pose_angles
from .proportions import girth
from .skeleton import BONE_INDEX, PARENT, REF_HEIGHT, forward_kinematics, local_rotations
from .styles import Style
from .template import template


@dataclass
class PersonMesh:
    """A posed person.

    Attributes
    ----------
    parts : list of MeshPart
        Semantic ``"person"``; one part per material in
        :data:`PART_MATERIALS` order (``"skin"``, ``"fabric"``, ``"matte"`` --
        hair, shoes and accessories).  Vertex colours are ``(V, 4)`` uint8.
    joints : dict of str to (3,) float64
        :data:`JOINT_NAMES` -> position in metres, same frame as the mesh.
    footprint_radius : float
        Largest horizontal distance of any vertex from the person's vertical
        axis through the origin (metres).
    """

    parts: list[MeshPart]
    joints: dict[str, np.ndarray] = field(default_factory=dict)
    footprint_radius: float = 0.0


class HumanRig:
    """Rest-pose geometry and skeleton of one :class:`Appearance`.

    Building the rig does all appearance-dependent work once (geometry comes
    from per-style unit loft templates, scaled by height and interpolated by
    build; colours from the appearance's palette); :meth:`pose_vertices`
    then only runs forward kinematics, so animating many frames of one
    person is cheap.

    Parameters
    ----------
    appearance : Appearance

    Attributes
    ----------
    appearance : Appearance
    faces : list of (F_i, 3) int64 arrays
        One per part in :data:`PART_MATERIALS` order (shared, do not modify).
    colors : list of (V_i, 4) uint8 arrays
        sRGBA vertex colours per part.
    n_vertices : list of int
        Vertex count per part.
    n_triangles : int
        Total triangle count.
    s : float
        Height scale ``height / 1.75``.
    rest_origins : (B, 3) float64
        Rest-pose bone origins (metres, before the ground shift).
    offsets : (B, 3) float64
        Rest offset of every bone origin from its parent's (metres).
    abd_stand : float
        Relaxed sideways arm angle (degrees), which grows with the build.
    """

    def __init__(self, appearance: Appearance):
        self.appearance = a = appearance
        tpl = template(Style.of(appearance))
        self._tpl = tpl
        self.s = s = a.height / REF_HEIGHT
        b = a.build
        self.abd_stand = girth(b)["abd"]
        self._local = (tpl.local0 + b * tpl.dlocal) * s
        self.rest_origins = (tpl.rest0 + b * tpl.drest) * s
        parent_origins = np.where((PARENT >= 0)[:, None], self.rest_origins[np.maximum(PARENT, 0)], 0.0)
        self.offsets = self.rest_origins - parent_origins
        rgba = slot_palette(a)
        self._split_idx = np.cumsum(tpl.sizes)[:-1]
        self.colors = np.split(rgba[tpl.slots], self._split_idx)
        self.faces = tpl.faces
        self.n_vertices = list(tpl.sizes)
        self.n_triangles = int(sum(len(f) for f in tpl.faces))
        self._joint_offsets = tpl.joint_offsets * s

    def bone_transforms(self, pose: Pose) -> tuple[np.ndarray, np.ndarray]:
        """Forward kinematics (before the ground shift).

        Parameters
        ----------
        pose : Pose

        Returns
        -------
        R : (B, 3, 3) float64
            Global rotation of every bone (internal bone order).
        t : (B, 3) float64
            Global position of every bone origin (metres, person frame), with
            the pelvis at its rest height; :meth:`pose_vertices` and
            :meth:`build` then shift everything so the lowest vertex is at 0.
        """
        angles = pose_angles(pose, self.abd_stand)
        local, feet = local_rotations(angles)
        root = np.array([0.0, angles.sway, 0.0]) * self.s + self.rest_origins[BONE_INDEX["pelvis"]]
        return forward_kinematics(local, feet, root, self.offsets)

    def _posed_flat(self, pose: Pose) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        R, t = self.bone_transforms(pose)
        local = self._local
        out = np.empty_like(local)
        for a, e, bone in self._tpl.blocks:
            np.matmul(local[a:e], R[bone].T, out=out[a:e])
            out[a:e] += t[bone]
        # the planted foot touches the ground
        dz = -float(out[:, 2].min())
        out[:, 2] += dz
        t[:, 2] += dz
        return out, R, t

    def pose_vertices(self, pose: Pose) -> list[np.ndarray]:
        """Vertex positions of every part for ``pose``.

        Parameters
        ----------
        pose : Pose

        Returns
        -------
        list of (V_i, 3) float64 arrays
            One per part, in :data:`PART_MATERIALS` order; metres in the
            person-local frame, lowest vertex at ``z = 0``.  Sizes depend only
            on the appearance.
        """
        verts, _, _ = self._posed_flat(pose)
        return np.split(verts, self._split_idx)

    def joints(self, R: np.ndarray, t: np.ndarray) -> dict[str, np.ndarray]:
        """Joint positions ``{name: (3,) float64}`` (metres) from bone transforms ``R`` (B,3,3), ``t`` (B,3)."""
        bones = self._tpl.joint_bones
        pts = np.einsum("nij,nj->ni", R[bones], self._joint_offsets) + t[bones]
        return {name: pts[i] for i, name in enumerate(JOINT_NAMES)}

    def build(self, pose: Pose) -> PersonMesh:
        """Posed :class:`PersonMesh` (see :func:`build_person`)."""
        verts, R, t = self._posed_flat(pose)
        parts = []
        for mat, v, f, c in zip(PART_MATERIALS, np.split(verts, self._split_idx), self.faces, self.colors):
            parts.append(MeshPart(_trimesh(v, f, c), "person", mat))
        radius = float(np.sqrt((verts[:, 0] ** 2 + verts[:, 1] ** 2).max()))
        return PersonMesh(parts, self.joints(R, t), radius)


def _trimesh(vertices: np.ndarray, faces: np.ndarray, colors: np.ndarray) -> trimesh.Trimesh:
    # faces are copied: templates are shared between people and must never be modified
    mesh = trimesh.Trimesh(vertices=vertices, faces=faces.copy(), process=False, validate=False)
    mesh.visual = trimesh.visual.ColorVisuals(mesh, vertex_colors=colors)
    return mesh


def make_rig(appearance: Appearance) -> HumanRig:
    """Build the reusable rest-pose rig of ``appearance`` (see :class:`HumanRig`)."""
    return HumanRig(appearance)


def build_person(appearance: Appearance, pose: Pose) -> PersonMesh:
    """Build a posed, coloured person mesh.

    Parameters
    ----------
    appearance : Appearance
        Body, clothing and accessories; alone determines vertex counts, faces
        and vertex colours.
    pose : Pose
        Determines vertex positions only.

    Returns
    -------
    PersonMesh
        In the person-local frame: metres, origin on the ground under the
        pelvis, ``z`` up, facing ``+x``, left side ``+y``; the lowest vertex
        is at ``z = 0`` (the planted foot).  About 2,000-3,500 triangles;
        vertices float64, faces int64, colours (V, 4) uint8 sRGBA.
    """
    return HumanRig(appearance).build(pose)


def posed_vertices(appearance: Appearance, pose: Pose) -> list[np.ndarray]:
    """Only the vertex arrays of :func:`build_person` (same part order).

    For animation prefer ``rig = make_rig(appearance)`` once and
    ``rig.pose_vertices(pose)`` per frame.

    Parameters
    ----------
    appearance : Appearance
    pose : Pose

    Returns
    -------
    list of (V_i, 3) float64 arrays
        Metres, person-local frame, one per part in :data:`PART_MATERIALS` order.
    """
    return HumanRig(appearance).pose_vertices(pose)


def person_to_world(person: PersonMesh, position_xy: Any, heading_rad: float) -> PersonMesh:
    """Rotate ``person`` about z by ``heading_rad`` and move it to ``position_xy``.

    Parameters
    ----------
    person : PersonMesh
        In the person-local frame.
    position_xy : (2,) float
        World position of the local origin (metres); the ground stays at z=0.
    heading_rad : float
        Counter-clockwise rotation (radians); 0 keeps the person facing ``+x``.

    Returns
    -------
    PersonMesh
        New object (input unchanged) with world-space parts and joints;
        ``footprint_radius`` is unchanged (it is about the person's axis).
    """
    c, s = math.cos(heading_rad), math.sin(heading_rad)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    xy = np.asarray(position_xy, dtype=float).reshape(-1)
    shift = np.array([xy[0], xy[1], 0.0])
    parts = []
    for part in person.parts:
        v = np.asarray(part.mesh.vertices) @ rot.T + shift
        mesh = _trimesh(v, np.asarray(part.mesh.faces), vertex_colors(part.mesh))
        parts.append(MeshPart(mesh, part.semantic, part.material))
    joints = {k: rot @ np.asarray(v, dtype=float) + shift for k, v in person.joints.items()}
    return PersonMesh(parts, joints, person.footprint_radius)
