"""Room decor: floor lamps, rugs and potted plants.

Indoor point props in the local frame of :mod:`synthgen.assets.props` (origin
at the footprint centre on the floor).  The lamp's light is on day and night;
a rug has no footprint (people walk on it).
"""

from __future__ import annotations

import math

import numpy as np
import trimesh

from synthgen.core.geometry import LightSpec, color_mesh, concatenate

from .base import GREENS, MeshBuilder, box, lathe, make_mesh, noise_dirs, rect, shade, slab, tube, vertex_colored
from .indoor_parts import POTS
from .params import Choice, Color, Number, Vector, get_color, get_num, get_style, get_vec, pick
from .registry import register_prop

# palettes (sRGB 0-1)
_RUGS = ((0.55, 0.20, 0.18), (0.25, 0.30, 0.45), (0.70, 0.65, 0.55), (0.35, 0.35, 0.36), (0.60, 0.50, 0.30),
         (0.30, 0.42, 0.40), (0.80, 0.78, 0.74))
_LAMP_SHADES = ((0.92, 0.88, 0.78), (0.95, 0.95, 0.93), (0.80, 0.72, 0.60), (0.3, 0.3, 0.32))
_LAMP_METALS = ((0.12, 0.12, 0.12), (0.75, 0.75, 0.76), (0.72, 0.58, 0.32))
_LAMP_LIGHT = np.array([1.0, 0.80, 0.58])

_PLANT_STYLES = ("bush", "tall", "leaves")


@register_prop("floor_lamp", placement="point", indoor=True, scatter_spacing=1.0, params={
    "height": Number(0.8, 2.5, doc="metres (default: random 1.4-1.7)"),
    "power_w": Number(0.0, 500.0, doc="power of the bulb (on day and night), watts (default: random 30-70)"),
    "color": Color(doc="shade colour"),
})
def _build_floor_lamp(spec, rng, ctx):
    """Standing lamp with a fabric shade and a warm point light (on day and night): ``height``, ``power_w``, ``color`` (shade)."""
    h = get_num(spec, "height", float(rng.uniform(1.4, 1.7)))
    power = get_num(spec, "power_w", float(rng.uniform(30.0, 70.0)))
    shade_rgb = get_color(spec, "color", pick(rng, _LAMP_SHADES))
    metal = pick(rng, _LAMP_METALS)
    b = MeshBuilder()
    b.add(lathe([0.15, 0.15, 0.1, 0.0], [0.0, 0.02, 0.03, 0.032], sections=14), metal, "prop", "metal")
    sh = 0.3
    b.add(tube((0, 0, 0.03), (0, 0, h - sh + 0.06), 0.011, sides=6), metal, "prop", "metal")
    b.add(lathe([0.22, 0.15], [h - sh, h], sections=16, cap_bottom=False, cap_top=False), shade_rgb, "prop", "fabric")
    bulb = np.array([0.0, 0.0, h - sh + 0.1])
    b.add(trimesh.creation.icosphere(subdivisions=1, radius=0.04).apply_translation(bulb), (1.0, 0.92, 0.75), "prop", "emissive")
    for k in range(3):   # shade spider
        a = 2 * math.pi * k / 3
        b.add(tube(bulb + [0, 0, 0.02], (0.15 * math.cos(a), 0.15 * math.sin(a), h - 0.005), 0.003, sides=3), metal, "prop", "metal")
    lights = [LightSpec("point", bulb, np.array([0.0, 0.0, -1.0]), _LAMP_LIGHT.copy(), power_w=float(power), size_m=0.04,
                        night_only=False)]
    return b, lights, [rect(-0.2, -0.2, 0.2, 0.2)]


@register_prop("rug", placement="point", indoor=True, scatter_spacing=2.5, params={
    "size": Vector(2, 0.3, 10.0, doc="[width, depth], metres (default: random)"),
    "color": Color(doc="field colour"),
    "border_color": Color(doc="border and band colour"),
})
def _build_rug(spec, rng, ctx):
    """A 1 cm rug on the floor (people walk on it: no footprint): ``size`` [w, d], ``color``, ``border_color``."""
    w, d = get_vec(spec, "size", (float(rng.uniform(1.4, 2.6)), float(rng.uniform(1.0, 1.8))))
    rgb = get_color(spec, "color", pick(rng, _RUGS))
    border = get_color(spec, "border_color", shade(rgb, float(rng.choice([0.6, 1.35]))))
    b = MeshBuilder()
    b.add(box((w, d, 0.01), (0, 0, 0.005)), border, "prop", "fabric")
    bw = float(min(0.12, 0.1 * min(w, d)))
    b.add(box((w - 2 * bw, d - 2 * bw, 0.001), (0, 0, 0.0105)), rgb, "prop", "fabric")
    if rng.random() < 0.5:   # a few pattern bands
        n = int(rng.integers(2, 5))
        for k in range(n):
            y = -d / 2 + bw + (k + 0.5) * (d - 2 * bw) / n
            b.add(box((w - 2 * bw - 0.1, 0.05, 0.001), (0, y, 0.0115)), border, "prop", "fabric")
    return b, [], []


