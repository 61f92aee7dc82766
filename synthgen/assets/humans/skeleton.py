"""The skeleton: bones and their parents, rest layout, joints, rotations and forward kinematics.

Bones are rigid; a bone's frame is its rest origin plus a rotation.  Limb bones
point down (-z) in the rest pose, the person faces +x and their left is +y.
Lengths are in reference metres (a 1.75 m person) unless a function says otherwise.
"""

from __future__ import annotations

import math

import numpy as np

from synthgen.core.labels import JOINT_NAMES

from .pose import PoseAngles
from .styles import Style

REF_HEIGHT = 1.75  # all reference dimensions are for a 1.75 m person
HAIR_T = 0.012  # hair thickness on top of the skull (reference metres)
CAP_T = HAIR_T + 0.008  # cap shell thickness above the skull
SKULL_TOP = REF_HEIGHT - HAIR_T
HEAD_AX = (0.100, 0.078, 0.118)  # head half depth, half width, half height (reference metres)

#: Bone names in evaluation order (every parent before its children).
BONES: tuple[str, ...] = (
    "pelvis", "spine", "neck", "head",
    "l_upperarm", "l_forearm", "l_hand", "r_upperarm", "r_forearm", "r_hand",
    "l_thigh", "l_shin", "l_foot", "r_thigh", "r_shin", "r_foot")
BONE_INDEX: dict[str, int] = {name: i for i, name in enumerate(BONES)}
#: Parent bone index of every bone (-1 for the root, the pelvis).
PARENT = np.array([-1, 0, 1, 2, 1, 4, 5, 1, 7, 8, 0, 10, 11, 0, 13, 14])

_SIDES = (("l", 1.0), ("r", -1.0))  # side prefix and the sign of its y coordinate
_B = BONE_INDEX


def rest_bone_origins(sy: float, hy: float) -> np.ndarray:
    """(B, 3) float64 rest-pose bone origins for shoulder / hip joint half-widths ``sy`` / ``hy``."""
    rest = np.zeros((len(BONES), 3))
    rest[_B["pelvis"]] = (0.0, 0.0, 0.93)
    rest[_B["spine"]] = (0.0, 0.0, 1.04)
    rest[_B["neck"]] = (0.0, 0.0, 1.46)
    rest[_B["head"]] = (0.012, 0.0, SKULL_TOP - 0.118)
    for side, sg in _SIDES:
        rest[_B[side + "_upperarm"]] = (0.0, sg * sy, 1.41)
        rest[_B[side + "_forearm"]] = (0.0, sg * sy, 1.11)
        rest[_B[side + "_hand"]] = (0.0, sg * sy, 0.86)
        rest[_B[side + "_thigh"]] = (0.0, sg * hy, 0.93)
        rest[_B[side + "_shin"]] = (0.0, sg * hy, 0.50)
        rest[_B[side + "_foot"]] = (0.0, sg * hy, 0.075)
    return rest


def joint_table(style: Style) -> tuple[np.ndarray, np.ndarray]:
    """Where every :data:`~synthgen.core.labels.JOINT_NAMES` entry sits on the skeleton.

    Returns
    -------
    bones : (J,) int64
        Bone index of every joint.
    offsets : (J, 3) float64
        Bone-local offset (reference metres).
    """
    top = HAIR_T + 0.001 if style.hair_style != "bald" else 0.0  # just inside the hair shell
    if "cap" in style.accessories:
        top = CAP_T
    tab = {
        "head_top": ("head", (-0.008, 0.0, HEAD_AX[2] + top)),
        "head": ("head", (0.0, 0.0, 0.0)),
        "neck": ("neck", (0.0, 0.0, 0.0)),
        "pelvis": ("pelvis", (0.0, 0.0, 0.0)),
    }
    for side, name in (("l", "left"), ("r", "right")):
        tab[name + "_shoulder"] = (side + "_upperarm", (0.0, 0.0, 0.0))
        tab[name + "_elbow"] = (side + "_forearm", (0.0, 0.0, 0.0))
        tab[name + "_wrist"] = (side + "_hand", (0.0, 0.0, 0.0))
        tab[name + "_hand"] = (side + "_hand", (0.004, 0.0, -0.09))
        tab[name + "_hip"] = (side + "_thigh", (0.0, 0.0, 0.0))
        tab[name + "_knee"] = (side + "_shin", (0.0, 0.0, 0.0))
        tab[name + "_ankle"] = (side + "_foot", (0.0, 0.0, 0.0))
        tab[name + "_toe"] = (side + "_foot", (0.185, 0.0, -0.055))
        tab[name + "_heel"] = (side + "_foot", (-0.06, 0.0, -0.055))
    bones = np.array([_B[tab[n][0]] for n in JOINT_NAMES])
    offs = np.array([tab[n][1] for n in JOINT_NAMES], dtype=float)
    return bones, offs


