"""Accessories worn on the trunk: backpack and crossbody bag, with straps laid on the body surface.

(The cap is in :mod:`.head`.)  Positions are rest-pose reference metres; all
accessories use the accessory colour slot and the ``"matte"`` material.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .loft import loft, zloft
from .pieces import SLOT_ACC, PieceList, SlotSpec
from .proportions import Proportions
from .styles import Style


def _surface_ray(pr: Proportions, origin: np.ndarray, dirs: np.ndarray, clearance: float) -> np.ndarray:
    """(N, 3) points where rays ``dirs`` (N, 3) from ``origin`` leave the torso/pelvis, pushed out by ``clearance``."""
    lo = np.zeros(len(dirs))
    hi = np.full(len(dirs), 0.6)

    def inside(t: np.ndarray) -> np.ndarray:
        p = origin[None, :] + t[:, None] * dirs
        res = np.zeros(len(t), dtype=bool)
        for zs, rx, ry, cx, pw in (pr.torso, pr.pelvis):
            z = p[:, 2]
            ok = (z >= zs[0]) & (z <= zs[-1])
            rxz, ryz, cxz = np.interp(z, zs, rx), np.interp(z, zs, ry), np.interp(z, zs, cx)
            lev = np.abs((p[:, 0] - cxz) / rxz) ** pw + np.abs(p[:, 1] / ryz) ** pw
            res |= ok & (lev < 1.0)
        return res

    # bisection on the ray parameter: assumes each ray leaves the trunk once within 0.6 m
    for _ in range(22):
        mid = 0.5 * (lo + hi)
        ins = inside(mid)
        lo = np.where(ins, mid, lo)
        hi = np.where(ins, hi, mid)
    return origin[None, :] + (lo + clearance)[:, None] * dirs


def _strap(pieces: PieceList, pr: Proportions, origin: Any, plane_u: Any, plane_w: Any, psi_deg: Any, width: float,
           col: SlotSpec, bone: str = "spine") -> None:
    """A flat strap lying on the torso along the loop ``cos psi * u + sin psi * w`` from ``origin``."""
    psi = np.radians(np.asarray(psi_deg, dtype=float))
    u = np.asarray(plane_u, float)
    w = np.asarray(plane_w, float)
    dirs = np.cos(psi)[:, None] * u[None, :] + np.sin(psi)[:, None] * w[None, :]
    pts = _surface_ray(pr, np.asarray(origin, float), dirs, 0.007)
    normal = np.cross(u, w)
    normal = normal / np.linalg.norm(normal)
    pieces.add(bone, loft(pts, np.full(len(pts), 0.004), np.full(len(pts), width), dirs, normal,
                          n_sect=4, p=2.0), col, "matte")


def add_backpack(pieces: PieceList, style: Style, pr: Proportions) -> None:
    """Add a rounded box on the upper back and two shoulder straps."""
    col = SLOT_ACC
    zs, rx, ry, cx, _ = pr.torso
    back = float(np.max(rx[(zs > 1.15) & (zs < 1.38)] - cx[(zs > 1.15) & (zs < 1.38)]))
    depth, half_w, z0, z1 = 0.062, 0.15 + 0.02 * pr.build, 1.02, 1.44
    xc = -(back + depth - 0.01)
    z = np.linspace(z0, z1, 8)
    tz = (z - 0.5 * (z0 + z1)) / (0.5 * (z1 - z0))
    round_ = np.clip(1.0 - np.abs(tz) ** 6, 0.05, 1.0) ** (1 / 6)
    rxp = depth * round_ * (1.0 - 0.15 * (tz > 0) * tz)
    ryp = half_w * round_
    pieces.add("spine", zloft(z, rxp, ryp, xc - 0.01 * tz, 0.0, n_sect=12, p=4.0), col, "matte")
    for sg in (1.0, -1.0):
        _strap(pieces, pr, (0.0, sg * 0.095 * pr.g, 1.24), (1.0, 0.0, 0.0), (0.0, 0.0, 1.0),
               np.linspace(-40.0, 150.0, 11), 0.022, col)


def add_bag(pieces: PieceList, style: Style, pr: Proportions) -> None:
    """Add a crossbody bag at the front of the right hip with its strap over the left shoulder."""
    col = SLOT_ACC
    yc = -0.10 * pr.g
    zc = 0.95
    pt = _surface_ray(pr, np.array([0.0, yc, zc]), np.array([[1.0, 0.0, 0.0]]), 0.0)[0]
    depth = 0.032
    xc = pt[0] + depth - 0.004
    z = np.linspace(zc - 0.09, zc + 0.09, 6)
    tz = (z - zc) / 0.09
    round_ = np.clip(1.0 - np.abs(tz) ** 6, 0.05, 1.0) ** (1 / 6)
    pieces.add("spine", zloft(z, depth * round_, 0.11 * round_, xc, yc, n_sect=10, p=4.0), col, "matte")
    beta = math.radians(32.0)
    w = np.array([0.0, math.sin(beta), math.cos(beta)])
    _strap(pieces, pr, (0.0, 0.0, 1.18), (1.0, 0.0, 0.0), w, np.linspace(-76.0, 238.0, 17), 0.016, col)
