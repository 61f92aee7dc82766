"""The far field: cheap geometry from the edge of a preset's ground out to a few kilometres.

A preset's ``[far_field]`` table (``docs/presets.md``) asks for it, and
:func:`synthgen.scene.model.build_environment` calls :func:`build_far_field`.
It gives every outdoor view a world beyond the ROI (finite depth past
``roi_max_depth``) instead of an empty plane under the sky:

* a **terrain ring** that continues the ground without a seam (its inner edge
  is the ground grid's border, vertex for vertex), stays flat out to the nearest
  far-field object and then rises to hills at the outer edge, so no world edge
  is ever visible; a patchwork of field colours;
* **tree lines**: woods and hedgerows, prisms with a bumpy crown line 10-20 m high and
  80-450 m long, mostly within 1.5 km;
* **scattered buildings**: farmhouses and sheds (boxes, half with a gable roof);
* a **town skyline** in an azimuth sector: blocks and towers, taller towards the
  sector's centre.

Everything is low poly (boxes and prisms; a few thousand triangles in all) and
comes back merged per (semantic, material): ``ground``/terrain surface,
``vegetation``/``foliage``, ``building``/``facade`` (walls; the material draws the
windows), ``building``/``glass`` (glazed towers), ``building``/``concrete`` (roofs).
Far-field parts have no footprints: nobody walks there.
"""

from __future__ import annotations

import math

import numpy as np
import trimesh

from synthgen.core.geometry import MeshPart, concatenate

__all__ = ["build_far_field", "FAR_FIELD_MIN_DISTANCE"]

#: Nearest distance of a far-field object from the origin, metres (beyond a 200 m ROI
#: for cameras standing on the preset's ground).
FAR_FIELD_MIN_DISTANCE = 320.0

#: Field colours of the terrain patchwork (sRGB), by terrain surface.
_FIELDS = {
    "grass": ((0.30, 0.42, 0.17), (0.36, 0.46, 0.20), (0.42, 0.44, 0.22), (0.26, 0.36, 0.15), (0.52, 0.48, 0.28)),
    "grass_worn": ((0.40, 0.44, 0.22), (0.46, 0.45, 0.27), (0.34, 0.40, 0.19)),
    "dirt": ((0.45, 0.36, 0.25), (0.50, 0.42, 0.30), (0.38, 0.40, 0.20)),
    "gravel": ((0.58, 0.55, 0.50), (0.50, 0.48, 0.44)),
    "concrete": ((0.62, 0.61, 0.58), (0.55, 0.55, 0.53)),
    "asphalt": ((0.30, 0.30, 0.31), (0.36, 0.36, 0.36)),
    "paving": ((0.55, 0.52, 0.48), (0.50, 0.48, 0.45)),
    "cobble": ((0.47, 0.45, 0.42),),
}
_WALLS = ((0.78, 0.74, 0.66), (0.68, 0.52, 0.42), (0.82, 0.80, 0.76), (0.55, 0.56, 0.58), (0.72, 0.62, 0.48),
          (0.60, 0.40, 0.32), (0.88, 0.84, 0.72), (0.70, 0.70, 0.72))
_ROOFS = ((0.30, 0.30, 0.31), (0.45, 0.26, 0.20), (0.36, 0.34, 0.33))
_GLASS = ((0.30, 0.40, 0.50), (0.35, 0.42, 0.46), (0.24, 0.30, 0.36))
_GREENS = ((0.16, 0.28, 0.10), (0.20, 0.32, 0.12), (0.14, 0.24, 0.12), (0.22, 0.30, 0.14))

_RINGS = 12          # radial rings of the terrain
_CELLS = 96          # cells per side of the ground grid (synthgen.scene.model.build_ground)


