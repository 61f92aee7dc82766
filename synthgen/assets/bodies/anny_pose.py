"""The existing :class:`~synthgen.assets.humans.Pose` as local rotations of anny's rig (numpy only).

One pose model drives stills and sequences: :func:`synthgen.assets.humans.pose.pose_angles`
turns a pose (stand / walk at a gait phase and stride / arms raised) into hip, knee, ankle,
shoulder and elbow angles and a pelvis yaw; here those angles become rotation vectors of
anny's bones in its ``local-ref`` parameterisation (axes world-aligned at the reference
pose, carried by the parent).  anny's frame: metres, ``+z`` up, the body faces ``-y``,
its left side (``.L`` bones) is at ``+x``.

Signs, verified on the rig: ``-x`` on ``upperleg01`` / ``upperarm01`` swings the limb
forward, ``+x`` on ``lowerleg01`` bends the knee, ``-x`` on ``foot`` lifts the toes, ``+y``
moves a left limb towards the body (``-y`` a right one), ``+z`` on a spine bone turns it
to its left.
"""

from __future__ import annotations

import math

import numpy as np

from synthgen.assets.humans.pose import Pose, pose_angles

#: Angles of anny's reference pose (degrees): arms abducted ~40 deg, elbows bent ~42 deg,
#: legs abducted ~6 deg, thighs 4 deg forward, knees bent ~8 deg.
REF_ARM_ABD, REF_ELBOW, REF_LEG_ABD, REF_HIP_FLEX, REF_KNEE = 40.0, 42.0, 6.0, 4.0, 8.5
_SIDE = {"l": ("L", 1.0), "r": ("R", -1.0)}


def _rx(deg: float) -> np.ndarray:
    return np.array([math.radians(deg), 0.0, 0.0])


def relaxed_abduction(weight: float, muscle: float) -> float:
    """Sideways angle (degrees) at which the arms hang clear of the torso: wider for heavier builds."""
    return 9.0 + 16.0 * float(weight) + 6.0 * float(muscle)


def pose_rotvecs(pose: Pose, abd_stand: float, variation: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """Rotation vectors of anny bones (radians, ``local-ref`` axes) for ``pose``.

    Parameters
    ----------
    pose : Pose
    abd_stand : float
        Relaxed arm abduction in degrees (see :func:`relaxed_abduction`).
    variation : (4,) float, optional
        A person's small standing variation in [-1, 1]: head turn, head nod, arm swing,
        weight on one leg.

    Returns
    -------
    dict of str to (3,) float64
        Bone label -> rotation vector; ``"root"`` holds the pelvis yaw about ``+z``.
    """
    a = pose_angles(pose, abd_stand)
    var = np.zeros(4) if variation is None else np.asarray(variation, dtype=float)
    still = 1.0 - (pose.stride if pose.kind == "walk" else 0.0)
    out: dict[str, np.ndarray] = {}
    for side, (s, sign) in _SIDE.items():
        arm, leg = a.arms[side], a.legs[side]
        flex = arm["flex"] + 4.0 * still * var[2] * sign
        # abduction about y first, then the forward swing about x (world-aligned axes compose left)
        out[f"upperarm01.{s}"] = _compose(_rx(-flex), np.array([0.0, sign * math.radians(REF_ARM_ABD - arm["abd"]),
                                                                 0.0]))
        # the elbow hinge is perpendicular to the (reference, abducted) upper arm and to y
        hinge = np.array([math.cos(math.radians(REF_ARM_ABD)), 0.0, sign * math.sin(math.radians(REF_ARM_ABD))])
        out[f"lowerarm01.{s}"] = -hinge * math.radians(arm["elbow"] - REF_ELBOW)
        if "twist" in arm:
            out[f"lowerarm02.{s}"] = np.array([0.0, 0.0, -sign * math.radians(arm["twist"])])
        knee = leg["knee"] + (8.0 * still * max(0.0, sign * var[3]))
        out[f"upperleg01.{s}"] = _compose(_rx(-(leg["flex"] - REF_HIP_FLEX)),
                                          np.array([0.0, sign * math.radians(REF_LEG_ABD - leg["abd"]), 0.0]))
        out[f"lowerleg01.{s}"] = _rx(max(-3.0, knee - REF_KNEE))
        out[f"foot.{s}"] = _rx(-leg["psi"])
    # the pelvis turns with the stepping leg and the chest counter-rotates
    out["root"] = np.array([0.0, 0.0, a.yaw])
    out["spine02"] = np.array([math.degrees(a.lean) * 0.5, 0.0, -1.8 * math.degrees(a.yaw)]) * math.pi / 180
    out["spine04"] = np.array([a.lean * 0.5, 0.0, 0.0])
    out["head"] = np.array([math.radians(6.0 + 6.0 * var[1] * still), 0.0, math.radians(14.0 * var[0] * still)])
    return out


def _compose(first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """Rotation vector of ``R(first) @ R(second)``."""
    from scipy.spatial.transform import Rotation

    return (Rotation.from_rotvec(first) * Rotation.from_rotvec(second)).as_rotvec()


def batch_rotvecs(poses: list[Pose], abd: np.ndarray, variations: np.ndarray,
                  bone_index: dict[str, int], n_bones: int) -> np.ndarray:
    """(N, n_bones, 3) float64 rotation vectors of N people (zeros = reference pose); index 0 = root yaw."""
    out = np.zeros((len(poses), n_bones, 3))
    for i, pose in enumerate(poses):
        for name, rv in pose_rotvecs(pose, float(abd[i]), variations[i]).items():
            out[i, 0 if name == "root" else bone_index[name]] = rv
    return out
