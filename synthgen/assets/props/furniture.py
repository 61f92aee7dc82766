"""Furniture to sit, eat, sleep and work at: tables, chairs, sofas, beds, desks.

Indoor point props in the local frame of :mod:`synthgen.assets.props`: origin
at the footprint centre on the floor, front (where a person sits or stands)
towards local ``-y``, back (the wall side) at ``+y``.
"""

from __future__ import annotations

import math

from .base import MeshBuilder, box, lathe, obox, rect, rot_x, rot_z, shade, tube
from .indoor_parts import BEDDING, FABRICS, PAINTED, WOODS, cabinet_doors, clutter, jitter, legs, monitor, wood_material
from .params import Choice, Color, Flag, Integer, Vector, get_bool, get_color, get_style, get_vec, pick
from .registry import register_prop

_TABLE_STYLES = ("rect", "round")
_CHAIR_STYLES = ("wood", "metal", "upholstered", "office")
_SOFA_LEGS = ((0.12, 0.12, 0.12), (0.35, 0.24, 0.15), (0.6, 0.6, 0.62))


@register_prop("table", placement="point", indoor=True, params={
    "style": Choice(*_TABLE_STYLES, doc="rectangular or round (default: random, 3:1)"),
    "size": Vector(3, 0.3, 4.0, doc="[width, depth, height], metres; round: width is the diameter (default: random)"),
    "color": Color(doc="top colour"),
    "items": Flag(doc="clutter on the top (default: random, 70 %)"),
})
def _build_table(spec, rng, ctx):
    """Dining / coffee table: ``size`` [w, d, h] (round: w is the diameter), ``style`` rect/round, ``items``."""
    style = get_style(spec, _TABLE_STYLES, rng, (3, 1))
    default = (float(rng.uniform(1.2, 1.8)), float(rng.uniform(0.75, 0.95)), float(rng.uniform(0.72, 0.76)))
    w, d, h = get_vec(spec, "size", default)
    if style == "round":
        d = w
    wood = get_color(spec, "color", pick(rng, WOODS + PAINTED[:2]))
    mat = wood_material(rng)
    metal_legs = bool(rng.random() < 0.35)
    leg_rgb = (0.2, 0.2, 0.21) if metal_legs else shade(wood, 0.92)
    leg_mat = "metal" if metal_legs else mat
    top = 0.035 if h > 0.55 else 0.04
    b = MeshBuilder()
    if style == "round":
        r = w / 2
        b.add(lathe([r, r], [h - top, h], sections=20), wood, "prop", mat)
        b.add(tube((0, 0, 0.03), (0, 0, h - top), 0.04, sides=8), leg_rgb, "prop", leg_mat)
        b.add(lathe([min(0.28, 0.6 * r), min(0.25, 0.55 * r), 0.0], [0.0, 0.03, 0.035], sections=12), leg_rgb, "prop", leg_mat)
    else:
        b.add(box((w, d, top), (0, 0, h - top / 2)), wood, "prop", mat)
        ls = 0.05 if h > 0.55 else 0.045
        ix, iy = w / 2 - 0.06 - ls / 2, d / 2 - 0.06 - ls / 2
        legs(b, (-ix, ix), (-iy, iy), 0.0, h - top, ls, leg_rgb, leg_mat)
        if h > 0.55:   # apron
            for sy in (-1, 1):
                b.add(box((2 * ix, 0.02, 0.08), (0, sy * iy, h - top - 0.04)), leg_rgb, "prop", leg_mat)
            for sx in (-1, 1):
                b.add(box((0.02, 2 * iy, 0.08), (sx * ix, 0, h - top - 0.04)), leg_rgb, "prop", leg_mat)
        else:          # coffee table: lower shelf
            b.add(box((2 * ix, 2 * iy, 0.02), (0, 0, 0.12)), shade(wood, 0.9), "prop", mat)
    if get_bool(spec, "items", rng.random() < 0.7):
        hw = (w / 2 - 0.12) / (1.0 if style == "rect" else math.sqrt(2))
        hd = (d / 2 - 0.1) / (1.0 if style == "rect" else math.sqrt(2))
        clutter(b, rng, -hw, hw, -hd, hd, h, int(rng.integers(1, 4)))
    return b, [], [rect(-w / 2 - 0.02, -d / 2 - 0.02, w / 2 + 0.02, d / 2 + 0.02)]