class _Terrain:
    """Height of the terrain ring: flat (0) out to ``flat`` metres, then rising to hills at the rim."""

    def __init__(self, half: np.ndarray, radius: float, hills: tuple[float, float], rng: np.random.Generator,
                 flat: float = 0.0):
        self.half, self.radius = np.asarray(half, dtype=float), float(radius)
        self.flat = float(flat)
        self.lo, self.hi = float(hills[0]), float(hills[1])
        self.freq = np.array([2.0, 3.0, 5.0, 9.0])
        self.phase = rng.uniform(0, 2 * np.pi, 4)
        self.amp = np.array([1.0, 0.6, 0.35, 0.2])

    def inner_radius(self, theta: np.ndarray) -> np.ndarray:
        c, s = np.abs(np.cos(theta)), np.abs(np.sin(theta))
        with np.errstate(divide="ignore"):
            return np.minimum(np.where(c > 1e-9, self.half[0] / np.maximum(c, 1e-12), np.inf),
                              np.where(s > 1e-9, self.half[1] / np.maximum(s, 1e-12), np.inf))

    def rim(self, theta: np.ndarray) -> np.ndarray:
        wave = (np.sin(np.multiply.outer(theta, self.freq) + self.phase) * self.amp).sum(-1) / self.amp.sum()
        return self.lo + (self.hi - self.lo) * (0.5 + 0.5 * wave)

    def height(self, xy: np.ndarray) -> np.ndarray:
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        theta = np.arctan2(xy[:, 1], xy[:, 0])
        r = np.hypot(xy[:, 0], xy[:, 1])
        r0 = np.maximum(self.inner_radius(theta), self.flat)
        t = np.clip(np.log(np.maximum(r, r0) / r0) / np.log(self.radius / r0), 0.0, 1.0)
        return self.rim(theta) * t ** 1.8


def _border(half: np.ndarray, cells: int = _CELLS) -> np.ndarray:
    """The ground grid's border vertices, counter-clockwise from the south-west corner."""
    xs = np.linspace(-half[0], half[0], cells + 1)
    ys = np.linspace(-half[1], half[1], cells + 1)
    south = np.stack([xs[:-1], np.full(cells, -half[1])], 1)
    east = np.stack([np.full(cells, half[0]), ys[:-1]], 1)
    north = np.stack([xs[::-1][:-1], np.full(cells, half[1])], 1)
    west = np.stack([np.full(cells, -half[0]), ys[::-1][:-1]], 1)
    return np.concatenate([south, east, north, west])


def _colored(vertices: np.ndarray, faces: np.ndarray, rgb: np.ndarray) -> trimesh.Trimesh:
    mesh = trimesh.Trimesh(np.asarray(vertices, float), np.asarray(faces, np.int64), process=False)
    rgba = np.concatenate([np.clip(np.round(np.asarray(rgb, float) * 255), 0, 255),
                           np.full((len(vertices), 1), 255)], 1).astype(np.uint8)
    mesh.visual = trimesh.visual.ColorVisuals(mesh, vertex_colors=rgba)
    return mesh


def _terrain_mesh(terrain: _Terrain, material: str, rng: np.random.Generator) -> trimesh.Trimesh:
    inner = _border(terrain.half)
    n = len(inner)
    theta = np.arctan2(inner[:, 1], inner[:, 0])
    r0 = np.hypot(inner[:, 0], inner[:, 1])
    t = np.linspace(0.0, 1.0, _RINGS + 1)
    radii = r0[None, :] * (terrain.radius / r0[None, :]) ** t[:, None]          # (rings+1, n)
    radii[0] = r0
    xy = np.stack([radii * np.cos(theta)[None, :], radii * np.sin(theta)[None, :]], -1).reshape(-1, 2)
    xy[:n] = inner                      # exactly the ground grid's border: no seam
    z = terrain.height(xy)
    z[:n] = 0.0
    vertices = np.concatenate([xy, z[:, None]], 1)
    faces = []
    for k in range(_RINGS):
        a = k * n + np.arange(n)
        b = k * n + (np.arange(n) + 1) % n
        c, d = b + n, a + n
        faces.append(np.stack([a, b, c], 1))
        faces.append(np.stack([a, c, d], 1))
    faces = np.concatenate(faces)
    palette = np.asarray(_FIELDS.get(material, _FIELDS["grass"]), float)
    # a patchwork of fields: one colour per 150 x 110 m cell, a little noise per vertex
    cell = np.floor(xy / [150.0, 110.0]).astype(np.int64)
    pick = (cell[:, 0] * 73856093 ^ cell[:, 1] * 19349663 ^ int(rng.integers(1 << 30))) % len(palette)
    rgb = palette[pick] * rng.uniform(0.9, 1.1, (len(xy), 1))
    return _colored(vertices, faces, np.clip(rgb, 0, 1))


def _prism_box(cx: float, cy: float, w: float, d: float, z0: float, z1: float, yaw: float) -> np.ndarray:
    """The 8 corners of a yawed box (bottom 4 then top 4, counter-clockwise)."""
    c, s = math.cos(yaw), math.sin(yaw)
    local = np.array([[-w / 2, -d / 2], [w / 2, -d / 2], [w / 2, d / 2], [-w / 2, d / 2]])
    xy = local @ np.array([[c, s], [-s, c]]) + [cx, cy]
    return np.concatenate([np.c_[xy, np.full(4, z0)], np.c_[xy, np.full(4, z1)]])


