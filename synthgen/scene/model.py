"""The renderer-independent scene model (pure numpy/trimesh; never imports bpy).

A :class:`Scene` is everything needed to render one sequence: the preset
(environment), the camera, the time of day and sun, and the people with their
state at every frame.  It round-trips through JSON (``scene.json``), and the
same JSON always builds the same triangles.

How a scene is drawn from a preset is :mod:`synthgen.scene.sampling`.
:func:`build_environment` and :func:`person_geometry` turn the model into
:class:`~synthgen.core.geometry.MeshPart` lists that every backend renders.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field

import numpy as np
import trimesh

from synthgen.assets import humans, props
from synthgen.core.camera import Camera
from synthgen.core.geometry import LightSpec, MeshPart, color_mesh, concatenate, merge_parts
from synthgen.core.polygons import points_in_polygon
from synthgen.core.timeofday import Site, period
from synthgen.scene.schema import Ground, Preset, preset_from_table
from synthgen.scene.weather import Weather

SCENE_VERSION = 1

#: sRGB base colours of the ground materials.
GROUND_COLORS = {
    "grass": (0.30, 0.42, 0.17),
    "asphalt": (0.22, 0.22, 0.23),
    "paving": (0.55, 0.52, 0.48),
    "dirt": (0.45, 0.36, 0.25),
    "wood": (0.52, 0.36, 0.22),
    "carpet": (0.46, 0.43, 0.39),
    "tiles": (0.78, 0.77, 0.74),
    "grass_worn": (0.40, 0.44, 0.22),
    "cobble": (0.47, 0.45, 0.42),
    "gravel": (0.58, 0.55, 0.50),
    "concrete": (0.62, 0.61, 0.58),
}


@dataclass
class PersonState:
    """One person at one frame.

    Attributes
    ----------
    position : (2,) float64
        World xy of the centre between the feet (on the ground, z = 0), metres.
    heading : float
        Facing direction, radians counter-clockwise from +x.
    pose : humans.Pose
        Body pose (stand / walk at a gait phase / arms raised).
    velocity : (2,) float64
        World xy velocity, metres per second.
    """

    position: np.ndarray
    heading: float
    pose: humans.Pose
    velocity: np.ndarray = field(default_factory=lambda: np.zeros(2))

    def to_dict(self) -> dict:
        return {"position": [float(x) for x in self.position], "heading": float(self.heading),
                "pose": self.pose.to_dict(), "velocity": [float(x) for x in self.velocity]}

    @classmethod
    def from_dict(cls, d: dict) -> "PersonState":
        return cls(np.asarray(d["position"], dtype=float), float(d["heading"]),
                   humans.Pose.from_dict(d["pose"]), np.asarray(d.get("velocity", [0, 0]), dtype=float))


@dataclass
class Person:
    """A person's identity and looks (constant over a sequence).

    Attributes
    ----------
    id : int
        Instance id, 1..65535, stable within the sequence.
    appearance : humans.Appearance
        Height, build, skin, hair, clothes, accessories.
    group : str
        ``"queue"``, ``"cluster"`` or ``"sparse"``: how the crowd placed them.
    body : dict or None
        ``None`` for the primitive people; for ``--people anny`` the body's parameters
        (``model``, ``gender``, ``age``, ``muscle``, ``weight``, ``height``, ``proportions``:
        anny's phenotype, which rebuilds the body exactly; ``years``; ``topology``, its
        level of detail; ``stature_m``, the height in metres it produces).
    """

    id: int
    appearance: humans.Appearance
    group: str = "sparse"
    body: dict | None = None

    @property
    def height(self) -> float:
        """Standing height in metres (soles to the top of the head)."""
        return float(self.body["stature_m"]) if self.body else float(self.appearance.height)


@dataclass
class Scene:
    """One sequence's scene.

    Attributes
    ----------
    preset : Preset
        The preset as loaded, with ``[[scatter]]`` already expanded into ``props``.
    seed : int
        Sequence seed (derived from the dataset seed and the sequence number).
    camera : Camera
        Static for the whole sequence.
    hour : float
        Local time of day in hours.
    sun_elevation, sun_azimuth : float
        Degrees; azimuth is a compass bearing (world +y is north, +x east).
    site : Site
        Where and when.
    people : list[Person]
        Everyone in the scene.
    frames : list[list[PersonState]]
        ``frames[f][i]`` is ``people[i]`` at frame ``f``.
    fps : float
        Frames per second.
    weather : Weather
        The sequence's weather (:mod:`synthgen.scene.weather`); changes only the image.
    build : int or None
        Under ``--views N`` (N > 1): the scene build this view belongs to (its views share
        ``seed``, the crowd, the hour and the weather; only ``camera`` differs).  None: the
        sequence is its own build (``--views 1``), and ``scene.json`` omits both fields.
    view : int
        The view of the build, 0-based (:mod:`synthgen.scene.views`).
    near_duplicate_of : int or None
        The earlier view of the build this camera nearly repeats, where no other could be drawn.
    """

    preset: Preset
    seed: int
    camera: Camera
    hour: float
    sun_elevation: float
    sun_azimuth: float
    site: Site
    people: list[Person]
    frames: list[list[PersonState]]
    fps: float = 10.0
    weather: Weather = field(default_factory=Weather)
    build: int | None = None
    view: int = 0
    near_duplicate_of: int | None = None
    #: Built geometry, cached by :func:`sample_scene` (not serialised; rebuilt from ``preset`` and ``seed``).
    environment: "Environment | None" = field(default=None, repr=False, compare=False)
    #: Rest shapes of ``--people anny`` bodies, built on first use by :func:`people_geometry`.
    bodies: object = field(default=None, repr=False, compare=False)

    def geometry(self) -> "Environment":
        """The static environment geometry (built on first use)."""
        if self.environment is None:
            self.environment = build_environment(self.preset, self.seed)
        return self.environment

    @property
    def camera_seed(self) -> int:
        """Seed of this view's camera effects: ``seed`` for view 0 (so ``--views 1`` keeps its
        effects), else one derived from (``seed``, view)."""
        return view_seed(self.seed, self.view)

    @property
    def period(self) -> str:
        """``day``, ``twilight`` or ``night`` from the sun's elevation."""
        return period(self.sun_elevation)

    def to_dict(self) -> dict:
        return {
            "scene_version": SCENE_VERSION,
            # the [people] age mix only matters to anny bodies: primitive scenes keep the scene.json they had
            "preset": {k: v for k, v in self.preset.to_dict().items()
                       if k != "people" or any(p.body for p in self.people)},
            "seed": self.seed, "camera": self.camera.to_dict(), "hour": self.hour,
            "sun": {"elevation": self.sun_elevation, "azimuth": self.sun_azimuth},
            "site": {"latitude": self.site.latitude, "longitude": self.site.longitude,
                     "date": self.site.date, "timezone": self.site.timezone},
            "fps": self.fps,
            # clear scenes keep the scene.json they had before weather existed
            **({"weather": self.weather.to_dict()} if self.weather != Weather() else {}),
            "people": [{"id": p.id, "group": p.group, "appearance": p.appearance.to_dict(),
                        **({"body": p.body} if p.body else {})} for p in self.people],
            "frames": [[s.to_dict() for s in states] for states in self.frames],
            **({"build": self.build, "view": self.view} if self.build is not None else {}),
            **({"near_duplicate_of": self.near_duplicate_of} if self.near_duplicate_of is not None else {}),
        }

    @classmethod
    def from_dict(cls, d: dict) -> "Scene":
        return cls(
            preset=preset_from_table(d["preset"], "scene.json"), seed=int(d["seed"]), camera=Camera.from_dict(d["camera"]),
            hour=float(d["hour"]), sun_elevation=float(d["sun"]["elevation"]),
            sun_azimuth=float(d["sun"]["azimuth"]), site=Site(**d["site"]),
            people=[Person(int(p["id"]), humans.Appearance.from_dict(p["appearance"]), p.get("group", "sparse"),
                           p.get("body")) for p in d["people"]],
            frames=[[PersonState.from_dict(s) for s in states] for states in d["frames"]],
            fps=float(d.get("fps", 10.0)), weather=Weather.from_dict(d.get("weather")),
            build=None if d.get("build") is None else int(d["build"]), view=int(d.get("view", 0)),
            near_duplicate_of=d.get("near_duplicate_of"),
        )

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=1)

    @classmethod
    def from_json(cls, text: str) -> "Scene":
        return cls.from_dict(json.loads(text))


