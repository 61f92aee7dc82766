"""Furniture that holds things: bookshelves, cabinets (sideboard, wardrobe, kitchen run), TV consoles.

Indoor point props in the local frame of :mod:`synthgen.assets.props`: origin
at the footprint centre on the floor, open side / doors / screen towards local
``-y``, back (the wall side) at ``+y``.
"""

from __future__ import annotations

from .base import MeshBuilder, box, rect, shade, tube
from .indoor_parts import BOOKS, PAINTED, SCREEN_OFF, WOODS, cabinet_doors, clutter, jitter, legs, wood_material
from .params import Choice, Color, Flag, Number, Vector, get_bool, get_color, get_num, get_style, get_vec, pick
from .registry import register_prop

_CABINET_STYLES = ("sideboard", "wardrobe", "kitchen")
_WORKTOPS = ((0.85, 0.85, 0.83), (0.2, 0.2, 0.21), (0.55, 0.4, 0.25), (0.6, 0.6, 0.6))


@register_prop("shelf", placement="point", indoor=True, scatter_spacing=1.3, params={
    "size": Vector(3, 0.3, 4.0, doc="[width, depth, height], metres (default: random)"),
    "color": Color(doc="carcass colour"),
    "fill": Number(0.0, 1.0, doc="share of each shelf's length filled with books (default: random)"),
})
def _build_shelf(spec, rng, ctx):
    """Bookshelf, open front at -y: ``size`` [w, d, h], ``color``, ``fill`` (0-1, share of shelf length with books)."""
    default = (float(rng.uniform(0.8, 1.2)), float(rng.uniform(0.28, 0.36)), float(rng.uniform(1.6, 2.0)))
    w, d, h = get_vec(spec, "size", default)
    rgb = get_color(spec, "color", pick(rng, WOODS + PAINTED[:3]))
    fill = get_num(spec, "fill", float(rng.uniform(0.55, 0.95)))
    mat = wood_material(rng)
    b = MeshBuilder()
    bt = 0.02
    for sx in (-1, 1):
        b.add(box((bt, d, h), (sx * (w / 2 - bt / 2), 0, h / 2)), rgb, "prop", mat)
    b.add(box((w, d, bt), (0, 0, h - bt / 2)), rgb, "prop", mat)
    b.add(box((w - 2 * bt, 0.015, h - bt), (0, d / 2 - 0.0075, (h - bt) / 2)), shade(rgb, 0.85), "prop", mat)
    plinth = 0.07
    b.add(box((w - 2 * bt, d - 0.02, plinth), (0, -0.01, plinth / 2)), shade(rgb, 0.9), "prop", mat)
    n_rows = max(2, int(round((h - plinth - bt) / 0.34)))
    gap = (h - plinth - bt) / n_rows
    inner = w - 2 * bt
    books = 0
    for r in range(n_rows):
        z0 = plinth + r * gap
        if r > 0:
            b.add(box((inner, d - 0.02, bt), (0, -0.01, z0 + bt / 2)), rgb, "prop", mat)
        zb = z0 + (bt if r > 0 else 0.0)
        avail = gap - bt - 0.01
        row_len = inner * fill * rng.uniform(0.7, 1.2)
        if rng.random() < 0.15:
            clutter(b, rng, -inner / 2, inner / 2, -d / 2 + 0.02, d / 2 - 0.03, zb, int(rng.integers(1, 3)))
            continue
        x = -inner / 2 + 0.005 if rng.random() < 0.5 else -inner / 2 + (inner - min(row_len, inner))
        end = min(inner / 2 - 0.005, x + row_len)
        while x < end - 0.02 and books < 110:
            bw = float(rng.uniform(0.018, 0.055))
            if x + bw > end:
                break
            bh = float(min(avail, rng.uniform(0.55, 0.95) * avail))
            bd = float(min(d - 0.04, rng.uniform(0.15, 0.24)))
            b.add(box((bw, bd, bh), (x + bw / 2, -d / 2 + 0.02 + bd / 2, zb + bh / 2)), jitter(pick(rng, BOOKS), rng, 0.1), "prop", "matte")
            books += 1
            x += bw + (0.001 if rng.random() < 0.9 else float(rng.uniform(0.02, 0.08)))
    if h < 1.3:
        clutter(b, rng, -w / 2 + 0.05, w / 2 - 0.05, -d / 2 + 0.05, d / 2 - 0.05, h, int(rng.integers(1, 3)))
    return b, [], [rect(-w / 2 - 0.02, -d / 2 - 0.02, w / 2 + 0.02, d / 2 + 0.02)]