#: Side faces of a box from :func:`_prism_box` (outward, counter-clockwise seen from outside).
_SIDES = np.array([[0, 1, 5], [0, 5, 4], [1, 2, 6], [1, 6, 5], [2, 3, 7], [2, 7, 6], [3, 0, 4], [3, 4, 7]])
_TOP = np.array([[4, 5, 6], [4, 6, 7]])


class _Collector:
    """Vertices and faces of one (semantic, material) group, with vertex colours."""

    def __init__(self) -> None:
        self.meshes: list[trimesh.Trimesh] = []

    def add(self, vertices: np.ndarray, faces: np.ndarray, rgb) -> None:
        rgb = np.broadcast_to(np.asarray(rgb, float), (len(vertices), 3))
        self.meshes.append(_colored(vertices, faces, rgb))

    def part(self, semantic: str, material: str) -> list[MeshPart]:
        return [MeshPart(concatenate(self.meshes), semantic, material)] if self.meshes else []


def _polar(rng: np.random.Generator, r_lo: float, r_hi: float, a_lo: float = 0.0, a_hi: float = 2 * np.pi):
    r = float(np.exp(rng.uniform(np.log(r_lo), np.log(r_hi))))
    a = float(rng.uniform(a_lo, a_hi))
    return r * math.cos(a), r * math.sin(a)


def _building(walls: _Collector, roofs: _Collector, glass: _Collector, terrain: _Terrain, x: float, y: float,
              w: float, d: float, h: float, yaw: float, rng: np.random.Generator, *, gable: bool,
              glazed: bool) -> None:
    base = float(terrain.height(np.array([[x, y]]))[0])
    # sink the base below the local slope so no gap shows under a wall
    z0 = base - 1.0 - 0.02 * max(w, d) * (1 + base / max(terrain.hi, 1.0))
    v = _prism_box(x, y, w, d, z0, base + h, yaw)
    wall_rgb = np.asarray(_GLASS[rng.integers(len(_GLASS))] if glazed else _WALLS[rng.integers(len(_WALLS))])
    (glass if glazed else walls).add(v, _SIDES, wall_rgb * rng.uniform(0.9, 1.1))
    roof_rgb = np.asarray(_ROOFS[rng.integers(len(_ROOFS))]) * rng.uniform(0.9, 1.1)
    if not gable:
        roofs.add(v, _TOP, roof_rgb)
        return
    ridge = 0.35 * min(w, d) + 1.0
    top = v[4:]
    c, s = math.cos(yaw), math.sin(yaw)
    along = np.array([c, s]) * (w / 2)
    centre = np.array([x, y])
    r0 = np.r_[centre - along, base + h + ridge]
    r1 = np.r_[centre + along, base + h + ridge]
    verts = np.concatenate([top, [r0, r1]])   # 0..3 eaves, 4, 5 ridge ends
    faces = np.array([[0, 1, 5], [0, 5, 4], [2, 3, 4], [2, 4, 5], [1, 2, 5], [3, 0, 4]])
    roofs.add(verts, faces, roof_rgb)


