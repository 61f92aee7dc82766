"""Street furniture and surroundings: lamp posts, trees, buildings, bins, benches.

Point props in the local frame of :mod:`synthgen.assets.props` (origin at the
footprint centre on the ground, front towards local ``-y``; a lamp post's arm
reaches towards ``-y``).
"""

from __future__ import annotations

import math

import numpy as np
import trimesh

from synthgen.core.geometry import LightSpec, color_mesh, concatenate

from .base import (BANNERS, DARK_METAL, GREENS, WARM_LIGHT, WOOD, MeshBuilder, box, lathe, make_mesh, noise_dirs,
                   quad_slab, rect, shade, slab, tube, vertex_colored)
from .params import (Choice, Color, Flag, Integer, Number, Vector, get_bool, get_choice, get_color, get_num,
                     get_vec, pick)
from .registry import register_prop

# palettes (sRGB 0-1)
_WALLS = ((0.78, 0.74, 0.66), (0.68, 0.52, 0.42), (0.82, 0.80, 0.76), (0.55, 0.56, 0.58), (0.72, 0.62, 0.48), (0.60, 0.40, 0.32), (0.88, 0.84, 0.72))
_BINS = ((0.12, 0.32, 0.18), (0.25, 0.26, 0.27), (0.10, 0.10, 0.11), (0.15, 0.30, 0.55))

_BIN_STYLES = ("round", "wheelie")


@register_prop("lamp_post", placement="point", scatter_spacing=6.0, params={
    "height": Number(3.0, 14.0, doc="pole height, metres (default 6)"),
    "arms": Integer(1, 2, doc="one arm towards -y, or two (-y and +y)"),
    "color": Color(doc="pole colour"),
    "power_w": Number(0.0, 5000.0, doc="power of each lamp head (night only), watts (default 700)"),
})
def _build_lamp_post(spec, rng, ctx):
    """Street lamp: tapered pole, one or two arms with a warm downward spot light each."""
    h = get_num(spec, "height", 6.0)
    arms = spec.get("arms", 1)
    rgb = get_color(spec, "color", (0.20, 0.22, 0.23))
    power = get_num(spec, "power_w", 700.0)
    b = MeshBuilder()
    b.add(lathe([0.16, 0.16, 0.11, 0.09, 0.05], [0.0, 0.5, 0.62, 1.0, h], sections=10), rgb, "pole", "metal")
    lights = []
    for k in range(arms):
        sy = -1 if k == 0 else 1
        reach = 1.1
        p0 = np.array([0, 0, h - 0.35])
        p1 = np.array([0, sy * reach, h + 0.05])
        b.add(tube(p0, p1, 0.035, sides=6), rgb, "pole", "metal")
        b.add(tube((0, 0, h - 0.9), (0, sy * 0.5, h - 0.2), 0.015, sides=4), rgb, "pole", "metal")
        head = np.array([0, sy * (reach + 0.25), h + 0.05])
        b.add(box((0.3, 0.65, 0.13), head), (0.28, 0.29, 0.30), "pole", "metal")
        lens = quad_slab((-0.12, head[1] - 0.26, head[2] - 0.07), (0.24, 0, 0), (0, 0.52, 0), 0.012)
        b.add(lens, (1.0, 0.9, 0.72), "pole", "emissive")
        lights.append(LightSpec("spot", head + [0, 0, -0.09], np.array([0.0, 0.0, -1.0]), WARM_LIGHT.copy(),
                                power_w=float(power), size_m=0.18, spot_angle_deg=120.0, night_only=True))
    b.add(lathe([0.06, 0.0], [h, h + 0.1], sections=8, cap_bottom=False), rgb, "pole", "metal")
    return b, lights, [rect(-0.22, -0.22, 0.22, 0.22)]


