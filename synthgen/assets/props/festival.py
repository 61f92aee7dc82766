"""Festival props: the entrance gate with its queue lanes, tents, food stalls, the stage, flags, portable toilets.

All are point props in the local frame of :mod:`synthgen.assets.props`: origin
at the footprint centre on the ground, front (open side of a tent, counter of
a stall, audience side of the stage) towards local ``-y``.  The gate's local
``+y`` points into the venue; its queue lanes extend along ``-y``.
"""

from __future__ import annotations

import math

import numpy as np
import trimesh

from synthgen.core.geometry import LightSpec

from .barriers import barrier_panel, box_truss, segment_row
from .base import (BANNERS, CONCRETE, DARK_METAL, GALVANISED, STRIPES, WARM_LIGHT, WOOD, MeshBuilder, box, lathe,
                   make_mesh, quad_slab, rect, shade, slab, tube, vertex_colored)
from .params import Choice, Color, Flag, Integer, Number, Vector, get_choice, get_color, get_num, get_vec, pick
from .registry import register_prop

# palettes (sRGB 0-1)
_CANVAS_WHITE = (0.92, 0.92, 0.90)
_BODY = ((0.85, 0.20, 0.15), (0.95, 0.80, 0.20), (0.20, 0.45, 0.75), (0.92, 0.92, 0.90), (0.18, 0.50, 0.35), (0.30, 0.30, 0.32), (0.55, 0.35, 0.20))
_TOILETS = ((0.12, 0.32, 0.68), (0.15, 0.50, 0.25), (0.90, 0.50, 0.10), (0.45, 0.47, 0.50))
_SIGNS = ((1.0, 0.85, 0.45), (1.0, 0.62, 0.38), (0.65, 0.9, 1.0), (1.0, 0.95, 0.82))
_FLAG_STRIPES = ((0.95, 0.95, 0.95), (0.1, 0.1, 0.12), (0.98, 0.8, 0.1))

_STALL_STYLES = ("truck", "stall")


@register_prop("gate", placement="point", scatter_spacing=20.0, params={
    "width": Number(1.0, 60.0, required=True, doc="clear width between the truss towers, metres"),
    "lanes": Integer(1, 20, doc="queue lanes (default 4)"),
    "lane_length": Number(0.0, 100.0, doc="length of the lane barriers along -y, metres (default 10; 0: none)"),
    "height": Number(2.5, 15.0, doc="truss height, metres (default 4.8)"),
    "color": Color(doc="banner colour"),
    "barrier_color": Color(doc="lane barrier colour"),
})
def _build_gate(spec, rng, ctx):
    """Truss arch with banners, lane separators and ticket-scanner podiums."""
    width = get_num(spec, "width")
    lanes = spec.get("lanes", 4)
    lane_length = get_num(spec, "lane_length", 10.0)
    height = get_num(spec, "height", 4.8)
    banner_rgb = get_color(spec, "color", pick(rng, BANNERS))
    b = MeshBuilder()
    fps = []
    ts = 0.3
    xt = width / 2 + ts / 2 + 0.05
    for sx in (-1, 1):
        box_truss(b, (sx * xt, 0, 0.0), (sx * xt, 0, height), ts)
        b.add(box((0.6, 0.6, 0.02), (sx * xt, 0, 0.01)), (0.35, 0.35, 0.37), "pole", "metal")
        # ballast block behind the tower
        b.add(box((0.5, 0.5, 0.5), (sx * xt, 0.55, 0.25)), CONCRETE, "pole", "matte")
        fps.append(rect(sx * xt - 0.35, -0.35, sx * xt + 0.35, 0.85))
    ztop = height - ts / 2
    box_truss(b, (-xt - ts / 2, 0, ztop), (xt + ts / 2, 0, ztop), ts)
    # banners on both faces of the top truss: main colour with a lighter print band
    bw, bh = 2 * xt + ts, 1.3
    light = shade(banner_rgb, 1.0) if max(banner_rgb) > 0.9 else tuple(min(1.0, c * 0.4 + 0.6) for c in banner_rgb)
    for sy in (-1, 1):
        y = sy * (ts / 2 + 0.02)
        z0 = ztop + ts / 2 + 0.05 - bh
        b.add(quad_slab((-bw / 2, y, z0), (bw, 0, 0), (0, 0, bh), 0.01), banner_rgb, "prop", "fabric")
        b.add(quad_slab((-bw / 2 + 0.5, y + sy * 0.01, z0 + 0.35), (bw - 1.0, 0, 0), (0, 0, bh - 0.7), 0.004), light, "prop", "fabric")
    # queue-lane separators: barrier rows along -y at every lane boundary
    if lane_length > 0.3:
        barrier_rgb = get_color(spec, "barrier_color", GALVANISED)
        for i in range(lanes + 1):
            x = -width / 2 + i * width / lanes
            pts = np.array([[x, -0.45], [x, -0.45 - lane_length]])
            row, rfps = segment_row(pts, lambda L: barrier_panel(L, barrier_rgb), 2.4, 0.40, 0.05)
            b.extend(row)
            fps += rfps
        # ticket-scanner podiums at the lane heads, on the separator lines
        for i in range(1, lanes):
            x = -width / 2 + i * width / lanes
            b.add(box((0.25, 0.25, 1.1), (x, -0.2, 0.55)), (0.2, 0.2, 0.22), "prop", "matte")
            b.add(box((0.22, 0.05, 0.16), (x, -0.3, 1.05)), (0.1, 0.3, 0.5), "prop", "glossy")
            fps.append(rect(x - 0.2, -0.45, x + 0.2, 0.0))
    return b, [], fps