@register_prop("chair", placement="point", indoor=True, scatter_spacing=0.7, params={
    "style": Choice(*_CHAIR_STYLES, doc="frame style (default: random)"),
    "color": Color(doc="frame colour"),
    "seat_color": Color(doc="seat (and back) colour"),
})
def _build_chair(spec, rng, ctx):
    """Dining / desk chair, seat facing -y: ``style`` wood/metal/upholstered/office, ``color``, ``seat_color``."""
    style = get_style(spec, _CHAIR_STYLES, rng)
    frame = get_color(spec, "color", pick(rng, WOODS + PAINTED[:2]) if style != "office" else (0.12, 0.12, 0.13))
    seat_rgb = get_color(spec, "seat_color", pick(rng, FABRICS) if style in ("upholstered", "office") else frame)
    sw, sd, sh = 0.44, 0.44, 0.46
    b = MeshBuilder()
    mat = wood_material(rng)
    if style == "office":
        # five-star base on casters, gas column, padded seat and back
        for k in range(5):
            a = 2 * math.pi * k / 5 + 0.3
            tip = (0.3 * math.cos(a), 0.3 * math.sin(a), 0.07)
            b.add(tube((0, 0, 0.1), tip, 0.018, sides=4), (0.1, 0.1, 0.1), "prop", "metal")
            b.add(lathe([0.025, 0.025], [0.0, 0.05], sections=6, center=(tip[0], tip[1])), (0.05, 0.05, 0.05), "prop", "matte")
        b.add(tube((0, 0, 0.1), (0, 0, sh - 0.06), 0.025, sides=8, caps=True), (0.5, 0.5, 0.52), "prop", "metal")
        b.add(box((0.48, 0.48, 0.08), (0, 0, sh - 0.02)), seat_rgb, "prop", "fabric")
        b.add(obox((0.44, 0.07, 0.52), (0, 0.25, sh + 0.38), rot_x(-0.12)), seat_rgb, "prop", "fabric")
        b.add(box((0.05, 0.05, 0.2), (0, 0.25, sh + 0.08)), (0.1, 0.1, 0.1), "prop", "metal")
        for sx in (-1, 1):
            b.add(box((0.05, 0.26, 0.03), (sx * 0.25, 0.0, sh + 0.2)), (0.1, 0.1, 0.1), "prop", "matte")
            b.add(box((0.03, 0.03, 0.2), (sx * 0.25, 0.06, sh + 0.1)), (0.1, 0.1, 0.1), "prop", "metal")
        return b, [], [rect(-0.33, -0.33, 0.33, 0.33)]
    leg_rgb, leg_mat = (frame, mat) if style != "metal" else ((0.65, 0.66, 0.68), "metal")
    seat_mat = "fabric" if style == "upholstered" else ("matte" if style == "metal" else mat)
    ls = 0.035 if style != "metal" else 0.022
    ix, iy = sw / 2 - ls / 2 - 0.01, sd / 2 - ls / 2 - 0.01
    legs(b, (-ix, ix), (-iy,), 0.0, sh - 0.03, ls, leg_rgb, leg_mat, round_legs=style == "metal")
    back_h = float(rng.uniform(0.82, 0.95))
    for sx in (-ix, ix):   # rear legs run up into the back
        if style == "metal":
            b.add(tube((sx, iy, 0.001), (sx, iy + 0.04, back_h), ls / 2, sides=6, caps=True), leg_rgb, "prop", leg_mat)
        else:
            b.add(obox((ls, ls, back_h), (sx, iy + 0.02, back_h / 2 + 0.002), rot_x(-0.045)), leg_rgb, "prop", leg_mat)
    b.add(box((sw, sd, 0.05 if style == "upholstered" else 0.03), (0, 0, sh - 0.015 + (0.01 if style == "upholstered" else 0.0))),
          seat_rgb, "prop", seat_mat)
    if style == "upholstered":
        b.add(obox((sw - 0.04, 0.05, back_h - sh - 0.1), (0, iy + 0.03, (sh + back_h) / 2 + 0.03), rot_x(-0.045)),
              seat_rgb, "prop", "fabric")
    else:
        nslat = int(rng.integers(1, 4))
        for k in range(nslat):
            z = back_h - 0.06 - k * 0.12
            b.add(box((2 * ix, 0.02, 0.07 if nslat > 1 else 0.14), (0, iy + 0.04 * (z / back_h), z)), frame, "prop",
                  mat if style != "metal" else "matte")
    if style != "metal":   # stretchers
        b.add(box((2 * ix, 0.02, 0.02), (0, -iy, 0.16)), leg_rgb, "prop", leg_mat)
        b.add(box((2 * ix, 0.02, 0.02), (0, iy + 0.005, 0.16)), leg_rgb, "prop", leg_mat)
    return b, [], [rect(-sw / 2 - 0.02, -sd / 2 - 0.02, sw / 2 + 0.02, sd / 2 + 0.06)]