# --------------------------------------------------------------------------------------------
# rotations
# --------------------------------------------------------------------------------------------


def rx(a: float) -> np.ndarray:
    """(3, 3) rotation about x by ``a`` radians."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def ry(a: float) -> np.ndarray:
    """(3, 3) rotation about y by ``a`` radians."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rz(a: float) -> np.ndarray:
    """(3, 3) rotation about z by ``a`` radians."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def flex(deg: float) -> np.ndarray:
    """Rotation that swings a downward-pointing bone forward (+x) by ``deg``."""
    return ry(-math.radians(deg))


def local_rotations(angles: PoseAngles) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Bone rotations relative to the parent for ``angles``.

    Returns
    -------
    local : (B, 3, 3) float64
        Local rotation of every bone (identity for the feet, see ``feet``).
    feet : dict of {"l", "r"} to (3, 3) float64
        Global foot rotations: feet follow the ground, not the shin.
    """
    L = np.broadcast_to(np.eye(3), (len(BONES), 3, 3)).copy()
    yaw, roll, lean = angles.yaw, angles.roll, angles.lean
    # the spine more than undoes the pelvis yaw: shoulders turn against the hips, as in walking
    L[_B["pelvis"]] = rz(yaw) @ rx(roll)
    L[_B["spine"]] = rz(-1.3 * yaw) @ rx(-roll) @ ry(lean)
    L[_B["neck"]] = rz(0.8 * yaw) @ ry(-0.5 * lean)
    L[_B["head"]] = ry(-0.4 * lean)
    for side, sg in _SIDES:
        ar = angles.arms[side]
        L[_B[side + "_upperarm"]] = rx(sg * math.radians(ar["abd"])) @ flex(ar["flex"])
        L[_B[side + "_forearm"]] = rx(sg * math.radians(ar.get("twist", 0.0))) @ flex(ar["elbow"])
        L[_B[side + "_hand"]] = flex(4.0) @ rx(-sg * math.radians(3.0))
        lg = angles.legs[side]
        L[_B[side + "_thigh"]] = flex(lg["flex"]) @ rx(sg * math.radians(lg["abd"]))
        L[_B[side + "_shin"]] = flex(-lg["knee"])
    # feet: global orientation (pitch psi, toe-out follows the pelvis yaw)
    feet = {}
    for side, sg in _SIDES:
        feet[side] = rz(yaw + sg * math.radians(7.0)) @ ry(-math.radians(angles.legs[side]["psi"]))
    return L, feet


def forward_kinematics(local: np.ndarray, feet: dict[str, np.ndarray], root: np.ndarray,
                       offsets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Global bone frames from local rotations.

    Parameters
    ----------
    local : (B, 3, 3) float64
        From :func:`local_rotations`.
    feet : dict of {"l", "r"} to (3, 3) float64
        Global foot rotations, which replace the chained ones.
    root : (3,) float64
        Position of the pelvis origin (metres).
    offsets : (B, 3) float64
        Rest offset of every bone origin from its parent's (metres).

    Returns
    -------
    R : (B, 3, 3) float64
        Global rotation of every bone.
    t : (B, 3) float64
        Global position of every bone origin (metres).
    """
    nb = len(BONES)
    R = np.empty((nb, 3, 3))
    t = np.empty((nb, 3))
    for i in range(nb):
        p = PARENT[i]
        if p < 0:
            R[i] = local[i]
            t[i] = root
            continue
        t[i] = t[p] + R[p] @ offsets[i]
        if i == _B["l_foot"]:
            R[i] = feet["l"]
        elif i == _B["r_foot"]:
            R[i] = feet["r"]
        else:
            R[i] = R[p] @ local[i]
    return R, t
