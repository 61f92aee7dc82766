"""Materials and small parts shared by the indoor props: palettes, legs, cabinet fronts, screens, clutter.

Furniture stands in the local frame of :mod:`synthgen.assets.props`: origin at
the footprint centre on the floor, front towards local ``-y``, back (the wall
side) at ``+y``.  Every helper adds coloured meshes to a
:class:`~synthgen.assets.props.base.MeshBuilder` as ``prop`` geometry.
"""

from __future__ import annotations

import math

import numpy as np

from .base import MeshBuilder, box, lathe, obox, rot_z, tube
from .params import pick

# palettes (sRGB 0-1)
WOODS = ((0.55, 0.38, 0.22), (0.38, 0.24, 0.14), (0.72, 0.56, 0.38), (0.26, 0.17, 0.11), (0.80, 0.68, 0.50),
         (0.62, 0.44, 0.28))
PAINTED = ((0.90, 0.89, 0.86), (0.15, 0.15, 0.16), (0.55, 0.57, 0.58), (0.78, 0.76, 0.70), (0.30, 0.38, 0.45))
FABRICS = ((0.45, 0.47, 0.50), (0.30, 0.34, 0.42), (0.62, 0.56, 0.48), (0.25, 0.27, 0.28), (0.48, 0.28, 0.22),
           (0.30, 0.40, 0.34), (0.70, 0.68, 0.64), (0.20, 0.28, 0.45), (0.55, 0.45, 0.35))
BEDDING = ((0.92, 0.92, 0.90), (0.80, 0.85, 0.90), (0.85, 0.80, 0.72), (0.65, 0.70, 0.72), (0.88, 0.78, 0.78),
           (0.55, 0.62, 0.55))
BOOKS = ((0.55, 0.10, 0.10), (0.10, 0.20, 0.45), (0.12, 0.35, 0.20), (0.85, 0.80, 0.70), (0.15, 0.15, 0.15),
         (0.75, 0.55, 0.15), (0.45, 0.25, 0.45), (0.86, 0.86, 0.84), (0.20, 0.45, 0.55), (0.60, 0.30, 0.15),
         (0.90, 0.45, 0.10), (0.35, 0.35, 0.38))
POTS = ((0.62, 0.33, 0.20), (0.90, 0.90, 0.88), (0.35, 0.36, 0.37), (0.12, 0.12, 0.12), (0.25, 0.35, 0.50),
        (0.75, 0.70, 0.60))
SCREEN_OFF = (0.03, 0.03, 0.035)


def jitter(rgb, rng, amount: float = 0.06) -> tuple[float, float, float]:
    """``rgb`` with each channel scaled by a random factor in ``1 +- amount`` (one draw per channel)."""
    return tuple(float(np.clip(c * (1.0 + rng.uniform(-amount, amount)), 0.0, 1.0)) for c in rgb)


def wood_material(rng) -> str:
    """Lacquered (glossy, 40 %) or oiled (matte) wood."""
    return "glossy" if rng.random() < 0.4 else "matte"


def legs(b, xs, ys, z0, z1, size, rgb, material, round_legs: bool = False, taper: float = 1.0) -> None:
    """Square (or round, tapered) legs of side ``size`` at every (x, y) of ``xs`` x ``ys``, from ``z0`` to ``z1``."""
    for x in xs:
        for y in ys:
            if round_legs:
                b.add(tube((x, y, z0), (x, y, z1), size / 2 * taper, size / 2, sides=6, caps=True), rgb, "prop", material)
            else:
                b.add(box((size, size, z1 - z0), (x, y, (z0 + z1) / 2)), rgb, "prop", material)