@register_prop("tent", placement="point", scatter_spacing=7.0, params={
    "size": Vector(3, 1.0, 50.0, doc="[width, depth, height], metres (default [6, 4, 3.5])"),
    "color": Color(doc="canvas colour (default white)"),
    "striped": Flag(doc="alternate canvas and stripe_color panels (default: random)"),
    "stripe_color": Color(doc="stripe colour"),
    "roof": Choice("gable", "pyramid", doc="roof shape (default: pyramid up to 4.5 m, else gable)"),
    "walls": Choice("none", "back", "three", doc="closed sides (default: back for pyramid, three for gable)"),
})
def _build_tent(spec, rng, ctx):
    """Marquee / pop-up tent on poles, open at the front, with a trestle table inside."""
    w, d, h = get_vec(spec, "size", (6.0, 4.0, 3.5))
    main = get_color(spec, "color", _CANVAS_WHITE)
    striped = spec.get("striped", bool(rng.random() < 0.5))
    stripe = get_color(spec, "stripe_color", pick(rng, STRIPES)) if striped else main
    roof = spec.get("roof", "pyramid" if max(w, d) <= 4.5 else "gable")
    eave = float(min(2.4, max(1.8, 0.62 * h)))
    if h < eave + 0.3:
        eave = max(1.2, h - 0.3)
    b = MeshBuilder()
    col = lambda k: stripe if k % 2 else main  # noqa: E731
    t = 0.012
    # corner / side poles
    pole_rgb = (0.78, 0.79, 0.80)
    nx, ny = max(1, int(math.ceil(w / 3.0))), max(1, int(math.ceil(d / 3.0)))
    poles = set()
    for i in range(nx + 1):
        for yy in (-d / 2, d / 2):
            poles.add((round(-w / 2 + i * w / nx, 4), yy))
    for j in range(ny + 1):
        for xx in (-w / 2, w / 2):
            poles.add((xx, round(-d / 2 + j * d / ny, 4)))
    for (px, py) in sorted(poles):
        b.add(tube((px, py, 0), (px, py, eave), 0.03, sides=6, caps=True), pole_rgb, "tent", "metal")
        b.add(box((0.16, 0.16, 0.01), (px, py, 0.005)), pole_rgb, "tent", "metal")
    ov = 0.12  # roof overhang
    if roof == "gable":
        # ridge along y; two sloped planes striped from ridge to eave
        nstrip = max(2, int(round(d / 0.8)))
        ys = np.linspace(-d / 2 - ov, d / 2 + ov, nstrip + 1)
        for sx in (-1, 1):
            for k in range(nstrip):
                a = np.array([sx * (w / 2 + ov), ys[k], eave - 0.06])
                c = np.array([0.0, ys[k], h])
                corners = [a, a + [0, ys[k + 1] - ys[k], 0], c + [0, ys[k + 1] - ys[k], 0], c]
                b.add(slab(corners, t), col(k), "tent", "canvas")
        for sy in (-1, 1):  # gable triangles
            y = sy * d / 2
            b.add(slab([(-w / 2, y, eave), (w / 2, y, eave), (0.0, y, h - 0.02)], t), main, "tent", "canvas")
    else:
        apex = np.array([0.0, 0.0, h])
        cs = [(-w / 2 - ov, -d / 2 - ov), (w / 2 + ov, -d / 2 - ov), (w / 2 + ov, d / 2 + ov), (-w / 2 - ov, d / 2 + ov)]
        for k in range(4):
            (x0, y0), (x1, y1) = cs[k], cs[(k + 1) % 4]
            for s in range(2):  # two panels per side for stripes
                pa = np.array([x0 + (x1 - x0) * s / 2, y0 + (y1 - y0) * s / 2, eave - 0.06])
                pb = np.array([x0 + (x1 - x0) * (s + 1) / 2, y0 + (y1 - y0) * (s + 1) / 2, eave - 0.06])
                b.add(slab([pa, pb, apex], t), col(s), "tent", "canvas")
        # valance all round
        for k in range(4):
            (x0, y0), (x1, y1) = cs[k], cs[(k + 1) % 4]
            b.add(quad_slab((x0, y0, eave - 0.3), (x1 - x0, y1 - y0, 0), (0, 0, 0.25), t), stripe, "tent", "canvas")
    # walls: back and both sides (vertical stripes), open front with valance
    wall_top = eave - 0.02
    def wall(p0, p1):
        p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
        length = np.linalg.norm(p1 - p0)
        n = max(1, int(round(length / 0.8)))
        for k in range(n):
            a = p0 + (p1 - p0) * k / n
            e = (p1 - p0) / n
            b.add(quad_slab((a[0], a[1], 0.0), (e[0], e[1], 0.0), (0, 0, wall_top), t), col(k), "tent", "canvas")
    walls = spec.get("walls", "back" if roof == "pyramid" else "three")
    if walls in ("back", "three"):
        wall((-w / 2, d / 2, 0), (w / 2, d / 2, 0))
    if walls == "three":
        wall((-w / 2, -d / 2, 0), (-w / 2, d / 2, 0))
        wall((w / 2, d / 2, 0), (w / 2, -d / 2, 0))
    if roof == "gable":
        b.add(quad_slab((-w / 2, -d / 2 - 0.02, eave - 0.35), (w, 0, 0), (0, 0, 0.35), t), stripe, "tent", "canvas")
    # a trestle table with a cloth inside (merch / info tent)
    tw = min(w - 0.6, 2.4)
    if tw > 0.8 and d > 1.6:
        cloth = pick(rng, BANNERS)
        b.add(box((tw, 0.75, 0.76), (0, d / 2 - 0.9, 0.38)), cloth, "prop", "fabric")
        b.add(box((0.5, 0.4, 0.3), (-tw / 4, d / 2 - 0.9, 0.91)), (0.65, 0.5, 0.32), "prop", "matte")
    return b, [], [rect(-w / 2 - 0.12, -d / 2 - 0.12, w / 2 + 0.12, d / 2 + 0.12)]