def view_seed(seed: int, view: int) -> int:
    """Seed of view ``view`` of the build seeded ``seed`` (``seed`` itself for view 0)."""
    if int(view) == 0:
        return int(seed)
    return int(np.random.SeedSequence([int(seed), VIEW_STREAM, int(view)]).generate_state(1)[0])


#: The random stream of the extra views of a build: ``default_rng([seed, VIEW_STREAM, view])``.
VIEW_STREAM = 9


# --------------------------------------------------------------------------- geometry

@dataclass
class Environment:
    """Static geometry of a scene.

    Attributes
    ----------
    parts : list[MeshPart]
        Ground and props in world coordinates, merged per (semantic, material).
    lights : list[LightSpec]
        Artificial lights (lamp posts, stalls, stage).
    footprints : list[(K, 2) ndarray]
        Ground polygons that people must not stand in.
    corners : (C, 5) ndarray
        Building corners a ``corner`` camera can be mounted on: ``x, y`` (metres), the unit
        outward diagonal ``dx, dy`` and the building's wall height.
    walls : list[(K, 2) ndarray]
        The buildings' footprints (a camera must not look into a wall close by).
    """

    parts: list[MeshPart]
    lights: list[LightSpec]
    footprints: list[np.ndarray]
    corners: np.ndarray = field(default_factory=lambda: np.empty((0, 5)))
    walls: list[np.ndarray] = field(default_factory=list)