@register_prop("sofa", placement="point", indoor=True, scatter_spacing=2.5, params={
    "size": Vector(3, 0.6, 5.0, doc="[width, depth, height], metres (default: random)"),
    "color": Color(doc="upholstery colour"),
    "seats": Integer(1, 4, doc="seat cushions (default 2 below 1.9 m width, else 3)"),
})
def _build_sofa(spec, rng, ctx):
    """Upholstered sofa facing -y: ``size`` [w, d, h], ``color``, ``seats`` (1-4 cushions)."""
    default = (float(rng.uniform(1.8, 2.4)), float(rng.uniform(0.85, 0.95)), float(rng.uniform(0.78, 0.9)))
    w, d, h = get_vec(spec, "size", default)
    rgb = get_color(spec, "color", pick(rng, FABRICS))
    seats = spec.get("seats", 2 if w < 1.9 else 3)
    b = MeshBuilder()
    leg_rgb = pick(rng, _SOFA_LEGS)
    lz = 0.08
    legs(b, (-w / 2 + 0.08, w / 2 - 0.08), (-d / 2 + 0.08, d / 2 - 0.08), 0.0, lz, 0.04, leg_rgb, "metal", round_legs=True, taper=0.7)
    arm_w, back_d = 0.16, 0.2
    seat_z = 0.42
    b.add(box((w - 2 * arm_w, d - back_d, seat_z - lz), (0, -back_d / 2, (lz + seat_z) / 2)), shade(rgb, 0.9), "prop", "fabric")
    b.add(box((w, back_d, h - lz), (0, d / 2 - back_d / 2, (lz + h) / 2)), shade(rgb, 0.95), "prop", "fabric")
    arm_h = min(0.64, h - 0.1)
    for sx in (-1, 1):
        b.add(box((arm_w, d, arm_h - lz), (sx * (w / 2 - arm_w / 2), 0, (lz + arm_h) / 2)), rgb, "prop", "fabric")
    inner = w - 2 * arm_w
    cw = inner / seats
    for k in range(seats):
        x = -inner / 2 + (k + 0.5) * cw
        b.add(box((cw - 0.01, d - back_d - 0.02, 0.12), (x, -back_d / 2 - 0.01, seat_z + 0.06)), jitter(rgb, rng, 0.03), "prop", "fabric")
        bc_h = min(0.42, h - seat_z - 0.15)
        b.add(obox((cw - 0.02, 0.16, bc_h), (x, d / 2 - back_d - 0.07, seat_z + 0.12 + bc_h / 2), rot_x(-0.18)),
              jitter(rgb, rng, 0.03), "prop", "fabric")
    accent = pick(rng, FABRICS + BEDDING)
    for sx in (-1, 1):
        if rng.random() < 0.6:
            ph = float(min(0.38, h - seat_z - 0.16))
            b.add(obox((0.4, 0.12, ph), (sx * (inner / 2 - 0.25), d / 2 - back_d - 0.2, seat_z + 0.12 + 0.5 * ph),
                        rot_z(sx * 0.25) @ rot_x(-0.3)), accent, "prop", "fabric")
    return b, [], [rect(-w / 2 - 0.02, -d / 2 - 0.02, w / 2 + 0.02, d / 2 + 0.02)]


