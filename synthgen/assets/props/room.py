"""Indoor rooms: a closed box with walls, ceiling, skirting, a door, windows, sockets and ceiling lights.

A ``room`` is a point prop whose interior ``size`` ``[w, d, h]`` is centred on
``position``; the walls (12 cm) stand outside the interior and the floor is
the preset's ground.  Walls are named in the local frame: ``front`` (-y),
``right`` (+x), ``back`` (+y), ``left`` (-x).  Its footprints are the wall
strips only (the wall plus 4 cm of trim inside), and its ceiling lights are on
day and night (``night_only = False``).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from synthgen.core.geometry import LightSpec
from synthgen.errors import UsageError

from .base import MeshBuilder, box, lathe, quad_slab, rect, shade, tube
from .indoor_parts import BEDDING, FABRICS, PAINTED, WOODS, jitter
from .params import (Choice, Color, Flag, Integer, Number, Param, Vector, check_table, get_bool, get_choice, get_color,
                     get_num, get_vec, pick)
from .registry import register_prop

# palettes (sRGB 0-1)
_ROOM_WALLS = ((0.91, 0.90, 0.86), (0.88, 0.88, 0.86), (0.80, 0.80, 0.78), (0.86, 0.82, 0.72), (0.78, 0.84, 0.79),
               (0.80, 0.84, 0.90), (0.90, 0.83, 0.76), (0.70, 0.71, 0.71), (0.89, 0.86, 0.73), (0.84, 0.78, 0.80))
_CEILING = (0.94, 0.94, 0.92)
_TRIM = (0.93, 0.92, 0.89)
_CEILING_LIGHT = np.array([1.0, 0.93, 0.82])

_ROOM_WALL_NAMES = ("front", "right", "back", "left")
_WALL_T = 0.12       # wall thickness (outside the interior)
_WALL_STRIP = 0.04   # how far wall-mounted trim reaches into the room (footprint strip inward part)


class Windows(Param):
    """``windows``: a count (0-12, placed at random) or a list of window tables."""

    expects = "an integer in 0..12 or a list of window tables"

    #: Keys of one window table.
    WINDOW_PARAMS: dict[str, Param] = {
        "wall": Choice(*_ROOM_WALL_NAMES, required=True, doc="the wall the window is in"),
        "offset": Number(doc="centre along the wall (local x for front/back, local y for left/right), metres"),
        "width": Number(0.3, 10.0, doc="metres (default 1.2)"),
        "height": Number(0.3, 5.0, doc="metres (default 1.3)"),
        "sill": Number(0.0, 3.0, doc="sill height above the floor, metres (default 0.9)"),
        "curtains": Flag(doc="curtains on a rod (default false)"),
    }

    def check(self, value: Any, path: str) -> None:
        if isinstance(value, int) and not isinstance(value, bool):
            if not 0 <= value <= 12:
                self.fail(path, value)
            return
        if not isinstance(value, (list, tuple)):
            self.fail(path, value)
        for i, win in enumerate(value):
            if not isinstance(win, Mapping):
                self.fail(f"{path}[{i}]", win, "a table with 'wall' and 'offset'")
            check_table(win, self.WINDOW_PARAMS, f"{path}[{i}]")


def _room_window_specs(spec, rng, ctx, lengths: dict, door) -> list[dict]:
    """Normalised window tables ``{wall, offset, width, height, sill, curtains}``."""
    out = []
    raw = spec.get("windows", None)
    if not isinstance(raw, (list, tuple)):   # a count (checked: 0..12) or nothing
        count = int(rng.integers(1, 4)) if raw is None else raw
        walls = [w for w in _ROOM_WALL_NAMES if door is None or w != door[0]]
        order = [walls[int(i)] for i in rng.permutation(len(walls))][: (1 if count <= 2 else 2)]
        per_wall = {w: 0 for w in order}
        for k in range(count):
            per_wall[order[k % len(order)]] += 1
        for wall, n in per_wall.items():
            length = lengths[wall]
            if n == 0:
                continue
            width = float(min(rng.uniform(0.9, 1.5), length / n - 0.7))
            if width < 0.5:
                continue
            height, curtains = float(rng.uniform(1.2, 1.5)), bool(rng.random() < 0.5)
            for i in range(n):
                out.append({"wall": wall, "offset": -length / 2 + (i + 0.5) * length / n, "width": width,
                            "height": height, "sill": 0.9, "curtains": curtains})
        return out
    for i, win in enumerate(raw):
        wctx = f"{ctx}.windows[{i}]"
        wall = win["wall"]
        width = get_num(win, "width", 1.2)
        offset = get_num(win, "offset", 0.0)
        if abs(offset) + width / 2 > lengths[wall] / 2 - 0.1:
            raise UsageError(f"{wctx}: window (offset {offset}, width {width}) does not fit the {wall} wall "
                             f"({lengths[wall]:.2f} m)")
        out.append({"wall": wall, "offset": offset, "width": width,
                    "height": get_num(win, "height", 1.3),
                    "sill": get_num(win, "sill", 0.9),
                    "curtains": get_bool(win, "curtains", False)})
    return out


@register_prop("room", placement="point", indoor=True, scatter_spacing=10.0, params={
    "size": Vector(3, 1.5, (30.0, 30.0, 6.0), doc="interior [width, depth, height], metres (default: random)"),
    "color": Color(doc="wall colour"),
    "door": Flag(doc="a door (default true)"),
    "door_wall": Choice(*_ROOM_WALL_NAMES, doc="wall of the door (default: random)"),
    "door_offset": Number(doc="door centre along its wall, metres (default: random)"),
    "door_width": Number(0.6, 2.0, doc="metres (default 0.9)"),
    "door_color": Color(doc="door leaf colour"),
    "windows": Windows(doc="a count (default: random 1-3) or a list of {wall, offset, width, height, sill, curtains}"),
    "lights": Integer(0, 6, doc="ceiling lights (default by floor area, 1-3)"),
    "light_power_w": Number(0.0, 2000.0, doc="power of each ceiling light, watts (default: random 150-300)"),
})
def _build_room(spec, rng, ctx):
    """A closed box room: interior ``size`` = [w, d, h] centred on ``position``.

    Walls (12 cm thick, outside the interior), ceiling, skirting, a door in a
    frame, windows (light-blue emissive panes in white frames, optional
    curtains), sockets and a switch, and 1-3 ceiling lights (area lights
    pointing down, on day and night).  The floor is the preset's ground.
    Footprints are the wall strips only (wall plus 4 cm of trim inside).
    A door or window that does not fit its wall is a :class:`UsageError`.
    """
    w, d, h = get_vec(spec, "size", (float(rng.uniform(4.0, 8.0)), float(rng.uniform(4.0, 8.0)),
                                     float(rng.uniform(2.5, 3.2))))
    wall_rgb = get_color(spec, "color", pick(rng, _ROOM_WALLS))
    t = _WALL_T
    walls = _RoomWalls(w, d)
    b = MeshBuilder()
    # shell: walls outside the interior, ceiling slab on top
    for sy in (-1, 1):
        b.add(box((w + 2 * t, t, h), (0, sy * (d / 2 + t / 2), h / 2)), wall_rgb, "building", "matte")
    for sx in (-1, 1):
        b.add(box((t, d, h), (sx * (w / 2 + t / 2), 0, h / 2)), wall_rgb, "building", "matte")
    b.add(box((w + 2 * t, d + 2 * t, 0.1), (0, 0, h + 0.05)), _CEILING, "building", "matte")
    door = _room_door(b, walls, spec, rng, ctx, h) if get_bool(spec, "door", True) else None
    _room_skirting_and_sockets(b, walls, rng, wall_rgb, door)
    _room_windows(b, walls, spec, rng, ctx, h, door)
    lights = _room_lights(b, spec, rng, w, d, h)
    s, o = _WALL_STRIP, t + 0.01   # strips reach 4 cm inside and 1 cm beyond the outer wall face
    fps = [rect(-w / 2 - o, -d / 2 - o, w / 2 + o, -d / 2 + s), rect(w / 2 - s, -d / 2 - o, w / 2 + o, d / 2 + o),
           rect(-w / 2 - o, d / 2 - s, w / 2 + o, d / 2 + o), rect(-w / 2 - o, -d / 2 - o, -w / 2 + s, d / 2 + o)]
    return b, lights, fps


class _RoomWalls:
    """The inner faces of a ``w`` x ``d`` room's four walls (``front`` -y, ``back`` +y, ``left`` -x,
    ``right`` +x), in the room's local frame."""

    def __init__(self, w: float, d: float) -> None:
        self.w, self.d = w, d
        self.lengths = {"front": w, "back": w, "left": d, "right": d}

    def box(self, wall, s0, s1, z0, z1, i0, i1):
        """Box on the inner face of ``wall``: along [s0, s1] (local x or y), height [z0, z1], inset [i0, i1]."""
        w, d = self.w, self.d
        if wall in ("front", "back"):
            sy = -1 if wall == "front" else 1
            y0, y1 = sy * (d / 2 - i0), sy * (d / 2 - i1)
            return box((s1 - s0, abs(y1 - y0), z1 - z0), ((s0 + s1) / 2, (y0 + y1) / 2, (z0 + z1) / 2))
        sx = -1 if wall == "left" else 1
        x0, x1 = sx * (w / 2 - i0), sx * (w / 2 - i1)
        return box((abs(x1 - x0), s1 - s0, z1 - z0), ((x0 + x1) / 2, (s0 + s1) / 2, (z0 + z1) / 2))

    def point(self, wall, s, z, inset):
        """The point ``s`` along ``wall``, at height ``z``, ``inset`` in from its inner face."""
        if wall in ("front", "back"):
            return np.array([s, (-1 if wall == "front" else 1) * (self.d / 2 - inset), z])
        return np.array([(-1 if wall == "left" else 1) * (self.w / 2 - inset), s, z])