@register_prop("cabinet", placement="point", indoor=True, scatter_spacing=1.8, params={
    "style": Choice(*_CABINET_STYLES, doc="sideboard, wardrobe or kitchen run (default: random, 3:1:1)"),
    "size": Vector(3, 0.3, 6.0, doc="[width, depth, height], metres (default by style)"),
    "color": Color(doc="door colour"),
    "upper": Flag(doc="kitchen: wall cabinets above the worktop (default true)"),
    "items": Flag(doc="sideboard: clutter on top (default: random, 80 %)"),
})
def _build_cabinet(spec, rng, ctx):
    """Storage furniture, doors at -y: ``style`` sideboard / wardrobe / kitchen, ``size`` [w, d, h], ``color``.

    ``kitchen`` is a base-unit run with a worktop, a sink and (``upper = true``)
    wall cabinets above, so it must stand against a wall.
    """
    style = get_style(spec, _CABINET_STYLES, rng, (3, 1, 1))
    defaults = {"sideboard": (float(rng.uniform(1.0, 1.8)), 0.45, float(rng.uniform(0.75, 0.9))),
                "wardrobe": (float(rng.uniform(0.9, 1.6)), 0.6, float(rng.uniform(1.9, 2.1))),
                "kitchen": (float(rng.uniform(1.6, 3.0)), 0.6, 0.9)}
    w, d, h = get_vec(spec, "size", defaults[style])
    rgb = get_color(spec, "color", pick(rng, WOODS + PAINTED))
    mat = "glossy" if rng.random() < 0.35 else "matte"
    b = MeshBuilder()
    plinth = 0.08 if style != "sideboard" else 0.12
    body = shade(rgb, 0.92)
    if style == "sideboard":
        legs(b, (-w / 2 + 0.05, w / 2 - 0.05), (-d / 2 + 0.05, d / 2 - 0.05), 0.0, plinth, 0.035, (0.15, 0.15, 0.15), "metal")
    else:
        b.add(box((w - 0.04, d - 0.06, plinth), (0, 0.02, plinth / 2)), (0.15, 0.15, 0.15), "prop", "matte")
    top_t = 0.03
    b.add(box((w, d - 0.02, h - plinth - top_t), (0, 0.01, (plinth + h - top_t) / 2)), body, "prop", mat)
    n = max(1, int(round(w / (0.5 if style != "wardrobe" else 0.55))))
    if style == "kitchen":
        work = pick(rng, _WORKTOPS)
        b.add(box((w + 0.02, d + 0.03, 0.04), (0, -0.005, h - 0.02)), work, "prop", "glossy")
        cabinet_doors(b, rng, -w / 2, w / 2, plinth, h - 0.04, -d / 2 + 0.02, n, rgb, mat, drawers=1)
        # sink and tap
        sx = float(rng.uniform(-w / 2 + 0.45, w / 2 - 0.45)) if w > 1.0 else 0.0
        b.add(box((0.5, 0.4, 0.005), (sx, -0.02, h + 0.001)), (0.7, 0.7, 0.72), "prop", "metal")
        b.add(box((0.42, 0.32, 0.004), (sx, -0.02, h + 0.005)), (0.35, 0.35, 0.37), "prop", "metal")
        b.add(tube((sx, 0.22, h), (sx, 0.22, h + 0.28), 0.012, sides=6), (0.75, 0.75, 0.77), "prop", "metal")
        b.add(tube((sx, 0.22, h + 0.28), (sx, 0.06, h + 0.26), 0.01, sides=6, caps=True), (0.75, 0.75, 0.77), "prop", "metal")
        if get_bool(spec, "upper", True):
            uz0, uz1, ud = h + 0.55, min(h + 1.3, 2.3), 0.34
            b.add(box((w, ud, uz1 - uz0), (0, d / 2 - ud / 2, (uz0 + uz1) / 2)), body, "prop", mat)
            cabinet_doors(b, rng, -w / 2, w / 2, uz0, uz1, d / 2 - ud, n, rgb, mat)
        else:
            clutter(b, rng, -w / 2 + 0.05, sx - 0.3, -d / 2 + 0.08, d / 2 - 0.08, h, 2)
    else:
        b.add(box((w, d, top_t), (0, 0, h - top_t / 2)), rgb, "prop", mat)
        drawers = 1 if style == "sideboard" and rng.random() < 0.6 else 0
        cabinet_doors(b, rng, -w / 2 + 0.01, w / 2 - 0.01, plinth + 0.01, h - top_t - 0.01, -d / 2 + 0.02, n, rgb, mat, drawers)
        if style == "sideboard" and get_bool(spec, "items", rng.random() < 0.8):
            clutter(b, rng, -w / 2 + 0.05, w / 2 - 0.05, -d / 2 + 0.05, d / 2 - 0.05, h, int(rng.integers(1, 4)))
    return b, [], [rect(-w / 2 - 0.02, -d / 2 - 0.04, w / 2 + 0.02, d / 2 + 0.02)]