@register_prop("food_stall", placement="point", scatter_spacing=6.0, params={
    "style": Choice(*_STALL_STYLES, doc="food truck or market stall (default: random)"),
    "size": Vector(3, 1.0, 20.0, doc="[width, depth, height], metres (default by style)"),
    "color": Color(doc="body colour"),
    "canopy_color": Color(doc="awning / canopy colour"),
    "sign_color": Color(doc="colour of the glowing sign"),
    "light_power_w": Number(0.0, doc="power of the night light over the counter, watts (default 250)"),
})
def _build_food_stall(spec, rng, ctx):
    """Food truck (serving hatch, awning, roof sign) or market stall (counter, striped canopy), lit at night."""
    style = get_choice(spec, "style", _STALL_STYLES, rng)
    default = (6.0, 2.4, 3.2) if style == "truck" else (3.5, 2.5, 3.0)
    w, d, h = get_vec(spec, "size", default)
    body_rgb = get_color(spec, "color", pick(rng, _BODY))
    canopy_rgb = get_color(spec, "canopy_color", pick(rng, STRIPES))
    sign_rgb = get_color(spec, "sign_color", pick(rng, _SIGNS))
    b = MeshBuilder()
    lights = []
    dark = (0.13, 0.11, 0.10)
    if style == "truck":
        clear = 0.45
        cab = min(1.7, 0.3 * w)
        bx0, bx1 = -w / 2, w / 2 - cab
        b.add(box((bx1 - bx0, d, h - clear), ((bx0 + bx1) / 2, 0, clear + (h - clear) / 2)), body_rgb, "prop", "glossy")
        ch = min(h - 0.2, 2.4)
        b.add(box((cab - 0.05, d - 0.1, ch - clear), (bx1 + cab / 2, 0, clear + (ch - clear) / 2)), body_rgb, "prop", "glossy")
        # windscreen and side windows of the cab
        b.add(quad_slab((w / 2 + 0.005, -d / 2 + 0.2, clear + 0.9), (0, d - 0.4, 0), (0, 0, ch - clear - 1.05), 0.01), (0.12, 0.15, 0.18), "prop", "glossy")
        b.add(quad_slab((bx1 + 0.2, -d / 2 + 0.05 - 0.005, clear + 0.9), (cab - 0.45, 0, 0), (0, 0, ch - clear - 1.1), 0.01), (0.12, 0.15, 0.18), "prop", "glossy")
        b.add(box((0.08, d - 0.2, 0.25), (w / 2 + 0.02, 0, clear + 0.2)), (0.2, 0.2, 0.2), "prop", "metal")
        # chassis + wheels
        b.add(box((w - 0.4, d - 0.3, 0.25), (0, 0, clear - 0.05)), DARK_METAL, "prop", "matte")
        for wx in (-w / 2 + 0.9, w / 2 - 0.8):
            for sy in (-1, 1):
                y = sy * (d / 2 - 0.25)
                b.add(tube((wx, y - 0.13, 0.42), (wx, y + 0.13, 0.42), 0.42, sides=12, caps=True), (0.08, 0.08, 0.08), "prop", "matte")
        # serving hatch (dark interior), counter shelf, awning flap
        hx0, hx1 = bx0 + 0.4, bx1 - 0.3
        hz0, hz1 = 1.2, min(h - 0.35, 2.5)
        b.add(quad_slab((hx0, -d / 2 - 0.006, hz0), (hx1 - hx0, 0, 0), (0, 0, hz1 - hz0), 0.01), dark, "prop", "matte")
        b.add(box((hx1 - hx0, 0.35, 0.05), ((hx0 + hx1) / 2, -d / 2 - 0.17, hz0)), (0.75, 0.75, 0.76), "prop", "metal")
        ang = math.radians(18)
        flap = 1.1
        b.add(quad_slab((hx0 - 0.1, -d / 2, hz1 + 0.05), (hx1 - hx0 + 0.2, 0, 0), (0, -flap * math.cos(ang), flap * math.sin(ang)), 0.02), canopy_rgb, "tent", "canvas")
        sign_w, sign_z = (hx1 - hx0), h
        light_pos = np.array([(hx0 + hx1) / 2, -d / 2 - 0.5, hz1 - 0.05])
        light_size = hx1 - hx0
        fp = rect(-w / 2 - 0.05, -d / 2 - 0.4, w / 2 + 0.1, d / 2 + 0.05)
        # roof sign on a frame, glowing face towards the front
        b.add(box((sign_w, 0.1, 0.55), ((hx0 + hx1) / 2, -d / 2 + 0.35, sign_z + 0.35)), DARK_METAL, "prop", "matte")
        b.add(quad_slab(((hx0 + hx1) / 2 - sign_w / 2 + 0.05, -d / 2 + 0.29, sign_z + 0.12), (sign_w - 0.1, 0, 0), (0, 0, 0.46), 0.01), sign_rgb, "prop", "emissive")
        b.add(box((0.05, 0.05, 0.12), ((hx0 + hx1) / 2, -d / 2 + 0.35, sign_z + 0.04)), DARK_METAL, "prop", "matte")
    else:
        ch = 1.0
        # counter at the front, back cabinet, side panels
        b.add(box((w, 0.6, ch), (0, -d / 2 + 0.3, ch / 2)), body_rgb, "prop", "matte")
        b.add(box((w + 0.04, 0.7, 0.04), (0, -d / 2 + 0.3, ch + 0.02)), WOOD, "prop", "matte")
        b.add(box((w, 0.5, 1.6), (0, d / 2 - 0.25, 0.8)), shade(body_rgb, 0.8), "prop", "matte")
        eave = h - 0.45
        for sx in (-1, 1):
            b.add(quad_slab((sx * w / 2, -d / 2, 0), (0, d, 0), (0, 0, 1.9), 0.03), shade(body_rgb, 0.9), "prop", "matte")
        for sx in (-1, 1):
            for py in (-d / 2 + 0.05, d / 2 - 0.05):
                b.add(tube((sx * (w / 2 - 0.05), py, 0), (sx * (w / 2 - 0.05), py, eave + 0.1), 0.035, sides=6, caps=True), WOOD, "prop", "matte")
        # striped canopy sloping down to the front, overhanging the counter
        n = max(3, int(round(w / 0.5)))
        xs = np.linspace(-w / 2 - 0.15, w / 2 + 0.15, n + 1)
        yb, yf = d / 2 + 0.1, -d / 2 - 0.7
        for k in range(n):
            c = canopy_rgb if k % 2 == 0 else (0.95, 0.94, 0.9)
            b.add(slab([(xs[k], yf, eave - 0.25), (xs[k + 1], yf, eave - 0.25), (xs[k + 1], yb, h), (xs[k], yb, h)], 0.015), c, "tent", "canvas")
            b.add(quad_slab((xs[k], yf, eave - 0.5), (xs[k + 1] - xs[k], 0, 0), (0, 0, 0.25), 0.012), c, "tent", "canvas")
        # sign board above the canopy front
        b.add(box((w * 0.8, 0.08, 0.5), (0, -d / 2 + 0.1, h + 0.2)), DARK_METAL, "prop", "matte")
        b.add(quad_slab((-w * 0.38, -d / 2 + 0.055, h - 0.02), (w * 0.76, 0, 0), (0, 0, 0.42), 0.01), sign_rgb, "prop", "emissive")
        light_pos = np.array([0.0, -d / 2 - 0.2, eave - 0.55])
        light_size = w * 0.8
        # goods on the counter
        for k in range(3):
            gx = -w / 2 + (k + 0.5) * w / 3
            b.add(box((0.35, 0.3, 0.25), (gx, -d / 2 + 0.3, ch + 0.16)), pick(rng, BANNERS), "prop", "matte")
        fp = rect(-w / 2 - 0.2, -d / 2 - 0.05, w / 2 + 0.2, d / 2 + 0.15)
    lights.append(LightSpec("area", light_pos, np.array([0.0, 0.0, -1.0]), WARM_LIGHT.copy(),
                            power_w=float(get_num(spec, "light_power_w", 250.0)), size_m=float(light_size), night_only=True))
    return b, lights, [fp]


