"""Park and campus props: kerbs along the paths, and signs (notice boards, way markers)."""

from __future__ import annotations

import math

import numpy as np

from .base import CONCRETE, DARK_METAL, MeshBuilder, box, placement_matrix, tube
from .params import Choice, Color, Number, get_choice, get_color, get_num
from .registry import register_prop, segment_points

_PANELS = ((0.10, 0.30, 0.18), (0.12, 0.20, 0.42), (0.55, 0.40, 0.22), (0.85, 0.85, 0.82))


@register_prop("kerb", placement="segment", params={
    "height": Number(0.02, 0.4, doc="height above the ground, metres (default 0.12)"),
    "width": Number(0.05, 1.0, doc="width, metres (default 0.15)"),
    "color": Color(doc="stone colour (default concrete)"),
})
def _build_kerb(spec, rng, ctx):
    """A kerb stone run along ``start``-``end`` or ``points`` (labelled ground, no footprint:
    people step over it), in 1 m stones with hairline joints."""
    pts = segment_points(spec, ctx)
    h = get_num(spec, "height", 0.12)
    w = get_num(spec, "width", 0.15)
    rgb = np.asarray(get_color(spec, "color", CONCRETE), dtype=float)
    b = MeshBuilder()
    for p0, p1 in zip(pts[:-1], pts[1:]):
        d = p1 - p0
        length = float(np.linalg.norm(d))
        n = max(1, int(round(length)))
        stone = length / n
        yaw = math.atan2(d[1], d[0])
        for k in range(n):
            c = p0 + d * (k + 0.5) / n
            one = MeshBuilder()
            one.add(box((stone - 0.01, w, h), (0.0, 0.0, h / 2)), rgb * float(rng.uniform(0.9, 1.08)),
                    "ground", "concrete")
            b.extend(one, [placement_matrix(c[0], c[1], yaw)])
    return b, [], []


@register_prop("sign", placement="point", scatter_spacing=3.0, params={
    "style": Choice("board", "marker", doc="a notice board on two posts, or a way marker on one post "
                                           "(default: random)"),
    "height": Number(1.0, 4.0, doc="top of the panel, metres (default: 2.0 board, 2.6 marker)"),
    "color": Color(doc="panel colour"),
})
def _build_sign(spec, rng, ctx):
    """A park sign facing -y: a notice board (1.4 m panel on two posts) or a way marker
    (arrow blades on one post)."""
    style = get_choice(spec, "style", ("board", "marker"), rng)
    panel = get_color(spec, "color", _PANELS[int(rng.integers(len(_PANELS)))])
    b = MeshBuilder()
    if style == "board":
        top = get_num(spec, "height", 2.0)
        for x in (-0.65, 0.65):
            b.add(tube((x, 0.0, 0.0), (x, 0.0, top), 0.04, sides=6), DARK_METAL, "pole", "metal")
        b.add(box((1.4, 0.05, 0.9), (0.0, -0.05, top - 0.5)), panel, "prop", "matte")
        b.add(box((1.2, 0.01, 0.7), (0.0, -0.08, top - 0.5)), (0.9, 0.9, 0.86), "prop", "matte")
        return b, [], [np.array([[-0.75, -0.15], [0.75, -0.15], [0.75, 0.1], [-0.75, 0.1]])]
    top = get_num(spec, "height", 2.6)
    b.add(tube((0.0, 0.0, 0.0), (0.0, 0.0, top), 0.05, sides=6), DARK_METAL, "pole", "metal")
    for k in range(int(rng.integers(1, 4))):
        z = top - 0.2 - 0.3 * k
        a = float(rng.uniform(0.0, 2.0 * math.pi))
        blade = MeshBuilder()
        blade.add(box((0.7, 0.03, 0.18), (0.4, 0.0, z)), panel, "prop", "matte")
        b.extend(blade, [placement_matrix(0.0, 0.0, a)])
    return b, [], [np.array([[-0.15, -0.15], [0.15, -0.15], [0.15, 0.15], [-0.15, 0.15]])]