@register_prop("tv", placement="point", indoor=True, params={
    "size": Vector(3, 0.4, 4.0, doc="console [width, depth, height], metres (default: random)"),
    "screen_in": Number(15.0, 100.0, doc="screen diagonal, inches (default: random 40-65)"),
    "color": Color(doc="console colour"),
    "screen_on": Flag(doc="the screen glows (default: random, 20 %)"),
})
def _build_tv(spec, rng, ctx):
    """Flat TV on a low media console, screen facing -y: ``size`` [w, d, h] (console), ``screen_in`` (diagonal inches), ``screen_on``."""
    default = (float(rng.uniform(1.2, 1.8)), float(rng.uniform(0.38, 0.45)), float(rng.uniform(0.42, 0.55)))
    w, d, h = get_vec(spec, "size", default)
    inches = get_num(spec, "screen_in", float(rng.choice([40.0, 43.0, 50.0, 55.0, 65.0])))
    rgb = get_color(spec, "color", pick(rng, WOODS + PAINTED[:3]))
    on = get_bool(spec, "screen_on", rng.random() < 0.2)
    mat = wood_material(rng)
    b = MeshBuilder()
    legs(b, (-w / 2 + 0.05, w / 2 - 0.05), (-d / 2 + 0.05, d / 2 - 0.05), 0.0, 0.1, 0.035, shade(rgb, 0.8), mat)
    b.add(box((w, d, h - 0.1), (0, 0, (0.1 + h) / 2)), shade(rgb, 0.94), "prop", mat)
    n = max(2, int(round(w / 0.45)))
    cabinet_doors(b, rng, -w / 2 + 0.01, w / 2 - 0.01, 0.11, h - 0.01, -d / 2, n, rgb, mat)
    sw = inches * 0.0254 * 0.8716
    sh = inches * 0.0254 * 0.4903
    dark = (0.06, 0.06, 0.065)
    y = 0.05
    b.add(box((min(0.5, w * 0.4), 0.22, 0.015), (0, y, h + 0.0075)), dark, "prop", "metal")
    b.add(box((0.06, 0.03, 0.12), (0, y + 0.02, h + 0.07)), dark, "prop", "metal")
    zc = h + 0.08 + sh / 2
    b.add(box((sw + 0.02, 0.04, sh + 0.02), (0, y, zc)), dark, "prop", "matte")
    b.add(box((sw, 0.004, sh), (0, y - 0.021, zc)), (0.2, 0.3, 0.45) if on else SCREEN_OFF, "prop", "emissive" if on else "glossy")
    if rng.random() < 0.5:   # soundbar
        b.add(box((min(sw * 0.8, w - 0.1), 0.09, 0.07), (0, -d / 2 + 0.07, h + 0.035)), (0.1, 0.1, 0.11), "prop", "matte")
    side = (w - sw) / 2
    if side > 0.25:
        clutter(b, rng, -w / 2 + 0.03, -sw / 2 - 0.02, -d / 2 + 0.05, d / 2 - 0.05, h, 1)
        clutter(b, rng, sw / 2 + 0.02, w / 2 - 0.03, -d / 2 + 0.05, d / 2 - 0.05, h, 1)
    return b, [], [rect(-w / 2 - 0.02, -d / 2 - 0.02, w / 2 + 0.02, d / 2 + 0.02)]
