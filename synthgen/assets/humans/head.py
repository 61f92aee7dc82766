"""The head and what covers it: the skull with face markings, hair styles and the cap.

Hair and cap are shells lofted over the skull ellipsoid :data:`.skeleton.HEAD_AX`,
from the crown down to a per-sector polar angle.  Positions are rest-pose
reference metres.
"""

from __future__ import annotations

import math

import numpy as np

from .loft import loft, rings_mesh, unit_ring
from .pieces import SLOT_ACC, SLOT_EYE, SLOT_HAIR, SLOT_LIP, SLOT_SKIN, PieceList
from .proportions import Proportions
from .skeleton import BONE_INDEX, CAP_T, HAIR_T, HEAD_AX
from .styles import Style


def _head_centre(pr: Proportions) -> np.ndarray:
    return pr.rest[BONE_INDEX["head"]]


def add_head(pieces: PieceList, pr: Proportions) -> None:
    """Add the skull with a nose and brow ridge, darker eyes and lips (skin material)."""
    ax, ay, az = HEAD_AX
    hc = _head_centre(pr)
    n = 13
    theta = np.linspace(0.0, np.pi, n + 2)[1:-1]  # polar angle from the top
    zn = np.cos(theta)
    sinp = np.sin(theta)
    lower = np.clip(-zn, 0.0, 1.0)
    rx = ax * sinp * (1.0 - 0.12 * lower ** 2)
    ry = ay * sinp * (1.0 - 0.30 * lower ** 1.5)
    cx = 0.012 * lower - 0.008 * np.clip(zn, 0, 1)  # jaw forward, back of skull back
    n_sect = 14
    cu, su = unit_ring(n_sect, 2.0)
    ring = np.empty((n, n_sect, 3))
    ring[..., 0] = hc[0] + cx[:, None] + rx[:, None] * cu[None, :]
    ring[..., 1] = hc[1] + ry[:, None] * su[None, :]
    ring[..., 2] = hc[2] + az * zn[:, None]
    # nose ridge on the front sector, brow ridge
    nose = np.exp(-((zn + 0.12) / 0.16) ** 2) * 0.016
    ring[:, 0, 0] += nose
    brow = np.exp(-((zn - 0.18) / 0.10) ** 2) * 0.006
    ring[:, [1, n_sect - 1], 0] += brow[:, None]
    top = hc + (0.0 - 0.008, 0.0, az)
    chin = hc + (0.012 + 0.004, 0.0, -az)
    mesh = rings_mesh(ring[::-1], chin, top)  # bottom -> top
    verts = mesh[0]
    # colours: skin with darker eyes / lips on the face
    col = np.full(len(verts), SLOT_SKIN, dtype=np.int64)
    rel = verts - hc
    front = rel[:, 0] > 0.6 * ax
    zr = rel[:, 2] / az
    eyes = front & (np.abs(zr - 0.05) < 0.08) & (np.abs(np.abs(rel[:, 1]) - 0.032) < 0.02)
    lips = front & (np.abs(zr + 0.48) < 0.07) & (np.abs(rel[:, 1]) < 0.025)
    col[eyes] = SLOT_EYE
    col[lips] = SLOT_LIP
    pieces.add("head", mesh, col, "skin")


def _hair_shell(pr: Proportions, theta_end: np.ndarray, offset: np.ndarray, n_rings: int, hang: float,
                n_sect: int = 16) -> tuple[np.ndarray, np.ndarray]:
    """Rings ``(n_rings, n_sect, 3)`` and crown point ``(3,)`` of a shell from the crown to ``theta_end(phi)``.

    Polar angles beyond 90 degrees hang straight down by ``hang`` * az
    per 90 degrees (long hair).  ``offset`` (n_rings,) is the thickness.
    """
    ax, ay, az = HEAD_AX
    hc = _head_centre(pr)
    t = np.linspace(0.0, 1.0, n_rings + 1)[1:]
    th = t[:, None] * theta_end[None, :]  # (R, S)
    phi = 2.0 * np.pi * np.arange(n_sect) / n_sect
    cp, sp = np.cos(phi)[None, :], np.sin(phi)[None, :]
    thc = np.minimum(th, np.pi / 2)
    st, ct = np.sin(thc), np.cos(thc)
    o = offset[:, None]
    x = (ax + o) * st * cp - 0.008 * ct
    y = (ay + o) * st * sp
    z = (az + o) * ct
    extra = np.maximum(th - np.pi / 2, 0.0) / (np.pi / 2)
    shrink = 1.0 - 0.12 * extra
    x = np.where(extra > 0, ((ax + o) * cp - 0.015 * extra) * shrink, x)
    y = np.where(extra > 0, (ay + o) * sp * shrink, y)
    z = np.where(extra > 0, -extra * hang * az, z)
    ring = np.stack([x + hc[0], y + hc[1], z + hc[2]], axis=-1)
    top = hc + (-0.008, 0.0, az + offset[0])
    return ring, top