@register_prop("stage", placement="point", scatter_spacing=25.0, params={
    "size": Vector(3, 2.0, 60.0, doc="[width, depth, height] of the truss roof, metres (default [16, 10, 9])"),
    "deck_height": Number(0.2, 4.0, doc="deck height, metres (default min(1.6, 0.18 height))"),
    "color": Color(doc="backdrop colour"),
    "banner_color": Color(doc="front banner colour"),
})
def _build_stage(spec, rng, ctx):
    """Truss-roofed stage with backdrop, line arrays, subwoofers and coloured spot lights (night only)."""
    w, d, h = get_vec(spec, "size", (16.0, 10.0, 9.0))
    deck = get_num(spec, "deck_height", min(1.6, 0.18 * h))
    back_rgb = get_color(spec, "color", (0.06, 0.06, 0.07))
    b = MeshBuilder()
    black = (0.07, 0.07, 0.08)
    # deck with skirt, and a darker floor plate
    b.add(box((w, d, deck), (0, 0, deck / 2)), (0.10, 0.10, 0.11), "stage", "fabric")
    b.add(box((w - 0.1, d - 0.1, 0.04), (0, 0, deck + 0.02)), (0.22, 0.20, 0.18), "stage", "wood")
    # stairs at the back right
    for k in range(int(deck / 0.2)):
        zt = (k + 1) * 0.2
        b.add(box((1.2, 0.3, zt), (w / 2 - 1.0, d / 2 + 0.15 + (int(deck / 0.2) - 1 - k) * 0.3, zt / 2)), (0.25, 0.25, 0.26), "stage", "metal")
    stairs_depth = int(deck / 0.2) * 0.3
    # four truss towers and the roof grid
    ts = 0.4
    tx, ty = w / 2 - 0.3, d / 2 - 0.3
    for sx in (-1, 1):
        for sy in (-1, 1):
            box_truss(b, (sx * tx, sy * ty, 0.0), (sx * tx, sy * ty, h), ts, semantic="stage")
    zr = h - ts / 2
    for sy in (-1, 1):
        box_truss(b, (-tx - ts / 2, sy * ty, zr), (tx + ts / 2, sy * ty, zr), ts, semantic="stage")
    for sx in (-1, 1):
        box_truss(b, (sx * tx, -ty + ts / 2, zr), (sx * tx, ty - ts / 2, zr), ts, semantic="stage")
    # pitched roof membrane
    ridge = h + 0.9
    for sy in (-1, 1):
        b.add(slab([(-w / 2 - 0.3, sy * (d / 2 + 0.3), h), (w / 2 + 0.3, sy * (d / 2 + 0.3), h), (w / 2 + 0.3, 0, ridge), (-w / 2 - 0.3, 0, ridge)], 0.03), (0.12, 0.12, 0.13), "stage", "fabric")
    for sx in (-1, 1):
        b.add(slab([(sx * (w / 2 + 0.3), -d / 2 - 0.3, h), (sx * (w / 2 + 0.3), d / 2 + 0.3, h), (sx * (w / 2 + 0.3), 0, ridge)], 0.03), (0.12, 0.12, 0.13), "stage", "fabric")
    # back wall (backdrop) and side scrims
    b.add(quad_slab((-tx, ty + 0.25, deck), (2 * tx, 0, 0), (0, 0, zr - deck - 0.2), 0.03), back_rgb, "stage", "fabric")
    for sx in (-1, 1):
        b.add(quad_slab((sx * (tx + 0.25), -ty + 1.0, deck), (0, 2 * ty - 1.0, 0), (0, 0, zr - deck - 0.2), 0.03), black, "stage", "fabric")
    # front banner on the header truss
    ban = get_color(spec, "banner_color", pick(rng, BANNERS))
    b.add(quad_slab((-tx + 1.0, -ty - 0.25, zr - 0.6), (2 * tx - 2.0, 0, 0), (0, 0, 1.0), 0.02), ban, "stage", "fabric")
    # line arrays hanging from the header, ground subs in front of the deck
    grill = (0.16, 0.16, 0.17)
    for sx in (-1, 1):
        x = sx * (w / 2 + 0.9)
        z = zr - 0.6
        for k in range(8):
            tilt = math.radians(2.5 * k)
            y = -ty - 0.2 - 0.25 * math.sin(tilt) * k
            b.add(box((1.0, 0.55, 0.3), (x, y, z - 0.15)), black, "stage", "matte")
            b.add(quad_slab((x - 0.48, y - 0.281, z - 0.28), (0.96, 0, 0), (0, 0, 0.26), 0.005), grill, "stage", "matte")
            z -= 0.32
        b.add(tube((x, -ty - 0.2, zr - 0.6), (x, -ty, zr), 0.012, sides=3), (0.5, 0.5, 0.5), "stage", "metal")
        for col in range(2):
            for row in range(2):
                cx = sx * (w / 2 - 0.7 - col * 1.2)
                b.add(box((1.15, 0.9, 0.7), (cx, -d / 2 - 0.5, 0.35 + row * 0.72)), black, "stage", "matte")
                b.add(quad_slab((cx - 0.5, -d / 2 - 0.955, 0.08 + row * 0.72), (1.0, 0, 0), (0, 0, 0.55), 0.005), grill, "stage", "matte")
    # light fixtures on the front header and their spot lights
    lights = []
    cols = [(1.0, 0.1, 0.6), (0.1, 0.6, 1.0), (1.0, 0.55, 0.1), (0.3, 0.2, 1.0), (0.1, 1.0, 0.4), (1.0, 0.95, 0.85)]
    nl = 6
    for k in range(nl):
        x = -tx + (k + 0.5) * (2 * tx) / nl
        pos = np.array([x, -ty - 0.05, zr - ts / 2 - 0.35])
        target = np.array([x * 0.5, 0.3 * d, deck + 1.0])
        dirn = (target - pos) / np.linalg.norm(target - pos)
        b.add(tube(pos - dirn * 0.25, pos + dirn * 0.15, 0.14, 0.16, sides=8, caps=True), black, "stage", "metal")
        b.add(tube((x, -ty - 0.05, zr - ts / 2), pos - dirn * 0.1, 0.02, sides=4), black, "stage", "metal")
        lights.append(LightSpec("spot", pos + dirn * 0.16, dirn, np.array(cols[k % len(cols)], dtype=float),
                                power_w=1500.0, size_m=0.12, spot_angle_deg=28.0, night_only=True))
    fp = rect(-w / 2 - 0.05, -d / 2 - 1.0, w / 2 + 0.05, d / 2 + max(0.5, stairs_depth + 0.05))
    return b, lights, [fp]


