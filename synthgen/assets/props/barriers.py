"""Segment props (bike-rack crowd barriers, Heras fences) and the aluminium box truss.

A segment prop runs along ``start``→``end`` or the polyline ``points`` and is
laid out as panels of about the real pitch (2.4 m barriers, 3.5 m fence
panels); its footprints are one rectangle per run.  The panel rows and the
truss are also used by the festival gate and stage.
"""

from __future__ import annotations

import math

import numpy as np

from synthgen.core.geometry import concatenate

from .base import (CONCRETE, GALVANISED, MeshBuilder, axis_frame, box, colored, placement_matrix, quad_slab,
                   segment_rect, tube)
from .params import Color, Flag, get_color
from .registry import register_prop, segment_points


def box_truss(b: MeshBuilder, p0, p1, size: float = 0.3, rgb=(0.72, 0.73, 0.75), semantic="pole",
              chord_r: float = 0.025, lace_r: float = 0.01, sides: int = 5) -> None:
    """Square aluminium box truss from ``p0`` to ``p1`` (chords + zig-zag lacing)."""
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    axis = p1 - p0
    length = float(np.linalg.norm(axis))
    u, v = axis_frame(axis)
    h = size / 2
    offs = [(u + v) * h, (u - v) * h, (-u - v) * h, (-u + v) * h]
    meshes = [tube(p0 + o, p1 + o, chord_r, sides=sides) for o in offs]
    nseg = max(1, int(round(length / size)))
    inset = axis / length * 0.03  # keep the lacing inside the chords' span
    q0 = p0 + inset
    step = (axis - 2 * inset) / nseg
    for f in range(4):
        oa, ob = offs[f], offs[(f + 1) % 4]
        for k in range(nseg):
            s, e = (oa, ob) if k % 2 == 0 else (ob, oa)
            meshes.append(tube(q0 + step * k + s, q0 + step * (k + 1) + e, lace_r, sides=3))
    b.add(concatenate([colored(m, rgb) for m in meshes]), None, semantic, "metal")


def barrier_panel(length: float, rgb) -> MeshBuilder:
    """One bike-rack crowd barrier panel in panel-local coords (x along, 0..length)."""
    b = MeshBuilder()
    ms = []
    x0, x1 = 0.08, length - 0.08
    top, bot = 1.08, 0.20
    ms.append(tube((x0, 0, 0.03), (x0, 0, top), 0.019, sides=6))
    ms.append(tube((x1, 0, 0.03), (x1, 0, top), 0.019, sides=6))
    ms.append(tube((x0, 0, top), (x1, 0, top), 0.019, sides=6))
    ms.append(tube((x0, 0, bot), (x1, 0, bot), 0.016, sides=6))
    nbar = max(2, int(round((x1 - x0) / 0.135)) - 1)
    for x in np.linspace(x0, x1, nbar + 2)[1:-1]:
        ms.append(tube((x, 0, bot), (x, 0, top), 0.009, sides=3))
    # flat steel feet under both uprights + interlocking hooks
    for x in (x0, x1):
        ms.append(box((0.05, 0.72, 0.012), (x, 0, 0.006)))
        ms.append(tube((x, -0.34, 0.012), (x, 0, 0.12), 0.008, sides=4))
        ms.append(tube((x, 0.34, 0.012), (x, 0, 0.12), 0.008, sides=4))
    ms.append(box((0.08, 0.02, 0.03), (length - 0.02, 0, top - 0.05)))
    b.add(concatenate([colored(m, rgb) for m in ms]), None, "fence", "metal")
    return b