def _tree_line(foliage: _Collector, terrain: _Terrain, x: float, y: float, length: float, yaw: float,
               rng: np.random.Generator) -> None:
    """A hedgerow: a trapezoid prism along a line, crown height varying station by station."""
    stations = max(2, int(length // 25) + 1)
    u = np.linspace(-length / 2, length / 2, stations)
    c, s = math.cos(yaw), math.sin(yaw)
    along, side = np.array([c, s]), np.array([-s, c])
    centre = np.array([x, y]) + u[:, None] * along
    width = rng.uniform(7.0, 14.0)
    height = rng.uniform(10.0, 20.0) * rng.uniform(0.75, 1.15, stations)
    base = terrain.height(centre) - 1.5
    ring = []   # per station: bottom-left, top-left, top-right, bottom-right
    for k in range(stations):
        p = centre[k]
        ring += [np.r_[p - side * width / 2, base[k]], np.r_[p - side * width / 4, base[k] + height[k]],
                 np.r_[p + side * width / 4, base[k] + height[k]], np.r_[p + side * width / 2, base[k]]]
    verts = np.asarray(ring)
    faces = []
    for k in range(stations - 1):
        a, b = 4 * k, 4 * (k + 1)
        for j in range(3):
            faces += [[a + j, b + j, b + j + 1], [a + j, b + j + 1, a + j + 1]]
    last = 4 * (stations - 1)
    faces += [[0, 2, 1], [0, 3, 2], [last, last + 1, last + 2], [last, last + 2, last + 3]]
    green = np.asarray(_GREENS[rng.integers(len(_GREENS))])
    rgb = green * rng.uniform(0.85, 1.15, (len(verts), 1))
    foliage.add(verts, np.asarray(faces), np.clip(rgb, 0, 1))


def build_far_field(ground_size, rng: np.random.Generator, *, radius_m: float = 2500.0, terrain: str = "grass",
                    hills_m=(15.0, 60.0), tree_lines: int = 40, buildings: int = 30, town_buildings: int = 80,
                    town_azimuth_deg=(60.0, 120.0), town_distance_m=(700.0, 2000.0),
                    town_height_m=(8.0, 70.0)) -> list[MeshPart]:
    """The far field around a ground of ``ground_size`` ``[x, y]`` metres (centred on the origin).

    Parameters follow the preset's ``[far_field]`` table (:class:`synthgen.scene.schema.FarField`):
    ``radius_m`` the outer edge, ``terrain`` the ring's surface name, ``hills_m`` the range of
    the rim's height, counts of tree lines, scattered buildings and town buildings, and the town's
    azimuth sector (degrees CCW from +x), distance and height ranges.  Deterministic in ``rng``.

    Returns
    -------
    list of MeshPart
        One part per (semantic, material): the terrain (``ground``), tree lines
        (``vegetation``/``foliage``), walls (``building``/``facade``), glazed towers
        (``building``/``glass``) and roofs (``building``/``concrete``).
    """
    half = np.asarray(ground_size, dtype=float) / 2.0
    near = max(FAR_FIELD_MIN_DISTANCE, 1.5 * float(np.hypot(*half)))
    # flat out to the nearest far-field object: a low camera's view just below the horizon
    # lands beyond the ROI, not on a slope that starts at the ground's edge
    ring = _Terrain(half, radius_m, tuple(hills_m), rng, flat=near)
    parts = [MeshPart(_terrain_mesh(ring, terrain, rng), "ground", terrain)]
    far = 0.8 * radius_m
    foliage, walls, roofs, glass = _Collector(), _Collector(), _Collector(), _Collector()
    for _ in range(int(tree_lines)):
        # woods and hedgerows mostly within 1.5 km: they make the horizon of a level view
        length = float(rng.uniform(80.0, 450.0))
        x, y = _polar(rng, near + length / 2, max(min(far, 1500.0), near + length))
        _tree_line(foliage, ring, x, y, length, float(rng.uniform(0, np.pi)), rng)
    for _ in range(int(buildings)):
        x, y = _polar(rng, near, far)
        w, d = float(rng.uniform(8.0, 40.0)), float(rng.uniform(8.0, 22.0))
        _building(walls, roofs, glass, ring, x, y, w, d, float(rng.uniform(4.0, 12.0)), float(rng.uniform(0, np.pi)),
                  rng, gable=bool(rng.random() < 0.5), glazed=False)
    a0, a1 = np.radians(town_azimuth_deg)
    d0, d1 = max(float(town_distance_m[0]), near), min(float(town_distance_m[1]), far)
    h0, h1 = float(town_height_m[0]), float(town_height_m[1])
    mid = 0.5 * (a0 + a1)
    for _ in range(int(town_buildings) if d1 > d0 else 0):
        x, y = _polar(rng, d0, d1, a0, a1)
        # taller towards the middle of the sector: a skyline with a centre
        centrality = 1.0 - min(1.0, abs(((math.atan2(y, x) - mid + np.pi) % (2 * np.pi)) - np.pi) / max(0.5 * (a1 - a0), 1e-6))
        h = float(np.exp(rng.uniform(np.log(h0), np.log(h0 + (h1 - h0) * (0.25 + 0.75 * centrality)))))
        tower = h > h0 + 0.6 * (h1 - h0)
        w = float(rng.uniform(14.0, 45.0)) if not tower else float(rng.uniform(18.0, 30.0))
        d = float(rng.uniform(14.0, 40.0)) if not tower else w * float(rng.uniform(0.7, 1.2))
        yaw = float(math.atan2(y, x) + rng.normal(0, 0.2))
        _building(walls, roofs, glass, ring, x, y, w, d, h, yaw, rng, gable=False,
                  glazed=tower and bool(rng.random() < 0.6))
    parts += foliage.part("vegetation", "foliage") + walls.part("building", "facade")
    parts += glass.part("building", "glass") + roofs.part("building", "concrete")
    return parts