@register_prop("tree", placement="point", scatter_spacing=4.0, params={
    "height": Number(2.0, 30.0, doc="height, metres (default: random 5-10)"),
    "style": Choice("deciduous", "conifer", doc="crown shape (default: random, 2:1 deciduous)"),
    "color": Color(doc="base foliage colour"),
})
def _build_tree(spec, rng, ctx):
    """Tree with a bark trunk and a vertex-coloured crown (lumpy spheres, or stacked conifer tiers)."""
    h = get_num(spec, "height", float(rng.uniform(5.0, 10.0)))
    style = get_choice(spec, "style", ("deciduous", "deciduous", "conifer"), rng)   # listed twice: 2:1 odds
    base_green = get_color(spec, "color", pick(rng, GREENS))
    base_green = np.asarray(base_green) * rng.uniform(0.85, 1.15, 3)
    bark = np.array([0.30, 0.23, 0.17]) * rng.uniform(0.8, 1.2)
    b = MeshBuilder()
    tr = float(np.clip(0.028 * h, 0.12, 0.4))
    if style == "conifer":
        b.add(lathe([tr * 1.2, tr, tr * 0.3], [0.0, 0.3, 0.75 * h], sections=7, cap_bottom=False), bark, "vegetation", "matte")
        # stacked, jagged tiers
        tiers = 4
        crown_r = 0.22 * h
        z0 = 0.18 * h
        radii, heights = [], []
        for k in range(tiers):
            f = k / tiers
            zb = z0 + (h - z0) * f
            rb = crown_r * (1.0 - 0.75 * f)
            radii += [rb, rb * 0.45]
            heights += [zb, zb + (h - z0) / tiers * 1.15]
        radii[-1] = 0.0
        heights[-1] = h
        crown = lathe(radii, heights, sections=14, jitter=0.12, rng=rng)
        lump_shade = [np.ones(len(crown.vertices))]
    else:
        crown_r = float(rng.uniform(0.28, 0.38) * h)
        zc = h - crown_r * 0.95
        trunk_top = zc
        b.add(lathe([tr * 1.35, tr, tr * 0.6], [0.0, 0.35, trunk_top], sections=7, cap_bottom=False), bark, "vegetation", "matte")
        for _ in range(3):
            a = rng.uniform(0, 2 * np.pi)
            zb = rng.uniform(0.45, 0.7) * zc
            tip = np.array([math.cos(a) * crown_r * 0.6, math.sin(a) * crown_r * 0.6, zc + rng.uniform(-0.2, 0.3) * crown_r])
            b.add(tube((0, 0, zb), tip, tr * 0.45, tr * 0.2, sides=5), bark, "vegetation", "matte")
        lumps = int(rng.integers(4, 7))
        meshes, lump_shade = [], []
        for k in range(lumps):
            if k == 0:
                c, r = np.array([0, 0, zc]), crown_r * 0.78
            else:
                a = rng.uniform(0, 2 * np.pi)
                rad = rng.uniform(0.35, 0.6) * crown_r
                c = np.array([math.cos(a) * rad, math.sin(a) * rad, zc + rng.uniform(-0.35, 0.45) * crown_r])
                r = crown_r * rng.uniform(0.45, 0.65)
            sph = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
            dirs = np.asarray(sph.vertices)
            f, ph, amp = noise_dirs(rng)
            noise = (np.sin(dirs @ f.T + ph) * amp).sum(1) / amp.sum()
            verts = c + dirs * r * (1.0 + 0.16 * noise + 0.06 * rng.uniform(-1, 1, len(dirs)))[:, None]
            verts[:, 2] = np.maximum(verts[:, 2], zc - crown_r * 0.95)
            meshes.append(make_mesh(verts, sph.faces))
            lump_shade.append(np.full(len(verts), rng.uniform(0.82, 1.12)))
        crown = concatenate([color_mesh(m, (0, 0, 0)) for m in meshes])
    v = np.asarray(crown.vertices)
    zf = (v[:, 2] - v[:, 2].min()) / max(1e-6, np.ptp(v[:, 2]))
    rgb = base_green[None, :] * (0.65 + 0.45 * zf[:, None]) * rng.uniform(0.88, 1.12, (len(v), 1))
    rgb = rgb * np.concatenate(lump_shade)[:, None]
    rgb = rgb * rng.uniform(0.93, 1.07, (len(v), 3))
    b.add(vertex_colored(crown, np.clip(rgb, 0, 1)), None, "vegetation", "foliage")
    half = max(0.3, tr * 1.35 + 0.15)
    return b, [], [rect(-half, -half, half, half)]