#: Prop kinds whose footprint corners carry ``corner`` cameras.
CORNER_KINDS = ("building",)


def build_environment(preset: Preset, seed: int) -> Environment:
    """Ground, every prop and the far field of an expanded preset, deterministic in ``seed``.

    The far field (``[far_field]``, :mod:`synthgen.assets.props.farfield`) draws from its own
    stream (``[seed, 6]``), so adding it changes nothing else.
    """
    rng = np.random.default_rng([seed, 2])
    parts = build_ground(preset.ground, rng)
    lights: list[LightSpec] = []
    footprints: list[np.ndarray] = []
    corners: list[list[float]] = []
    walls: list[np.ndarray] = []
    for i, spec in enumerate(preset.props):
        geometry = props.build_prop(spec, np.random.default_rng([seed, 3, i]),
                                    where=f"preset {preset.name}: props[{i}]")
        parts.extend(geometry.parts)
        lights.extend(geometry.lights)
        footprints.extend(geometry.footprints)
        if spec.get("kind") in CORNER_KINDS and geometry.footprints:
            fp = np.asarray(geometry.footprints[0], dtype=float)
            walls.append(fp)
            centre = fp.mean(axis=0)
            wall = float(spec["size"][2]) if "size" in spec else geometry.height - 1.5
            for corner in fp:
                out = (corner - centre) / max(float(np.hypot(*(corner - centre))), 1e-9)
                corners.append([*corner, *out, wall])
    far = preset.far_field
    if far is not None:
        parts.extend(props.build_far_field(
            preset.ground.size, np.random.default_rng([seed, 6]),
            radius_m=far.radius_m, terrain=far.terrain, hills_m=far.hills_m, tree_lines=far.tree_lines,
            buildings=far.buildings, town_buildings=far.town_buildings, town_azimuth_deg=far.town_azimuth_deg,
            town_distance_m=far.town_distance_m, town_height_m=far.town_height_m))
    return Environment(merge_parts(parts), lights, footprints,
                       np.asarray(corners, dtype=float).reshape(-1, 5), walls)


#: Metres: ground path patches lie this far above the ground, each later one PATCH_STEP higher.
PATCH_LIFT = 0.01
PATCH_STEP = 0.001