@register_prop("bed", placement="point", indoor=True, scatter_spacing=2.5, params={
    "size": Vector(3, 0.5, 3.0, doc="[width, length, mattress top height], metres (default: random)"),
    "color": Color(doc="frame colour"),
    "bedding_color": Color(doc="duvet colour"),
})
def _build_bed(spec, rng, ctx):
    """Bed with the headboard at +y: ``size`` [w, l, h] (h = mattress top), ``color`` (frame), ``bedding_color``."""
    default = (float(pick(rng, (0.9, 1.4, 1.6, 1.8))), float(rng.uniform(1.95, 2.1)), float(rng.uniform(0.5, 0.6)))
    w, length, h = get_vec(spec, "size", default)
    frame = get_color(spec, "color", pick(rng, WOODS + PAINTED[:2]))
    bedding = get_color(spec, "bedding_color", pick(rng, BEDDING))
    mat = wood_material(rng)
    b = MeshBuilder()
    fz = max(0.15, h - 0.22)     # frame top / mattress bottom
    legs(b, (-w / 2 + 0.03, w / 2 - 0.03), (-length / 2 + 0.03, length / 2 - 0.03), 0.0, 0.12, 0.06, frame, mat)
    b.add(box((w + 0.04, length + 0.04, fz - 0.12), (0, 0, (0.12 + fz) / 2)), frame, "prop", mat)
    hb_h = float(rng.uniform(0.9, 1.2))
    b.add(box((w + 0.1, 0.06, hb_h), (0, length / 2 + 0.05, hb_h / 2)), shade(frame, 0.95), "prop", mat)
    b.add(box((w, length, h - fz), (0, 0, (fz + h) / 2)), (0.93, 0.93, 0.91), "prop", "fabric")
    # duvet over the lower 70 %, hanging over the sides
    dl = 0.72 * length
    dy = -length / 2 + dl / 2 - 0.02
    b.add(box((w + 0.06, dl, 0.05), (0, dy, h + 0.02)), bedding, "prop", "fabric")
    for sx in (-1, 1):
        b.add(box((0.02, dl, 0.28), (sx * (w / 2 + 0.04), dy, h - 0.11)), shade(bedding, 0.92), "prop", "fabric")
    b.add(box((w + 0.06, 0.02, 0.28), (0, -length / 2 - 0.04, h - 0.11)), shade(bedding, 0.92), "prop", "fabric")
    b.add(obox((w + 0.06, 0.12, 0.06), (0, dy + dl / 2 - 0.02, h + 0.03), rot_x(0.3)), shade(bedding, 0.97), "prop", "fabric")
    n_pillows = 1 if w < 1.2 else 2
    pw = min(0.7, (w - 0.1) / n_pillows - 0.04)
    for k in range(n_pillows):
        x = -w / 2 + (k + 0.5) * w / n_pillows
        b.add(obox((pw, 0.4, 0.13), (x, length / 2 - 0.25, h + 0.08), rot_x(0.25)), (0.95, 0.95, 0.94), "prop", "fabric")
    return b, [], [rect(-w / 2 - 0.07, -length / 2 - 0.07, w / 2 + 0.07, length / 2 + 0.09)]