def _room_door(b: MeshBuilder, walls: _RoomWalls, spec, rng, ctx, h: float) -> tuple[str, float, float]:
    """The door: leaf with raised panels, casing, handle and a light switch; returns (wall, offset, width)."""
    wall_box = walls.box
    wall = get_choice(spec, "door_wall", _ROOM_WALL_NAMES, rng)
    dw = get_num(spec, "door_width", 0.9)
    length = walls.lengths[wall]
    room = length / 2 - dw / 2 - 0.15
    if room < 0:
        raise UsageError(f"{ctx}: a {dw} m door does not fit the {wall} wall ({length:.2f} m)")
    off = get_num(spec, "door_offset", float(rng.uniform(-room, room)))
    if abs(off) > room:
        raise UsageError(f"{ctx}: 'door_offset' {off} puts the door outside the {wall} wall "
                         f"(|offset| <= {room:.2f})")
    dh = float(min(2.05, h - 0.25))
    door_rgb = get_color(spec, "door_color", pick(rng, WOODS[:3] + PAINTED[:1] * 3))
    b.add(wall_box(wall, off - dw / 2, off + dw / 2, 0.005, dh, 0.0, 0.015), door_rgb, "building", "matte")
    for k in range(2):   # raised panels on the leaf
        z0 = 0.15 + k * (dh - 0.15) / 2
        b.add(wall_box(wall, off - dw / 2 + 0.12, off + dw / 2 - 0.12, z0 + 0.05, z0 + (dh - 0.15) / 2 - 0.08, 0.015, 0.022),
              shade(door_rgb, 0.93), "building", "matte")
    for sgn in (-1, 1):   # casing
        s = off + sgn * (dw / 2 + 0.035)
        b.add(wall_box(wall, s - 0.035, s + 0.035, 0.0, dh + 0.07, 0.0, 0.03), _TRIM, "building", "matte")
    b.add(wall_box(wall, off - dw / 2 - 0.07, off + dw / 2 + 0.07, dh, dh + 0.07, 0.0, 0.03), _TRIM, "building", "matte")
    hs = off + dw / 2 - 0.09
    b.add(wall_box(wall, hs - 0.02, hs + 0.02, 1.0, 1.04, 0.015, 0.07), (0.75, 0.75, 0.74), "building", "metal")
    b.add(wall_box(wall, hs - 0.13, hs + 0.02, 1.01, 1.03, 0.06, 0.08), (0.75, 0.75, 0.74), "building", "metal")
    # light switch beside the door (on the far side from the hinge)
    ss = off + dw / 2 + 0.25 if off + dw / 2 + 0.35 < length / 2 else off - dw / 2 - 0.25
    b.add(wall_box(wall, ss - 0.04, ss + 0.04, 1.06, 1.14, 0.0, 0.012), _TRIM, "building", "matte")
    return wall, off, dw


