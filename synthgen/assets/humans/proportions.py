"""Build-dependent body proportions: girth factors, skeleton widths and the torso / pelvis profiles.

Everything here is (close to) linear in the build ``b`` in [0, 1], which lets
templates be lofted at builds 0 and 1 only and interpolated in between.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .loft import resample, smoothstep
from .skeleton import rest_bone_origins

#: A lofted trunk profile ``(z (R,), rx (R,), ry (R,), cx (R,), p)``: ring heights, semi-axes and
#: forward centre offsets in reference metres, and the super-ellipse exponent.
Profile = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float]


def girth(b: float) -> dict[str, float]:
    """Build-dependent proportions (all linear in ``b``, reference metres / degrees)."""
    return dict(
        g=0.86 + 0.36 * b,  # torso girth factor
        gl=0.90 + 0.26 * b,  # limb girth factor
        sy=0.172 + 0.022 * b,  # shoulder joint half-width
        hy=0.085 + 0.016 * b,  # hip joint half-width
        abd=5.0 + 9.0 * b,  # relaxed arm abduction
    )


@dataclass(frozen=True)
class Proportions:
    """The measurements every lofted piece of a person of build ``build`` is made from.

    Attributes
    ----------
    build : float
        Build in [0, 1].
    g, gl : float
        Torso and limb girth factors.
    sy, hy : float
        Shoulder and hip joint half-widths (reference metres).
    rest : (B, 3) float64
        Rest-pose bone origins (reference metres).
    torso, pelvis : Profile
        Ring profiles of the torso (spine bone) and of the pelvis, both bottom
        to top; also used to lay straps and bags on the body.
    """

    build: float
    g: float
    gl: float
    sy: float
    hy: float
    rest: np.ndarray
    torso: Profile
    pelvis: Profile


def _torso_profile(g: float, sy: float, b: float) -> Profile:
    # evenly spaced rings so stripes are even
    keys = np.array([
        # z,    rx,    ry,    cx
        [0.965, 0.122, 0.178, -0.006],
        [1.00, 0.112, 0.160, -0.002],
        [1.05, 0.104, 0.144, 0.000],
        [1.12, 0.104, 0.143, 0.004],
        [1.20, 0.113, 0.153, 0.010],
        [1.28, 0.122, 0.165, 0.013],
        [1.34, 0.120, 0.172, 0.008],
        [1.39, 0.106, 0.190, 0.000],
        [1.425, 0.090, 0.190, -0.004],
        [1.46, 0.068, 0.145, -0.006],
        [1.485, 0.045, 0.070, -0.006],
    ])
    zs, prof = resample(keys[:, 0], keys[:, 1:], 14)
    # the chest follows the shoulder width rather than the girth, the belly grows with the build
    w_sh = smoothstep(1.28, 1.40, zs)
    belly = b * 0.035 * np.exp(-((zs - 1.12) / 0.09) ** 2)
    rx = prof[:, 0] * (g * (1 - w_sh) + (0.93 + 0.15 * b) * w_sh) + belly
    ry = prof[:, 1] * (g * (1 - w_sh) + (sy / 0.172) * w_sh)
    cx = prof[:, 2] + belly * 0.6
    return (zs, rx, ry, cx, 2.4)


def _pelvis_profile(g: float) -> Profile:
    keys = np.array([
        [1.045, 0.094, 0.128, 0.000],
        [1.00, 0.103, 0.148, 0.000],
        [0.96, 0.110, 0.168, -0.006],
        [0.90, 0.112, 0.172, -0.012],
        [0.85, 0.098, 0.156, -0.010],
        [0.81, 0.070, 0.110, -0.006],
    ])
    return (keys[::-1, 0], keys[::-1, 1] * g, keys[::-1, 2] * g, keys[::-1, 3], 2.4)


def proportions(b: float) -> Proportions:
    """The :class:`Proportions` of build ``b`` in [0, 1]."""
    gd = girth(b)
    g, gl, sy, hy = gd["g"], gd["gl"], gd["sy"], gd["hy"]
    return Proportions(b, g, gl, sy, hy, rest_bone_origins(sy, hy), _torso_profile(g, sy, b), _pelvis_profile(g))