def build_ground(ground: Ground, rng: np.random.Generator, cells: int = 96) -> list[MeshPart]:
    """A flat ground grid at z = 0 with vertex-colour variation, plus path patches.

    Path patches lie 1 cm above the ground so they never z-fight with it, and each later patch
    1 mm above the one before, so where patches overlap (a lawn bed on a paved square, a path
    crossing another) the later one is seen, as it is in the vertex colours.
    """
    size = np.asarray(ground.size, dtype=float)
    base = ground.material
    xs = np.linspace(-size[0] / 2, size[0] / 2, cells + 1)
    ys = np.linspace(-size[1] / 2, size[1] / 2, cells + 1)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    vertices = np.stack([gx.ravel(), gy.ravel(), np.zeros(gx.size)], axis=1)
    idx = np.arange((cells + 1) ** 2).reshape(cells + 1, cells + 1)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    faces = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    colors = _ground_colors(vertices[:, :2], base, rng)
    for patch in ground.paths:
        poly = np.asarray(patch.polygon, dtype=float)
        inside = points_in_polygon(vertices[:, :2], poly)
        colors[inside] = _ground_colors(vertices[inside, :2], patch.material, rng)
    mesh = trimesh.Trimesh(vertices, faces, process=False)
    rgba = np.concatenate([np.clip(np.round(colors * 255), 0, 255), np.full((len(colors), 1), 255)], 1)
    mesh.visual = trimesh.visual.ColorVisuals(mesh, vertex_colors=rgba.astype(np.uint8))
    # the part's material is the surface name, so the Cycles backend can texture it
    parts = [MeshPart(mesh, "ground", base)]
    for order, patch in enumerate(ground.paths):
        poly = np.asarray(patch.polygon, dtype=float)
        patch_mesh = _polygon_mesh(poly, PATCH_LIFT + PATCH_STEP * order)
        if patch_mesh is not None:
            rgb = _ground_colors(np.asarray(patch_mesh.vertices)[:, :2], patch.material, rng)
            color_mesh(patch_mesh, (0, 0, 0))
            patch_mesh.visual.vertex_colors = np.concatenate(
                [np.clip(np.round(rgb * 255), 0, 255), np.full((len(rgb), 1), 255)], 1).astype(np.uint8)
            parts.append(MeshPart(patch_mesh, "ground", patch.material))
    return parts


def _ground_colors(xy: np.ndarray, material: str, rng: np.random.Generator) -> np.ndarray:
    """(N, 3) sRGB ground colours: the material's base with smooth low-frequency variation."""
    base = np.asarray(GROUND_COLORS.get(material, GROUND_COLORS["grass"]), dtype=float)
    phase = rng.uniform(0, 2 * np.pi, size=4)
    wave = (np.sin(xy[:, 0] * 0.21 + phase[0]) * np.cos(xy[:, 1] * 0.17 + phase[1])
            + 0.5 * np.sin(xy[:, 0] * 0.57 + xy[:, 1] * 0.43 + phase[2]))
    jitter = rng.normal(0, 0.06, size=(len(xy), 1))
    if material == "grass_worn":
        # mown stripes 3 m wide, coarse enough for the vertex grid (and the raster backend, which
        # shades vertex colours only), so a mown lawn stays striped into the distance
        along = xy[:, 0] * np.cos(phase[3]) + xy[:, 1] * np.sin(phase[3])
        wave = wave + 0.25 * np.sign(np.sin(along * np.pi / 3.0))
    return np.clip(base[None, :] * (1.0 + 0.22 * wave[:, None] + jitter), 0, 1)


def _polygon_mesh(poly: np.ndarray, z: float) -> trimesh.Trimesh | None:
    """Fan-triangulate a simple polygon (ear clipping) at height ``z``."""
    poly = np.asarray(poly, dtype=float)
    if len(poly) < 3:
        return None
    x, y = poly.T
    if np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)) < 0:
        poly = poly[::-1]
    index = list(range(len(poly)))
    tris = []
    guard = 0
    while len(index) > 3 and guard < 10000:
        guard += 1
        for k in range(len(index)):
            i0, i1, i2 = index[k - 1], index[k], index[(k + 1) % len(index)]
            a, b, c = poly[i0], poly[i1], poly[i2]
            if (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]) <= 1e-12:
                continue
            others = [poly[j] for j in index if j not in (i0, i1, i2)]
            if others and points_in_polygon(np.array(others), np.array([a, b, c])).any():
                continue
            tris.append((i0, i1, i2))
            index.pop(k)
            break
        else:
            break
    if len(index) == 3:
        tris.append(tuple(index))
    vertices = np.concatenate([poly, np.full((len(poly), 1), z)], axis=1)
    return trimesh.Trimesh(vertices, np.asarray(tris, dtype=np.int64), process=False)