@register_prop("desk", placement="point", indoor=True, scatter_spacing=1.8, params={
    "size": Vector(3, 0.5, 4.0, doc="[width, depth, height], metres (default: random)"),
    "color": Color(doc="top colour"),
    "monitors": Integer(0, 2, doc="screens on the desk (default: random, mostly 1)"),
    "screen_on": Flag(doc="screens glow (default: random, 30 %)"),
})
def _build_desk(spec, rng, ctx):
    """Office desk (user side at -y) with a monitor, keyboard and a drawer pedestal: ``size``, ``color``, ``monitors`` (0-2), ``screen_on``."""
    default = (float(rng.uniform(1.2, 1.6)), float(rng.uniform(0.6, 0.75)), float(rng.uniform(0.72, 0.76)))
    w, d, h = get_vec(spec, "size", default)
    rgb = get_color(spec, "color", pick(rng, WOODS + PAINTED[:3]))
    monitors = spec.get("monitors", 2 if rng.random() < 0.2 else 1)
    on = get_bool(spec, "screen_on", rng.random() < 0.3)
    mat = wood_material(rng)
    b = MeshBuilder()
    top = 0.03
    b.add(box((w, d, top), (0, 0, h - top / 2)), rgb, "prop", mat)
    frame = (0.2, 0.2, 0.21) if rng.random() < 0.5 else None
    if frame is not None:   # metal frame: legs and a modesty panel
        legs(b, (-w / 2 + 0.05, w / 2 - 0.05), (-d / 2 + 0.05, d / 2 - 0.05), 0.0, h - top, 0.045, frame, "metal")
        b.add(box((w - 0.1, 0.015, 0.3), (0, d / 2 - 0.08, h - top - 0.15)), frame, "prop", "metal")
    else:                   # wood panel ends
        for sx in (-1, 1):
            b.add(box((0.025, d - 0.04, h - top), (sx * (w / 2 - 0.03), 0, (h - top) / 2)), shade(rgb, 0.92), "prop", mat)
        b.add(box((w - 0.1, 0.015, 0.35), (0, d / 2 - 0.06, h - top - 0.2)), shade(rgb, 0.92), "prop", mat)
    if w >= 1.1 and rng.random() < 0.7:   # drawer pedestal
        px = (w / 2 - 0.29) * (1 if rng.random() < 0.5 else -1)
        b.add(box((0.4, d - 0.12, h - top - 0.05), (px, 0.02, (h - top - 0.05) / 2 + 0.02)), shade(rgb, 0.95), "prop", mat)
        cabinet_doors(b, rng, px - 0.2, px + 0.2, 0.04, h - top - 0.04, -d / 2 + 0.08, 1, rgb, mat, drawers=3)
    mw = float(rng.uniform(0.5, 0.62))
    my = d / 2 - 0.2
    xs = [0.0] if monitors == 1 else ([-mw / 2 - 0.02, mw / 2 + 0.02] if monitors == 2 else [])
    for k, x in enumerate(xs):
        monitor(b, rng, x, my, h, mw, on, yaw=0.0 if monitors == 1 else (0.2 if k == 0 else -0.2))
    if monitors:
        b.add(box((0.44, 0.14, 0.02), (0.0, -d / 2 + 0.2, h + 0.01)), (0.12, 0.12, 0.13), "prop", "matte")
        b.add(box((0.06, 0.1, 0.03), (0.32, -d / 2 + 0.2, h + 0.015)), (0.12, 0.12, 0.13), "prop", "matte")
    ext = 0.0 if not monitors else (mw / 2 + 0.01 if monitors == 1 else mw + 0.08)
    x0 = max(ext, 0.38) + 0.03
    if rng.random() < 0.7 and w / 2 - 0.05 - x0 > 0.15:
        side = 1 if rng.random() < 0.5 else -1
        xa, xb = sorted((side * x0, side * (w / 2 - 0.05)))
        clutter(b, rng, xa, xb, -d / 2 + 0.05, d / 2 - 0.05, h, 1)
    return b, [], [rect(-w / 2 - 0.02, -d / 2 - 0.02, w / 2 + 0.02, d / 2 + 0.02)]