@register_prop("flag", placement="point", params={
    "height": Number(1.5, 20.0, doc="pole height, metres (default 6)"),
    "color": Color(doc="flag colour"),
    "stripe_color": Color(doc="colour of the middle band"),
})
def _build_flag(spec, rng, ctx):
    """Flag pole with a waving two-colour flag."""
    h = get_num(spec, "height", 6.0)
    c1 = get_color(spec, "color", pick(rng, BANNERS))
    c2 = get_color(spec, "stripe_color", pick(rng, _FLAG_STRIPES))
    b = MeshBuilder()
    b.add(lathe([0.06, 0.05, 0.03], [0.0, 0.3, h], sections=8, cap_bottom=False), (0.82, 0.83, 0.84), "pole", "metal")
    b.add(box((0.4, 0.4, 0.03), (0, 0, 0.015)), (0.5, 0.5, 0.5), "pole", "metal")
    b.add(trimesh.creation.icosphere(subdivisions=1, radius=0.06).apply_translation((0, 0, h + 0.04)), (0.85, 0.7, 0.2), "pole", "metal")
    fw = float(min(3.0, 0.25 * h))
    fh = fw * 0.62
    nu, nv = 10, 4
    phase = rng.uniform(0, 2 * np.pi)
    us = np.linspace(0, 1, nu + 1)
    vs = np.linspace(0, 1, nv + 1)
    U, V = np.meshgrid(us, vs, indexing="ij")
    x = 0.04 + U * fw
    y = 0.12 * fw * U * np.sin(2.5 * np.pi * U + phase)
    z = h - 0.08 - (1 - V) * fh - 0.05 * fw * U
    grid = np.stack([x, y, z], -1).reshape(-1, 3)
    idx = np.arange((nu + 1) * (nv + 1)).reshape(nu + 1, nv + 1)
    faces = []
    for i in range(nu):
        for j in range(nv):
            a, bb, c, d = idx[i, j], idx[i + 1, j], idx[i + 1, j + 1], idx[i, j + 1]
            faces += [[a, bb, c], [a, c, d]]
    faces = np.asarray(faces)
    off = np.array([0.0, 0.004, 0.0])
    verts = np.vstack([grid + off, grid - off])
    allf = np.vstack([faces, faces[:, ::-1] + len(grid)])
    cloth = make_mesh(verts, allf)
    band = np.tile(V.reshape(-1), 2)
    rgb = np.where(((band > 0.33) & (band < 0.67))[:, None], np.asarray(c2)[None, :], np.asarray(c1)[None, :])
    b.add(vertex_colored(cloth, rgb), None, "prop", "fabric")
    return b, [], [rect(-0.25, -0.25, 0.25, 0.25)]