@dataclass
class PersonGeometry:
    """One posed person as a single mesh (what a backend turns into one object).

    Attributes
    ----------
    id : int
        Instance id.
    vertices : (V, 3) float64
        World metres.  Topology (faces, colours, materials) depends only on the
        appearance, so animating a person only rewrites this array.
    faces : (F, 3) int64
    colors : (V, 4) uint8
        sRGB vertex colours.
    face_materials : (F,) int64
        Index into ``materials``.
    materials : list[str]
        Material names of this mesh.
    joints : dict[str, (3,) ndarray]
        World joint positions.
    body_model : str
        ``"primitive"`` or ``"anny"`` (whose joints add the COCO keypoints, and whose
        annotations add self-occlusion and ``bbox_amodal``).
    """

    id: int
    vertices: np.ndarray
    faces: np.ndarray
    colors: np.ndarray
    face_materials: np.ndarray
    materials: list[str]
    joints: dict[str, np.ndarray]
    body_model: str = "primitive"

    @property
    def mesh(self) -> trimesh.Trimesh:
        mesh = trimesh.Trimesh(self.vertices, self.faces, process=False)
        mesh.visual = trimesh.visual.ColorVisuals(mesh, vertex_colors=self.colors)
        return mesh


def person_geometry(person: Person, state: PersonState) -> PersonGeometry:
    """Posed world-space mesh of ``person`` in ``state`` (for a whole crowd prefer :func:`people_geometry`)."""
    if person.body:
        # anny bodies are posed per crowd, with per-scene variation and cached rest shapes
        raise ValueError(f"person {person.id} has a {person.body.get('model')} body: pose it with "
                         f"people_geometry(scene, frame)")
    local = humans.build_person(person.appearance, state.pose)
    world = humans.person_to_world(local, state.position, state.heading)
    materials: list[str] = []
    face_materials = []
    for part in world.parts:
        if part.material not in materials:
            materials.append(part.material)
        face_materials.append(np.full(len(part.mesh.faces), materials.index(part.material), dtype=np.int64))
    merged = concatenate([p.mesh for p in world.parts])
    return PersonGeometry(person.id, np.asarray(merged.vertices), np.asarray(merged.faces),
                          np.asarray(merged.visual.vertex_colors, dtype=np.uint8),
                          np.concatenate(face_materials), materials, world.joints)


def people_geometry(scene: Scene, frame: int) -> list[PersonGeometry]:
    """Every person of ``scene`` posed at ``frame``, in ``scene.people`` order.

    Primitive people are built one by one (:func:`person_geometry`); anny bodies are
    built once per scene (rest shapes, clothing; cached in ``scene.bodies``) and posed
    together in one batched rig pass per level of detail.
    """
    states = scene.frames[frame]
    skinned = [i for i, p in enumerate(scene.people) if p.body]
    out: list = [None] * len(scene.people)
    if skinned:
        from synthgen.assets.bodies.anny_crowd import AnnyCrowd

        if scene.bodies is None:
            scene.bodies = AnnyCrowd([scene.people[i].body for i in skinned],
                                     [scene.people[i].appearance for i in skinned],
                                     seeds=[scene.seed * 65536 + scene.people[i].id for i in skinned])
        crowd = scene.bodies
        posed = crowd.pose([states[i].pose for i in skinned], np.array([states[i].position for i in skinned]),
                           np.array([states[i].heading for i in skinned]))
        for k, i in enumerate(skinned):
            fixed = crowd.people[k]
            out[i] = PersonGeometry(scene.people[i].id, posed[k][0], fixed.faces, fixed.colors,
                                    fixed.face_materials, crowd.materials, posed[k][1], "anny")
    for i, p in enumerate(scene.people):
        if out[i] is None:
            out[i] = person_geometry(p, states[i])
    return out