def clutter(b: MeshBuilder, rng, x0: float, x1: float, y0: float, y1: float, z: float, n: int) -> None:
    """Up to ``n`` small objects (books, mugs, bowls, vases, boxes) on a surface at height ``z``."""
    if n <= 0 or x1 - x0 < 0.15 or y1 - y0 < 0.1:
        return
    slots = np.linspace(x0, x1, n + 1)
    for k in range(n):
        xa, xb = slots[k] + 0.03, slots[k + 1] - 0.03
        if xb - xa < 0.08:
            continue
        x = float(rng.uniform(xa + 0.04, xb - 0.04)) if xb - xa > 0.1 else (xa + xb) / 2
        y = float(rng.uniform(y0 + 0.06, y1 - 0.06)) if y1 - y0 > 0.14 else (y0 + y1) / 2
        kind = int(rng.integers(5))
        room_x = xb - xa
        if kind == 0:   # stack of books
            zz = z
            for _ in range(int(rng.integers(1, 4))):
                bw, bd, bh = min(room_x, rng.uniform(0.15, 0.25)), rng.uniform(0.12, min(0.2, y1 - y0)), rng.uniform(0.02, 0.045)
                b.add(box((bw, bd, bh), (x, y, zz + bh / 2), yaw=float(rng.uniform(-0.3, 0.3))),
                      jitter(pick(rng, BOOKS), rng), "prop", "matte")
                zz += bh
        elif kind == 1:   # mug
            r = 0.04
            b.add(lathe([r, r, r * 1.05], [z, z + 0.09, z + 0.095], sections=8, center=(x, y), cap_top=False), pick(rng, POTS), "prop", "glossy")
        elif kind == 2:   # bowl
            r = min(0.12, room_x / 2)
            b.add(lathe([r * 0.45, r * 0.85, r], [z, z + 0.04, z + 0.07], sections=10, center=(x, y), cap_top=False),
                  pick(rng, POTS), "prop", "glossy")
        elif kind == 3:   # vase
            r = 0.06
            hv = float(rng.uniform(0.15, 0.3))
            b.add(lathe([r * 0.8, r, r * 0.5, r * 0.6], [z, z + hv * 0.4, z + hv * 0.85, z + hv], sections=8, center=(x, y), cap_top=False),
                  pick(rng, POTS), "prop", "glossy")
        else:   # storage box
            bw, bd, bh = min(room_x, rng.uniform(0.12, 0.3)), rng.uniform(0.1, min(0.25, y1 - y0)), rng.uniform(0.06, 0.15)
            b.add(box((bw, bd, bh), (x, y, z + bh / 2)), jitter(pick(rng, PAINTED + FABRICS), rng), "prop", "matte")


def cabinet_doors(b, rng, x0, x1, z0, z1, y, n, rgb, mat, drawers: int = 0) -> None:
    """Cabinet fronts on the plane ``y`` (facing -y): ``drawers`` rows on top, ``n`` doors below."""
    handle = (0.72, 0.72, 0.72) if rng.random() < 0.7 else (0.12, 0.12, 0.12)
    width = (x1 - x0) / n
    zd = z1
    if drawers:
        dh = 0.16
        for k in range(drawers):
            za, zb = z1 - (k + 1) * dh, z1 - k * dh
            for j in range(n):
                xa, xb = x0 + j * width + 0.003, x0 + (j + 1) * width - 0.003
                b.add(box((xb - xa, 0.018, zb - za - 0.006), ((xa + xb) / 2, y - 0.009, (za + zb) / 2)), rgb, "prop", mat)
                b.add(box((min(0.12, (xb - xa) * 0.4), 0.025, 0.015), ((xa + xb) / 2, y - 0.03, (za + zb) / 2)), handle, "prop", "metal")
        zd = z1 - drawers * dh
    if zd - z0 < 0.1:
        return
    for j in range(n):
        xa, xb = x0 + j * width + 0.003, x0 + (j + 1) * width - 0.003
        b.add(box((xb - xa, 0.018, zd - z0 - 0.006), ((xa + xb) / 2, y - 0.009, (z0 + zd) / 2)), rgb, "prop", mat)
        hx = xb - 0.05 if j % 2 == 0 else xa + 0.05
        hz = zd - 0.12 if zd - z0 < 1.2 else z0 + (zd - z0) * 0.5
        b.add(box((0.015, 0.025, min(0.14, 0.4 * (zd - z0))), (hx, y - 0.03, hz)), handle, "prop", "metal")


def monitor(b, rng, x, y, z, width, on: bool, yaw: float = 0.0) -> None:
    """Flat screen on a foot, facing -y, standing on the surface at height ``z``."""
    sh = width * 0.5625
    c, s = math.cos(yaw), math.sin(yaw)
    rot = rot_z(yaw)

    def at(lx, ly, lz):
        return (x + c * lx - s * ly, y + s * lx + c * ly, z + lz)

    dark = (0.08, 0.08, 0.09)
    b.add(obox((0.22, 0.18, 0.012), at(0, 0.02, 0.006), rot), dark, "prop", "metal")
    b.add(obox((0.05, 0.025, 0.12 + sh * 0.25), at(0, 0.06, (0.12 + sh * 0.25) / 2), rot), dark, "prop", "metal")
    zc = 0.12 + sh * 0.5
    b.add(obox((width + 0.02, 0.025, sh + 0.02), at(0, 0.035, zc), rot), dark, "prop", "matte")
    screen = (0.22, 0.32, 0.48) if on else SCREEN_OFF
    b.add(obox((width, 0.004, sh), at(0, 0.021, zc), rot), screen, "prop", "emissive" if on else "glossy")