@register_prop("building", placement="point", scatter_spacing=20.0, params={
    "size": Vector(3, 2.0, 300.0, doc="[width, depth, height], metres (default: random)"),
    "color": Color(doc="wall colour"),
    "shops": Flag(doc="ground-floor shop fronts with a fascia, an awning and lit blade signs on the front "
                      "(-y) face (default: random shop band, 60%, no awning or signs)"),
})
def _build_building(spec, rng, ctx):
    """Flat-roofed block with windows on every face, a parapet, rooftop plant and maybe a shop front.

    With ``shops = true`` the front face gets shop windows, a fascia, a striped awning
    (``tent``/``canvas``) and lit blade signs (``prop``/``emissive``); the other draws stay
    as without it, so only the shop front changes."""
    w, d, h = get_vec(spec, "size", (float(rng.uniform(12, 25)), float(rng.uniform(10, 16)), float(rng.uniform(8, 20))))
    wall_rgb = get_color(spec, "color", pick(rng, _WALLS))
    glass = np.array((0.18, 0.23, 0.28)) * rng.uniform(0.8, 1.2)
    frame_rgb = shade(wall_rgb, 0.7)
    # the wall surface (the windows are modelled, so never "facade", whose texture draws its own):
    # brick for the red-brown palette colours, concrete for the rest
    r, g, bl = wall_rgb
    wall_material = "brick" if r - bl > 0.2 and r < 0.75 else "concrete"
    b = MeshBuilder()
    b.add(box((w, d, h), (0, 0, h / 2)), wall_rgb, "building", wall_material)
    b.add(box((w - 0.6, d - 0.6, 0.06), (0, 0, h + 0.03)), (0.30, 0.30, 0.31), "building", "matte")
    # parapet
    for sx in (-1, 1):
        b.add(box((0.25, d, 0.6), (sx * (w / 2 - 0.125), 0, h + 0.3)), shade(wall_rgb, 0.9), "building", "matte")
    for sy in (-1, 1):
        b.add(box((w - 0.5, 0.25, 0.6), (0, sy * (d / 2 - 0.125), h + 0.3)), shade(wall_rgb, 0.9), "building", "matte")
    # rooftop plant
    for _ in range(int(rng.integers(1, 4))):
        ux, uy = rng.uniform(-0.3, 0.3) * w, rng.uniform(-0.3, 0.3) * d
        b.add(box((rng.uniform(1.5, 3.0), rng.uniform(1.0, 2.0), rng.uniform(0.8, 1.6)), (ux, uy, h + 0.5)), (0.6, 0.6, 0.6), "building", "metal")
    floor_h = 3.2
    floors = max(1, int((h - 0.5) // floor_h))
    shop = bool(rng.random() < 0.6) and floors >= 2
    shops = get_bool(spec, "shops", False)
    if shops:
        shop = floors >= 1
    win_w, win_h = float(rng.uniform(1.1, 1.6)), float(rng.uniform(1.3, 1.8))
    pitch = win_w + float(rng.uniform(0.9, 1.6))
    lit = []
    # faces: (origin corner, along unit, outward normal, length)
    faces = [((-w / 2, -d / 2), (1, 0), (0, -1), w), ((w / 2, -d / 2), (0, 1), (1, 0), d),
             ((w / 2, d / 2), (-1, 0), (0, 1), w), ((-w / 2, d / 2), (0, -1), (-1, 0), d)]
    for (ox, oy), (ax, ay), (nx, ny), length in faces:
        ncol = int((length - 1.0) // pitch)
        if ncol < 1:
            continue
        margin = (length - ncol * pitch) / 2 + (pitch - win_w) / 2
        along, normal = np.array([ax, ay, 0.0]), np.array([nx, ny, 0.0])
        origin = np.array([ox, oy, 0.0]) + normal * 0.02
        for f in range(floors):
            if f == 0 and shop:
                # shop-front band
                p = origin + along * 0.6 + [0, 0, 0.3]
                b.add(quad_slab(p, along * (length - 1.2), [0, 0, 2.6], 0.05), glass * 0.8, "building", "glass")
                b.add(quad_slab(p + [0, 0, 2.7] + normal * 0.05, along * (length - 1.2), [0, 0, 0.5], 0.06), pick(rng, BANNERS), "building", "matte")
                continue
            z0 = f * floor_h + 0.9
            for c in range(ncol):
                p = origin + along * (margin + c * pitch) + [0, 0, z0]
                g = glass * (1.6 if rng.random() < 0.12 else 1.0)
                b.add(quad_slab(p, along * win_w, [0, 0, win_h], 0.05), np.clip(g, 0, 1), "building", "glass")
                b.add(quad_slab(p - [0, 0, 0.1] + normal * 0.03, along * win_w, [0, 0, 0.08], 0.08), frame_rgb, "building", "matte")
        if not shop:
            p = origin + along * (length / 2 - 0.8)
            b.add(quad_slab(p, along * 1.6, [0, 0, 2.3], 0.05), (0.25, 0.2, 0.16), "building", "matte")
    if shops:
        _shop_fronts(b, w, d, rng)
    return b, lit, [rect(-w / 2 - 0.05, -d / 2 - 0.05, w / 2 + 0.05, d / 2 + 0.05)]


def _shop_fronts(b: MeshBuilder, w: float, d: float, rng) -> None:
    """Awnings over the shop windows of the front (-y) face and a lit blade sign per shop (own stream)."""
    srng = np.random.default_rng(rng.integers(1 << 31))
    shops = max(1, int(w // float(srng.uniform(6.0, 10.0))))
    width = (w - 1.2) / shops
    for k in range(shops):
        x0 = -w / 2 + 0.6 + k * width
        colour = pick(srng, BANNERS)
        depth = float(srng.uniform(1.0, 1.6))
        # a sloping awning from the fascia out over the pavement
        b.add(slab([(x0 + 0.15, -d / 2 - 0.05, 2.95), (x0 + width - 0.15, -d / 2 - 0.05, 2.95),
                    (x0 + width - 0.15, -d / 2 - depth, 2.55), (x0 + 0.15, -d / 2 - depth, 2.55)], 0.02),
              colour, "tent", "canvas")
        b.add(quad_slab((x0 + 0.15, -d / 2 - depth - 0.01, 2.3), (width - 0.3, 0, 0), (0, 0, 0.25), 0.01),
              shade(colour, 0.8), "tent", "canvas")
        # a blade sign at first-floor height, at the shop's edge
        b.add(box((0.08, 0.9, 0.6), (x0 + 0.3, -d / 2 - 0.55, 3.6)), pick(srng, BANNERS), "prop", "emissive")
        b.add(tube((x0 + 0.3, -d / 2, 3.95), (x0 + 0.3, -d / 2 - 1.0, 3.95), 0.02, sides=4), DARK_METAL,
              "prop", "metal")


@register_prop("bin", placement="point", params={
    "style": Choice(*_BIN_STYLES, doc="round litter bin or wheelie bin (default: random)"),
    "color": Color(doc="body colour"),
})
def _build_bin(spec, rng, ctx):
    """Litter bin."""
    style = get_choice(spec, "style", _BIN_STYLES, rng)
    rgb = get_color(spec, "color", pick(rng, _BINS))
    b = MeshBuilder()
    if style == "round":
        b.add(lathe([0.26, 0.29, 0.29], [0.0, 0.85, 0.9], sections=12), rgb, "prop", "matte")
        b.add(lathe([0.31, 0.31, 0.12, 0.0], [0.88, 0.96, 1.02, 1.03], sections=12, cap_bottom=True), shade(rgb, 0.7), "prop", "matte")
        half = 0.33
    else:
        b.add(box((0.58, 0.72, 0.98), (0, 0, 0.49 + 0.02)), rgb, "prop", "matte")
        b.add(box((0.62, 0.80, 0.06), (0, -0.02, 1.04)), shade(rgb, 0.8), "prop", "matte")
        for sx in (-1, 1):
            b.add(tube((sx * 0.3, 0.3, 0.1), (sx * 0.22, 0.3, 0.1), 0.1, sides=10, caps=True), (0.05, 0.05, 0.05), "prop", "matte")
        half = 0.45
    return b, [], [rect(-half, -half, half, half)]


@register_prop("bench", placement="point", scatter_spacing=2.5, params={
    "length": Number(0.6, 6.0, doc="length, metres (default 1.8)"),
    "color": Color(doc="slat colour (default wood)"),
})
def _build_bench(spec, rng, ctx):
    """Park bench: wooden slats on steel frames, seat facing -y."""
    length = get_num(spec, "length", 1.8)
    wood = get_color(spec, "color", WOOD)
    b = MeshBuilder()
    for k in range(3):
        b.add(box((length, 0.12, 0.04), (0, -0.18 + k * 0.14, 0.45)), shade(wood, 0.9 + 0.1 * k), "prop", "matte")
    for k in range(2):
        z = 0.62 + k * 0.16
        b.add(box((length, 0.035, 0.11), (0, 0.2 + 0.03 * k, z)), wood, "prop", "matte")
    for sx in (-1, 1):
        x = sx * (length / 2 - 0.15)
        b.add(box((0.05, 0.5, 0.05), (x, 0, 0.41)), DARK_METAL, "prop", "metal")
        b.add(box((0.05, 0.05, 0.41), (x, -0.2, 0.205)), DARK_METAL, "prop", "metal")
        b.add(box((0.05, 0.05, 0.85), (x, 0.2, 0.425)), DARK_METAL, "prop", "metal")
        b.add(box((0.05, 0.35, 0.04), (x, -0.05, 0.66)), DARK_METAL, "prop", "metal")
    return b, [], [rect(-length / 2 - 0.05, -0.3, length / 2 + 0.05, 0.3)]