def _room_skirting_and_sockets(b: MeshBuilder, walls: _RoomWalls, rng, wall_rgb, door) -> None:
    """Skirting boards (broken at the door) and one to three wall sockets."""
    lengths = walls.lengths
    skirt_rgb = _TRIM if rng.random() < 0.7 else shade(wall_rgb, 0.7)
    for wall in _ROOM_WALL_NAMES:
        L = lengths[wall]
        spans = [(-L / 2, L / 2)]
        if door is not None and door[0] == wall:
            spans = [(-L / 2, door[1] - door[2] / 2 - 0.07), (door[1] + door[2] / 2 + 0.07, L / 2)]
        for s0, s1 in spans:
            if s1 - s0 > 0.02:
                b.add(walls.box(wall, s0, s1, 0.0, 0.08, 0.0, 0.015), skirt_rgb, "building", "matte")
    for k in range(int(rng.integers(1, 4))):
        wall = pick(rng, _ROOM_WALL_NAMES)
        s = float(rng.uniform(-lengths[wall] / 2 + 0.3, lengths[wall] / 2 - 0.3))
        if door is not None and door[0] == wall and abs(s - door[1]) < door[2] / 2 + 0.3:
            continue
        b.add(walls.box(wall, s - 0.04, s + 0.04, 0.26, 0.34, 0.0, 0.012), _TRIM, "building", "matte")