@register_prop("plant", placement="point", indoor=True, scatter_spacing=0.8, params={
    "style": Choice(*_PLANT_STYLES, doc="bush, small tree (tall) or long leaves (default: random)"),
    "height": Number(0.2, 3.0, doc="metres (default: random by style)"),
    "color": Color(doc="pot colour"),
})
def _build_plant(spec, rng, ctx):
    """Potted house plant (all ``vegetation``): ``style`` bush / tall / leaves, ``height``, ``color`` (pot)."""
    style = get_style(spec, _PLANT_STYLES, rng)
    h = get_num(spec, "height", float(rng.uniform(0.5, 1.0) if style == "bush" else rng.uniform(0.9, 1.7)))
    pot_rgb = get_color(spec, "color", pick(rng, POTS))
    green = np.asarray(pick(rng, GREENS)) * rng.uniform(0.9, 1.25, 3)
    b = MeshBuilder()
    pr = float(np.clip(0.14 * h + 0.05, 0.1, 0.28))
    ph = float(np.clip(0.25 * h, 0.18, 0.45))
    b.add(lathe([pr * 0.72, pr, pr, pr * 0.92], [0.0, ph * 0.92, ph, ph], sections=12, cap_top=False), pot_rgb, "vegetation",
          "glossy" if rng.random() < 0.5 else "matte")
    b.add(lathe([pr * 0.92, 0.0], [ph - 0.03, ph - 0.029], sections=12, cap_bottom=False), (0.18, 0.12, 0.08), "vegetation", "matte")
    meshes = []
    if style == "leaves":
        n = int(rng.integers(9, 15))
        for k in range(n):
            a = rng.uniform(0, 2 * np.pi)
            tilt = rng.uniform(0.05, 0.38)
            length = (h - ph) * rng.uniform(0.6, 1.0)
            lw = rng.uniform(0.04, 0.08)
            base = np.array([math.cos(a) * pr * 0.4, math.sin(a) * pr * 0.4, ph - 0.03])
            axis = np.array([math.sin(tilt) * math.cos(a), math.sin(tilt) * math.sin(a), math.cos(tilt)])
            side = np.array([-math.sin(a), math.cos(a), 0.0]) * lw
            p1, p2 = base + axis * length * 0.45, base + axis * length
            meshes.append(slab([base - side * 0.3, base + side * 0.3, p1 + side, p2, p1 - side][::1], 0.006))
    else:
        if style == "tall":
            top = h * 0.55
            b.add(tube((0, 0, ph - 0.03), (0, 0, top + 0.1), 0.015, 0.01, sides=5), (0.33, 0.24, 0.15), "vegetation", "matte")
            cz, cr, lumps = top + (h - top) * 0.5, (h - top) * 0.55, int(rng.integers(3, 5))
        else:
            cz, cr, lumps = ph + (h - ph) * 0.5, max(pr * 1.3, (h - ph) * 0.55), int(rng.integers(3, 6))
        for k in range(lumps):
            if k == 0:
                c, r = np.array([0.0, 0.0, cz]), cr * 0.8
            else:
                a = rng.uniform(0, 2 * np.pi)
                c = np.array([math.cos(a) * cr * 0.45, math.sin(a) * cr * 0.45, cz + rng.uniform(-0.3, 0.4) * cr])
                r = cr * rng.uniform(0.45, 0.65)
            sph = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
            dirs = np.asarray(sph.vertices)
            f, phs, amp = noise_dirs(rng, freq=4.0)
            noise = (np.sin(dirs @ f.T + phs) * amp).sum(1) / amp.sum()
            verts = c + dirs * r * (1.0 + 0.2 * noise + 0.1 * rng.uniform(-1, 1, len(dirs)))[:, None]
            verts[:, 2] = np.clip(verts[:, 2], ph + 0.01, h)
            meshes.append(make_mesh(verts, sph.faces))
    crown = concatenate([color_mesh(m, (0, 0, 0)) for m in meshes])
    v = np.asarray(crown.vertices)
    zf = (v[:, 2] - v[:, 2].min()) / max(1e-6, float(np.ptp(v[:, 2])))
    rgb = green[None, :] * (0.6 + 0.5 * zf[:, None]) * rng.uniform(0.85, 1.15, (len(v), 1))
    b.add(vertex_colored(crown, np.clip(rgb, 0, 1)), None, "vegetation", "foliage")
    spread = float(np.abs(v[:, :2]).max()) if len(v) else 0.0
    half = max(pr + 0.05, min(0.6, 0.85 * spread))
    return b, [], [rect(-half, -half, half, half)]
