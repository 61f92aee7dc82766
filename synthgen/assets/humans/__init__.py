"""Procedural, articulated, posed human meshes (no downloaded assets).

A person is a small skeleton of rigid bones (pelvis, spine, neck, head, upper
arms, forearms, hands, thighs, shins, feet).  Every body part is a lofted
mesh -- a stack of elliptical (or super-elliptical) rings with varying radii
-- attached rigidly to one bone, so posing is pure forward kinematics:
``vertex_world = R_bone @ vertex_local + t_bone``.

Clothing is realised as vertex colours on the lofted rings (stripes alternate
ring bands, checks use band plus sector parity); see :mod:`.body`.

Frames and units
----------------
Person-local frame: metres, origin on the ground (``z = 0`` is the shoe
sole) below the pelvis, which is midway between the ankles when standing;
``+z`` is up, the person faces ``+x`` and their left side is ``+y``.

The key invariant for animation: the number of vertices, the faces and the
vertex colours of every returned part depend only on the
:class:`Appearance`, never on the :class:`Pose`.  A renderer can therefore
animate a person by overwriting vertex positions (see :func:`posed_vertices`
and :class:`HumanRig`).

Modules
-------
:mod:`.appearance`   what a person looks like, palettes, sampling
:mod:`.pose`         poses, sampling, the gait (pose -> joint angles)
:mod:`.styles`       discrete options and the topology-fixing style
:mod:`.skeleton`     bones, rest layout, joints, rotations, forward kinematics
:mod:`.loft`         lofted-surface primitives
:mod:`.proportions`  build-dependent girth, widths and trunk profiles
:mod:`.pieces`       rigid pieces, colour slots, assembly per material
:mod:`.body`, :mod:`.head`, :mod:`.accessories`   the lofted components
:mod:`.template`     cached per-style templates, linear in the build
:mod:`.rig`          :class:`HumanRig`, :class:`PersonMesh` and the build functions
"""

from __future__ import annotations

from synthgen.core.labels import JOINT_NAMES

from .appearance import Appearance, sample_appearance
from .pieces import PART_MATERIALS
from .pose import POSE_KINDS, Pose, sample_pose
from .rig import HumanRig, PersonMesh, build_person, make_rig, person_to_world, posed_vertices
from .styles import ACCESSORIES, BOTTOM_STYLES, HAIR_STYLES, SLEEVES, TOP_PATTERNS

__all__ = [
    "JOINT_NAMES",
    "HAIR_STYLES",
    "TOP_PATTERNS",
    "SLEEVES",
    "BOTTOM_STYLES",
    "ACCESSORIES",
    "POSE_KINDS",
    "PART_MATERIALS",
    "Appearance",
    "Pose",
    "PersonMesh",
    "HumanRig",
    "sample_appearance",
    "sample_pose",
    "make_rig",
    "build_person",
    "posed_vertices",
    "person_to_world",
]