def _room_windows(b: MeshBuilder, walls: _RoomWalls, spec, rng, ctx, h: float, door) -> None:
    """Windows: emissive panes in white frames with a transom bar, and optional curtains on a rod."""
    wall_box, wall_point, lengths = walls.box, walls.point, walls.lengths
    pane_base = np.array([0.70, 0.81, 0.93]) * rng.uniform(0.92, 1.05)
    curtain_rgb = pick(rng, FABRICS + BEDDING)
    for win in _room_window_specs(spec, rng, ctx, lengths, door):
        wall, off, ww = win["wall"], win["offset"], win["width"]
        if door is not None and door[0] == wall and abs(off - door[1]) < (ww + door[2]) / 2 + 0.1:
            raise UsageError(f"{ctx}: a window at {wall} offset {off} overlaps the door")
        z0 = win["sill"]
        z1 = float(min(z0 + win["height"], h - 0.18))
        if z1 - z0 < 0.3:
            raise UsageError(f"{ctx}: window on the {wall} wall is too tall for a {h} m room")
        s0, s1 = off - ww / 2, off + ww / 2
        b.add(wall_box(wall, s0, s1, z0, z1, 0.0, 0.008), np.clip(pane_base * rng.uniform(0.95, 1.05), 0, 1), "building", "emissive")
        fw = 0.06
        for a, c in ((s0 - fw, s0), (s1, s1 + fw)):
            b.add(wall_box(wall, a, c, z0 - fw, z1 + fw, 0.0, 0.045), _TRIM, "building", "matte")
        b.add(wall_box(wall, s0, s1, z1, z1 + fw, 0.0, 0.045), _TRIM, "building", "matte")
        b.add(wall_box(wall, s0 - 0.1, s1 + 0.1, z0 - 0.05, z0, 0.0, 0.06), _TRIM, "building", "matte")
        if ww > 0.8:
            b.add(wall_box(wall, off - 0.022, off + 0.022, z0, z1, 0.0, 0.035), _TRIM, "building", "matte")
        b.add(wall_box(wall, s0, s1, z0 + 0.72 * (z1 - z0) - 0.02, z0 + 0.72 * (z1 - z0) + 0.02, 0.0, 0.035),
              _TRIM, "building", "matte")
        if win["curtains"]:
            ztop = float(min(z1 + 0.16, h - 0.03))
            rod0, rod1 = wall_point(wall, s0 - 0.45, ztop, 0.03), wall_point(wall, s1 + 0.45, ztop, 0.03)
            b.add(tube(rod0, rod1, 0.01, sides=6, caps=True), (0.55, 0.55, 0.55), "prop", "metal")
            for sgn in (-1, 1):
                edge = s0 if sgn < 0 else s1
                lim = lengths[wall] / 2 - 0.01
                ss = np.clip(np.linspace(edge + sgn * 0.42, edge - sgn * 0.02, 9), -lim, lim)
                zc0 = max(0.3, z0 - 0.25)
                for k in range(8):
                    i0 = 0.006 + (0.018 if k % 2 else 0.0)
                    p = wall_point(wall, ss[k], zc0, i0)
                    q = wall_point(wall, ss[k + 1], zc0, 0.006 + (0.0 if k % 2 else 0.018))
                    b.add(quad_slab(p, q - p, (0, 0, ztop - 0.02 - zc0), 0.008), jitter(curtain_rgb, rng, 0.04), "prop", "fabric")