def add_hair(pieces: PieceList, style: Style, pr: Proportions) -> None:
    """Add the hair of ``style`` (nothing for bald): a shell, plus a tail for ``"ponytail"``."""
    if style.hair_style == "bald":
        return
    hair = SLOT_HAIR
    n_sect = 16
    aphi = np.abs(((2.0 * np.pi * np.arange(n_sect) / n_sect) + np.pi) % (2 * np.pi) - np.pi)  # 0 front, pi back
    deg = np.degrees(aphi)
    # where the hair ends, by direction: the face stays free, long hair falls below the neck at the back
    if style.hair_style == "long":
        theta_end = np.radians(np.interp(deg, [0, 40, 60, 80, 110, 180], [52, 58, 90, 150, 175, 182]))
        hang = 1.25
    else:
        theta_end = np.radians(np.interp(deg, [0, 40, 70, 100, 140, 180], [50, 58, 88, 100, 112, 118]))
        hang = 0.0
    n_rings = 7
    t = np.linspace(0.0, 1.0, n_rings + 1)[1:]
    offset = HAIR_T * (1.0 - t ** 5) + 0.0015
    if style.hair_style == "long":
        offset = HAIR_T * (1.0 - 0.5 * t ** 3) + 0.0015
    ring, top = _hair_shell(pr, theta_end, offset, n_rings, hang, n_sect)
    pieces.add("head", rings_mesh(ring, top, None), hair, "matte")
    if style.hair_style == "ponytail":
        ax, ay, az = HEAD_AX
        hc = _head_centre(pr)
        start = hc + (-ax - 0.004, 0.0, 0.25 * az)
        end = hc + (-ax - 0.07, 0.0, -1.55 * az)
        u = np.linspace(0.0, 1.0, 6)
        centres = start[None, :] + u[:, None] * (end - start)[None, :]
        centres[:, 0] -= 0.03 * np.sin(np.pi * u)  # bulge away from the neck
        d = (end - start) / np.linalg.norm(end - start)
        a1 = np.cross((0.0, 1.0, 0.0), d)
        r = np.array([0.022, 0.026, 0.030, 0.027, 0.020, 0.010])
        pieces.add("head", loft(centres, r, r * 0.8, a1, (0.0, 1.0, 0.0), n_sect=8), hair, "matte")


def add_cap(pieces: PieceList, style: Style, pr: Proportions) -> None:
    """Add a cap: a shell over the skull (covering any hair) and a visor in front."""
    col = SLOT_ACC
    n_sect = 16
    n_rings = 5
    offset = np.full(n_rings, CAP_T)
    theta_end = np.full(n_sect, np.radians(76.0))
    ring, top = _hair_shell(pr, theta_end, offset, n_rings, 0.0, n_sect)
    pieces.add("head", rings_mesh(ring, top, None), col, "matte")
    ax, ay, az = HEAD_AX
    hc = _head_centre(pr)
    zb = hc[2] + (az + offset[0]) * math.cos(np.radians(76.0)) + 0.004
    # visor: a flat, slightly tilted disc in front of the forehead
    vx = np.linspace(-0.5, 1.0, 6)
    half_w = 0.078 * np.sqrt(np.clip(1.0 - ((vx - 0.25) / 0.78) ** 2, 0.0, 1.0)) + 0.002
    centres = np.stack([hc[0] + ax * 0.78 + 0.075 * vx, np.zeros_like(vx), zb - 0.018 * np.clip(vx, 0, 1)], axis=1)
    pieces.add("head", loft(centres, np.full(6, 0.005), half_w, (0.0, 0.0, 1.0), (0.0, 1.0, 0.0), n_sect=6,
                            p=3.0), col, "matte")
