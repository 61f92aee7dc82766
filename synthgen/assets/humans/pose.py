"""Body poses (:class:`Pose`, :func:`sample_pose`) and the gait: pose -> joint angles."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields
from typing import Any

import numpy as np

from .styles import check_choice

POSE_KINDS: tuple[str, ...] = ("stand", "walk", "arms_raised")
_ARMS = ("left", "right", "both")


@dataclass
class Pose:
    """A body pose.

    Attributes
    ----------
    kind : str
        ``"stand"``, ``"walk"`` or ``"arms_raised"``.
    phase : float
        Gait phase in [0, 1) (wrapped).  0 and 0.5 are mid-stride with
        opposite legs forward: at 0 the left leg is forward.
    stride : float
        0..1 scale of the walking amplitude (0 = standing still).  A walking
        speed ``v`` (m/s) maps to roughly ``stride = clip(v / 1.4, 0, 1)``.
    arm_raise : float
        For ``"arms_raised"``: 0 (arms down) .. 1 (overhead).
    arms : str
        Which arms are raised: ``"left"``, ``"right"`` or ``"both"``.

    Raises
    ------
    UsageError
        For an unknown ``kind`` or ``arms`` (``stride`` and ``arm_raise`` are
        clipped to [0, 1] instead).
    """

    kind: str = "stand"
    phase: float = 0.0
    stride: float = 1.0
    arm_raise: float = 1.0
    arms: str = "both"

    def __post_init__(self) -> None:
        check_choice("kind", self.kind, POSE_KINDS)
        check_choice("arms", self.arms, _ARMS)
        self.phase = float(self.phase) % 1.0
        self.stride = float(np.clip(self.stride, 0.0, 1.0))
        self.arm_raise = float(np.clip(self.arm_raise, 0.0, 1.0))

    def to_dict(self) -> dict[str, Any]:
        """Return a JSON-safe dict."""
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> "Pose":
        """Inverse of :meth:`to_dict`; unknown keys raise ``KeyError``."""
        names = {f.name for f in fields(cls)}
        unknown = set(d) - names
        if unknown:
            raise KeyError(f"unknown Pose fields: {sorted(unknown)}")
        return cls(**d)


def sample_pose(rng: np.random.Generator) -> Pose:
    """Draw a pose: ~55% standing, ~35% walking at a random phase, ~10% arms raised.

    Parameters
    ----------
    rng : numpy.random.Generator
        Source of randomness.

    Returns
    -------
    Pose
        Walkers get a uniform phase and a stride in [0.55, 1]; raised arms are
        both (50%), left or right, raised by 0.6-1.
    """
    u = rng.random()
    if u < 0.55:
        return Pose("stand")
    if u < 0.90:
        return Pose("walk", phase=float(rng.random()), stride=float(rng.uniform(0.55, 1.0)))
    arms = str(rng.choice(["both", "left", "right"], p=[0.5, 0.25, 0.25]))
    return Pose("arms_raised", arm_raise=float(rng.uniform(0.6, 1.0)), arms=arms)


# --------------------------------------------------------------------------------------------
# gait
# --------------------------------------------------------------------------------------------

# periodic foot pitch keyframes (degrees, + = toes up) over the gait cycle of one leg
_FOOT_U = np.array([0.0, 0.08, 0.42, 0.52, 0.62, 0.72, 0.90, 1.0])
_FOOT_PSI = np.array([14.0, 0.0, 0.0, -12.0, -32.0, -18.0, 8.0, 14.0])


def _wrap_gauss(u: float, centre: float, width: float) -> float:
    """A Gaussian bump on the unit circle of phases (periodic in ``u`` with period 1)."""
    d = (u - centre + 0.5) % 1.0 - 0.5
    return math.exp(-(d / width) ** 2)


@dataclass
class PoseAngles:
    """Joint angles of one pose, the input of :func:`.skeleton.local_rotations`.

    Attributes
    ----------
    arms : dict of {"l", "r"} to dict of str to float
        Per side, degrees: ``flex`` (forward swing), ``abd`` (sideways), ``elbow``
        and optionally ``twist`` (forearm roll).
    legs : dict of {"l", "r"} to dict of str to float
        Per side, degrees: ``flex`` (hip), ``abd``, ``knee`` and ``psi`` (foot
        pitch, + = toes up).
    yaw, roll, lean : float
        Pelvis yaw, pelvis roll and forward lean of the spine (radians).
    sway : float
        Sideways pelvis shift (reference metres, scaled with the height).
    """

    arms: dict[str, dict[str, float]]
    legs: dict[str, dict[str, float]]
    yaw: float = 0.0
    roll: float = 0.0
    lean: float = 0.0
    sway: float = 0.0


def pose_angles(pose: Pose, abd_stand: float) -> PoseAngles:
    """Joint angles of ``pose`` for a person whose relaxed arm abduction is ``abd_stand`` degrees."""
    abd = abd_stand
    arm = {"l": dict(flex=3.0, abd=abd, elbow=12.0), "r": dict(flex=3.0, abd=abd, elbow=12.0)}
    leg = {"l": dict(flex=0.0, abd=2.0, knee=2.0, psi=0.0), "r": dict(flex=0.0, abd=2.0, knee=2.0, psi=0.0)}
    yaw = roll = lean = sway = 0.0
    if pose.kind == "walk":
        st = pose.stride
        for side, off in (("l", 0.0), ("r", 0.5)):
            u = (pose.phase + off) % 1.0
            c = math.cos(2 * math.pi * u)
            # knee: small flexion at heel strike (loading), large in swing
            knee = 14.0 * _wrap_gauss(u, 0.14, 0.09) + 58.0 * _wrap_gauss(u, 0.72, 0.13)
            leg[side] = dict(flex=st * (4.0 + 22.0 * c), abd=2.0, knee=2.0 + st * knee,
                             psi=st * float(np.interp(u, _FOOT_U, _FOOT_PSI)))
            # arms swing against the leg of their side
            arm[side] = dict(flex=3.0 - st * 17.0 * c, abd=abd + 2.0 * st,
                             elbow=12.0 + st * (4.0 + 12.0 * max(0.0, -c)))
        c0 = math.cos(2 * math.pi * pose.phase)
        yaw = -math.radians(5.0) * st * c0
        roll = math.radians(2.5) * st * math.sin(2 * math.pi * pose.phase)
        sway = 0.012 * st * math.sin(2 * math.pi * pose.phase)
        lean = math.radians(4.0) * st
    elif pose.kind == "arms_raised":
        r = pose.arm_raise
        sides = ("l", "r") if pose.arms == "both" else (pose.arms[0],)
        for side in sides:
            arm[side] = dict(flex=3.0 + 9.0 * r, abd=abd + r * (138.0 - abd), elbow=12.0 + 13.0 * r, twist=30.0 * r)
    return PoseAngles(arm, leg, yaw, roll, lean, sway)