def _room_lights(b: MeshBuilder, spec, rng, w: float, d: float, h: float) -> list[LightSpec]:
    """Ceiling lights: area lights pointing down under flush panel or dome fixtures, along the long axis."""
    n_default = 1 if w * d < 18 else (2 if w * d < 36 else 3)
    n_lights = spec.get("lights", n_default)
    power = get_num(spec, "light_power_w", float(rng.uniform(150.0, 300.0)))
    fixture = pick(rng, ("panel", "dome"))
    tint = _CEILING_LIGHT * rng.uniform(0.97, 1.0, 3)
    lights = []
    for k in range(n_lights):
        if w >= d:
            x, y = -w / 2 + (k + 0.5) * w / n_lights, 0.0
        else:
            x, y = 0.0, -d / 2 + (k + 0.5) * d / n_lights
        if fixture == "panel":
            b.add(box((0.5, 0.5, 0.03), (x, y, h - 0.015)), (0.85, 0.85, 0.85), "prop", "metal")
            b.add(box((0.46, 0.46, 0.012), (x, y, h - 0.036)), (1.0, 0.97, 0.92), "prop", "emissive")
            z_light = h - 0.045
        else:
            b.add(lathe([0.2, 0.18, 0.12, 0.0], [h, h - 0.05, h - 0.1, h - 0.11], sections=12, center=(x, y),
                         cap_bottom=False, cap_top=False), (1.0, 0.97, 0.92), "prop", "emissive")
            z_light = h - 0.115
        lights.append(LightSpec("area", np.array([x, y, z_light]), np.array([0.0, 0.0, -1.0]), tint.copy(),
                                power_w=float(power), size_m=0.45, night_only=False))
    return lights