@register_prop("portable_toilet", placement="point", scatter_spacing=1.6, params={
    "color": Color(doc="cabin colour"),
})
def _build_portable_toilet(spec, rng, ctx):
    """Portable toilet cabin, door at the front."""
    rgb = get_color(spec, "color", pick(rng, _TOILETS))
    w, d, h = 1.12, 1.22, 2.25
    b = MeshBuilder()
    b.add(box((w + 0.04, d + 0.04, 0.12), (0, 0, 0.06)), shade(rgb, 0.6), "prop", "matte")
    b.add(box((w, d, h - 0.22), (0, 0, 0.12 + (h - 0.22) / 2)), rgb, "prop", "matte")
    b.add(lathe([0.66, 0.62, 0.3, 0.0], [h - 0.12, h - 0.06, h + 0.06, h + 0.08], sections=8), (0.90, 0.90, 0.88), "prop", "matte")
    # door panel, vent louvres and latch on the front (-y)
    b.add(quad_slab((-0.42, -d / 2 - 0.012, 0.18), (0.84, 0, 0), (0, 0, 1.85), 0.02), shade(rgb, 0.82), "prop", "matte")
    b.add(quad_slab((-0.35, -d / 2 - 0.025, 1.78), (0.7, 0, 0), (0, 0, 0.15), 0.01), shade(rgb, 0.5), "prop", "matte")
    b.add(box((0.08, 0.04, 0.05), (0.3, -d / 2 - 0.03, 1.05)), (0.8, 0.15, 0.1), "prop", "matte")
    for sx in (-1, 1):
        for sy in (-1, 1):
            b.add(box((0.06, 0.06, h - 0.3), (sx * w / 2, sy * d / 2, 0.12 + (h - 0.3) / 2)), shade(rgb, 0.75), "prop", "matte")
    b.add(tube((0.3, 0.35, h - 0.1), (0.3, 0.35, h + 0.35), 0.05, sides=6, caps=True), (0.15, 0.15, 0.15), "prop", "matte")
    return b, [], [rect(-w / 2 - 0.08, -d / 2 - 0.08, w / 2 + 0.08, d / 2 + 0.08)]