def heras_panel(length: float, rgb, scrim_rgb) -> MeshBuilder:
    """One Heras mesh construction-fence panel (x along 0..length) with a concrete foot at x=0."""
    b = MeshBuilder()
    ms = []
    x0, x1, z0, z1 = 0.04, length - 0.04, 0.10, 2.05
    for a, c in (((x0, 0, z0), (x0, 0, z1)), ((x1, 0, z0), (x1, 0, z1)), ((x0, 0, z1), (x1, 0, z1)), ((x0, 0, z0), (x1, 0, z0))):
        ms.append(tube(a, c, 0.02, sides=6))
    for x in np.arange(x0 + 0.2, x1 - 0.05, 0.2):
        ms.append(tube((x, 0, z0), (x, 0, z1), 0.0035, sides=3))
    for z in np.linspace(z0, z1, 9)[1:-1]:
        ms.append(tube((x0, 0, z), (x1, 0, z), 0.0035, sides=3))
    # couplers at the joint
    for z in (0.35, 1.80):
        ms.append(box((0.10, 0.07, 0.06), (0.0, 0.0, z)))
    b.add(concatenate([colored(m, rgb) for m in ms]), None, "fence", "metal")
    foot = box((0.70, 0.22, 0.14), (0.0, 0.0, 0.07))
    b.add(foot, CONCRETE, "fence", "matte")
    if scrim_rgb is not None:
        scrim = quad_slab((x0, 0.035, z0 + 0.05), (x1 - x0, 0, 0), (0, 0, z1 - z0 - 0.1), 0.006)
        b.add(scrim, scrim_rgb, "fence", "fabric")
    return b


def segment_row(points: np.ndarray, panel_fn, pitch: float, half_width: float, end_extend: float,
                final_foot: MeshBuilder | None = None) -> tuple[MeshBuilder, list[np.ndarray]]:
    """Lay panels along a polyline (in whatever frame ``points`` are given)."""
    out = MeshBuilder()
    footprints = []
    for p0, p1 in zip(points[:-1], points[1:]):
        d = p1 - p0
        seg_len = float(np.linalg.norm(d))
        n = max(1, int(math.ceil(seg_len / pitch - 0.15)))
        plen = seg_len / n
        yaw = math.atan2(d[1], d[0])
        panel = panel_fn(plen)
        mats = [placement_matrix(p0[0] + d[0] * k / n, p0[1] + d[1] * k / n, yaw) for k in range(n)]
        out.extend(panel, mats)
        if final_foot is not None:
            out.extend(final_foot, [placement_matrix(p1[0], p1[1], yaw)])
        footprints.append(segment_rect(p0, p1, half_width, end_extend))
    return out, footprints


@register_prop("crowd_barrier", placement="segment", params={
    "color": Color(doc="frame colour (default galvanised steel)"),
})
def _build_crowd_barrier(spec, rng, ctx):
    """Bike-rack barrier panels, 1.1 m high, 2.4 m pitch."""
    pts = segment_points(spec, ctx)
    rgb = get_color(spec, "color", GALVANISED)
    b, fps = segment_row(pts, lambda L: barrier_panel(L, rgb), 2.4, 0.40, 0.05)
    return b, [], fps


@register_prop("fence", placement="segment", params={
    "frame_color": Color(doc="mesh frame colour (default galvanised steel)"),
    "scrim": Flag(doc="a fabric screen on the mesh (default: true when color is given)"),
    "color": Color(doc="scrim colour"),
})
def _build_fence(spec, rng, ctx):
    """Heras construction-fence panels, 2.05 m high, 3.5 m pitch, on concrete feet."""
    pts = segment_points(spec, ctx)
    rgb = get_color(spec, "frame_color", GALVANISED)
    scrim = spec.get("scrim", "color" in spec)
    scrim_rgb = get_color(spec, "color", (0.12, 0.26, 0.17)) if scrim else None
    last_foot = MeshBuilder()
    last_foot.add(box((0.70, 0.22, 0.14), (0.0, 0.0, 0.07)), CONCRETE, "fence", "matte")
    b, fps = segment_row(pts, lambda L: heras_panel(L, rgb, scrim_rgb), 3.5, 0.30, 0.40, last_foot)
    return b, [], fps
