"""Procedural Cycles materials and the weather's sky: the node library of the Cycles backend.

Every material is one Principled BSDF whose inputs are driven by a few cheap
procedural textures (at most three noise octaves, a Voronoi or brick texture,
arithmetic), so a surface costs little more than a flat one.  Conventions:

* **Colour starts from the vertex colours** (attribute ``Col``): a texture only
  multiplies, mixes or tints them, so the raster backend (which only reads
  colours) and every label pass stay independent of the shading.
* **Metres**: textures read object coordinates, which are world metres for
  static parts (their objects have the identity transform).  Walls use planar
  coordinates ``(u, z)`` along the wall (``u`` = position along the horizontal
  tangent of the true normal), horizontal faces ``(x, y)``.
* **Per sequence**: :class:`MaterialLibrary` draws each look's colour shift,
  scales, pattern offset, wear and road-marking layout from the scene seed
  (its own stream per look), so the same seed gives the same images.
* **Weather** (:class:`synthgen.scene.weather.Weather`): ``wetness`` darkens the
  albedo of static surfaces and lowers their roughness; ``puddles`` masks the
  ground with standing water (near-mirror, flat normal, dark albedo).  Shading
  only: no displacement (materials keep Blender's ``BUMP`` method and nothing
  is linked to the displacement output), no transparency, so depth, instance
  and semantic passes never change.

:func:`surface_look` resolves a part's (semantic class, material) pair to the
look it gets, so older props with generic names are textured too (a building's
``matte`` walls get plaster, its ``glossy`` windows glass, a tent's ``fabric``
canvas, a stage's ``matte`` deck wood).  :func:`build_sky` builds the world:
Blender's physical sky with procedural clouds and the night sky.
"""

from __future__ import annotations

import numpy as np

import bpy

from synthgen.core.materials import GENERIC_MATERIALS, SURFACE_MATERIALS
from synthgen.scene.weather import Weather

# Principled BSDF parameters per generic material name (colour always comes from vertex colours).
GENERIC_PARAMS = {
    "matte": {"Roughness": 0.8},
    "glossy": {"Roughness": 0.25},
    "metal": {"Roughness": 0.35, "Metallic": 0.85},
    "fabric": {"Roughness": 0.92},
    "skin": {"Roughness": 0.5},
    "foliage": {"Roughness": 0.75},
    "emissive": {"Roughness": 0.5},
    "ground": {"Roughness": 0.95},
}

#: (semantic class, generic material) -> surface look, for props that use generic names.
SEMANTIC_LOOKS: dict[tuple[str, str], str] = {
    ("building", "matte"): "plaster",   # walls of buildings that model their windows as geometry
    ("building", "glossy"): "glass",
    ("tent", "fabric"): "canvas",
    ("stage", "matte"): "wood",
}

#: Looks that are not material names: a facade wall without the window grid.
EXTRA_LOOKS: tuple[str, ...] = ("plaster",)

#: Ground looks (patterns on x, y).
GROUND_LOOKS: frozenset[str] = frozenset({"asphalt", "paving", "cobble", "grass", "grass_worn", "gravel", "dirt",
                                          "concrete", "ground"})
#: Ground looks that hold puddles (not lawns: water soaks in).
PUDDLE_LOOKS: frozenset[str] = GROUND_LOOKS - {"grass"}
#: Looks that stay dry (indoor floors, glass already reflects).
DRY_LOOKS: frozenset[str] = frozenset({"carpet", "tiles", "skin", "emissive"})


def surface_look(semantic: str, material: str) -> str:
    """The look a static part gets: its surface name, or one resolved from its class (above)."""
    if material in SURFACE_MATERIALS:
        return material
    return SEMANTIC_LOOKS.get((semantic, material), material if material in GENERIC_MATERIALS else "matte")


class _Graph:
    """Small helpers over one node tree: every method returns an output socket.

    Inputs may be sockets or constants (floats, or 3-tuples for colours and vectors).
    """

    def __init__(self, tree) -> None:
        self.nodes, self.links = tree.nodes, tree.links
        self.dims = "3D"   # noise dimensions when not given: 2D on ground looks (half the cost)

    def _set(self, socket, value) -> None:
        if hasattr(value, "is_linked") or hasattr(value, "links"):   # a socket
            self.links.new(value, socket)
        elif socket.type == "RGBA":
            v = tuple(float(x) for x in np.broadcast_to(np.asarray(value, dtype=float), (3,)))
            socket.default_value = (*v, 1.0)
        elif socket.type == "VECTOR":
            socket.default_value = tuple(float(x) for x in np.broadcast_to(np.asarray(value, dtype=float), (3,)))
        else:
            socket.default_value = float(value)

    def node(self, kind: str, inputs: dict | None = None, **props):
        n = self.nodes.new(kind)
        for key, value in props.items():
            setattr(n, key, value)
        for key, value in (inputs or {}).items():
            self._set(n.inputs[key], value)
        return n

    def math(self, op: str, a, b=0.0, c=None):
        """``op`` of ``a``, ``b`` (and ``c``: ``MULTIPLY_ADD`` is ``a * b + c``)."""
        n = self.node("ShaderNodeMath", operation=op)
        self._set(n.inputs[0], a)
        self._set(n.inputs[1], b)
        if c is not None:
            self._set(n.inputs[2], c)
        return n.outputs[0]

    def vmath(self, op: str, a, b=(0.0, 0.0, 0.0), out: int = 0):
        n = self.node("ShaderNodeVectorMath", operation=op)
        self._set(n.inputs[0], a)
        self._set(n.inputs[1], b)
        return n.outputs[out]

    def ramp(self, value, lo: float, hi: float, to_lo=0.0, to_hi=1.0, smooth: bool = False):
        """``value`` mapped from [lo, hi] to [to_lo, to_hi], clamped."""
        n = self.node("ShaderNodeMapRange", {"From Min": lo, "From Max": hi}, clamp=True,
                      interpolation_type="SMOOTHSTEP" if smooth else "LINEAR")
        self._set(n.inputs["Value"], value)
        self._set(n.inputs["To Min"], to_lo)
        self._set(n.inputs["To Max"], to_hi)
        return n.outputs["Result"]

    def noise(self, vector, scale: float, detail: float = 1.0, roughness: float = 0.5, dims: str | None = None):
        n = self.node("ShaderNodeTexNoise", {"Scale": scale, "Detail": detail, "Roughness": roughness},
                      noise_dimensions=dims or self.dims)
        self._set(n.inputs["Vector"], vector)
        return n.outputs[0]

    def voronoi(self, vector, scale: float, feature: str = "F1", output: int = 0):
        n = self.node("ShaderNodeTexVoronoi", {"Scale": scale}, feature=feature, voronoi_dimensions="2D")
        self._set(n.inputs["Vector"], vector)
        return n.outputs[output]

    def white(self, vector):
        n = self.node("ShaderNodeTexWhiteNoise", noise_dimensions="3D")
        self._set(n.inputs["Vector"], vector)
        return n.outputs["Value"], n.outputs["Color"]

    def brick(self, vector, c1, c2, mortar, width: float, row: float, mortar_size: float, offset: float = 0.5,
              bias: float = 0.0):
        n = self.node("ShaderNodeTexBrick", {"Scale": 1.0, "Mortar Size": mortar_size, "Mortar Smooth": 0.2,
                                             "Bias": bias, "Brick Width": width, "Row Height": row}, offset=offset)
        for key, value in (("Vector", vector), ("Color1", c1), ("Color2", c2), ("Mortar", mortar)):
            self._set(n.inputs[key], value)
        return n.outputs["Color"], n.outputs["Factor"]

    def mix(self, factor, a, b, blend: str = "MIX", kind: str = "RGBA"):
        """RGBA (or FLOAT / VECTOR) mix of ``a`` and ``b`` by ``factor``."""
        n = self.node("ShaderNodeMix", data_type=kind)
        if kind == "RGBA":
            n.blend_type = blend
        slots = {"RGBA": (6, 7, 2), "FLOAT": (2, 3, 0), "VECTOR": (4, 5, 1)}[kind]
        self._set(n.inputs[0], factor)
        self._set(n.inputs[slots[0]], a)
        self._set(n.inputs[slots[1]], b)
        return n.outputs[slots[2]]

    def scale_color(self, color, factor):
        """``color * factor`` (factor a float socket or constant, or an RGB tint)."""
        if isinstance(factor, (tuple, list, np.ndarray)):
            return self.mix(1.0, color, tuple(factor), "MULTIPLY")
        n = self.node("ShaderNodeVectorMath", operation="SCALE")
        self._set(n.inputs[0], color)
        self._set(n.inputs["Scale"], factor)
        return n.outputs[0]

    def xyz(self, vector):
        n = self.node("ShaderNodeSeparateXYZ")
        self._set(n.inputs[0], vector)
        return n.outputs[0], n.outputs[1], n.outputs[2]

    def combine(self, x, y, z=0.0):
        n = self.node("ShaderNodeCombineXYZ")
        for k, value in enumerate((x, y, z)):
            self._set(n.inputs[k], value)
        return n.outputs[0]

    def band(self, value, period: float, width: float, phase: float = 0.0):
        """1 within ``width / 2`` of ``phase + k * period`` (lines every ``period``), else 0."""
        t = self.math("MULTIPLY_ADD", value, 1.0 / period, 0.5 - phase / period)
        f = self.math("SUBTRACT", self.math("FRACT", t), 0.5)
        return self.math("LESS_THAN", self.math("ABSOLUTE", f), 0.5 * width / period)


class _Look:
    """What a look's builder produces: the Principled inputs before weather."""

    def __init__(self, base, roughness=0.8, metallic=0.0, height=None, bump: float = 0.2,
                 emission=None, emission_strength: float = 0.0, specular=None, sheen: float = 0.0) -> None:
        self.base, self.roughness, self.metallic = base, roughness, metallic
        self.height, self.bump = height, bump
        self.emission, self.emission_strength = emission, emission_strength
        self.specular, self.sheen = specular, sheen


def _tint(rng: np.random.Generator, sigma: float = 0.06) -> tuple[float, float, float]:
    """A per-sequence colour shift: brightness and a slight hue change, as an RGB multiplier."""
    gain = float(rng.uniform(0.88, 1.12))
    return tuple(float(np.clip(gain * (1.0 + rng.normal(0.0, sigma)), 0.6, 1.5)) for _ in range(3))


class MaterialLibrary:
    """The materials of one sequence, built on first use and shared by parts with the same look.

    Parameters
    ----------
    seed : int
        The scene seed: every look's randomisation comes from ``[seed, 97, look index]``.
    period : str
        ``day``, ``dusk``... (emission is stronger after dark, windows light up at night).
    weather : Weather
        Wetness and puddles of static surfaces.
    textured : bool
        False builds every look as the plain generic material (the measured baseline).
    """

    LOOKS: tuple[str, ...] = tuple(GENERIC_MATERIALS) + tuple(SURFACE_MATERIALS) + EXTRA_LOOKS

    def __init__(self, seed: int, period: str, weather: Weather | None = None, textured: bool = True) -> None:
        self.seed, self.period = int(seed), period
        self.weather = weather if weather is not None else Weather()
        self.textured = textured
        self._cache: dict[tuple[str, bool], object] = {}

    @property
    def night(self) -> bool:
        return self.period != "day"

    def get(self, look: str, static: bool = True):
        """The material of ``look`` (a name of :attr:`LOOKS`; unknown names get ``matte``).

        ``static`` surfaces get the weather's wetness (and, for ground looks, puddles);
        people (``static=False``) stay dry.
        """
        if look not in self.LOOKS:
            look = "matte"
        if not self.textured and look not in GENERIC_PARAMS:
            look = "ground" if look in GROUND_LOOKS else "matte"
        key = (look, static)
        if key not in self._cache:
            self._cache[key] = self._build(look, static)
        return self._cache[key]

    def _build(self, look: str, static: bool):
        mat = bpy.data.materials.new(f"{look}{'' if static else '_dry'}")
        g = _Graph(mat.node_tree)
        bsdf = g.nodes.get("Principled BSDF")
        color = g.node("ShaderNodeVertexColor", layer_name="Col").outputs["Color"]
        rng = np.random.default_rng([self.seed & 0xFFFFFFFF, 97, self.LOOKS.index(look)])
        coords = g.node("ShaderNodeTexCoord").outputs["Object"]
        builder = getattr(self, f"_look_{look}", None) if self.textured else None
        if builder is None:
            result = self._generic(g, look, color, coords)
        else:
            # a per-sequence offset of every pattern (sub-kilometre: float32 noise stays exact enough)
            offset = tuple(float(x) for x in rng.uniform(-300.0, 300.0, 3))
            if look in GROUND_LOOKS or look in ("carpet", "tiles"):
                vector = g.vmath("ADD", coords, (offset[0], offset[1], 0.0))
                planar = vector
                g.dims = "2D"
            else:
                vector = g.vmath("ADD", coords, offset)
                planar = self._planar(g, coords, offset)
            result = builder(g, color, vector, planar, rng)
        wet = static and self.weather.wetness > 0 and look not in DRY_LOOKS
        puddles = static and self.weather.puddles > 0 and look in PUDDLE_LOOKS
        self._finish(g, bsdf, result, wet, puddles, coords)
        if builder is not None:
            self._diffuse_shortcut(g, bsdf, color, wet)
        return mat

    def _diffuse_shortcut(self, g: _Graph, bsdf, color, wet: bool) -> None:
        """Diffuse bounces see a plain version (vertex colour, constant roughness): a texture's
        detail is invisible in indirect light, and Cycles skips the textured branch for them,
        so a textured surface costs texture evaluation only where the camera or a reflection
        sees it."""
        plain = g.node("ShaderNodeBsdfPrincipled")
        w = float(self.weather.wetness) if wet else 0.0
        g._set(plain.inputs["Base Color"], g.scale_color(color, 1.0 - 0.45 * w) if w > 0 else color)
        plain.inputs["Roughness"].default_value = 0.8
        metallic = bsdf.inputs["Metallic"]
        plain.inputs["Metallic"].default_value = 0.0 if metallic.is_linked else metallic.default_value
        path = g.node("ShaderNodeLightPath")
        mix = g.node("ShaderNodeMixShader")
        g.links.new(path.outputs["Is Diffuse Ray"], mix.inputs[0])
        g.links.new(bsdf.outputs[0], mix.inputs[1])
        g.links.new(plain.outputs[0], mix.inputs[2])
        g.links.new(mix.outputs[0], g.nodes.get("Material Output").inputs["Surface"])

    # ------------------------------------------------------------------ shared pieces

    @staticmethod
    def _planar(g: _Graph, coords, offset):
        """(u, z, 0) along vertical faces, (x, y, 0) on horizontal ones, in metres."""
        geometry = g.node("ShaderNodeNewGeometry")
        normal = geometry.outputs["True Normal"]
        tangent = g.vmath("NORMALIZE", g.vmath("CROSS_PRODUCT", (0.0, 0.0, 1.0), normal))
        u = g.vmath("DOT_PRODUCT", coords, tangent, out=1)
        x, y, z = g.xyz(coords)
        _, _, nz = g.xyz(normal)
        vertical = g.math("LESS_THAN", g.math("ABSOLUTE", nz), 0.7)
        wall = g.combine(g.math("ADD", u, offset[0]), z)
        flat = g.combine(g.math("ADD", x, offset[0]), g.math("ADD", y, offset[1]))
        return g.mix(vertical, flat, wall, kind="VECTOR")

    def _generic(self, g: _Graph, look: str, color, coords) -> _Look:
        """The plain generic materials (vertex colour, Principled parameters; noise on ground/foliage)."""
        params = GENERIC_PARAMS.get(look, GENERIC_PARAMS["matte"])
        base, height = color, None
        if look in ("ground", "foliage"):
            tone = g.ramp(g.noise(coords, 0.12 if look == "ground" else 0.8, 3.0, 0.6), 0.0, 1.0, 0.55, 1.3)
            base = g.mix(1.0, color, g.combine(tone, tone, tone), "MULTIPLY")
            height = g.noise(coords, 6.0, 1.0)
        result = _Look(base, params["Roughness"], params.get("Metallic", 0.0), height, 0.3)
        if look == "emissive":
            result.emission = color
            result.emission_strength = 6.0 if self.night else 1.5
        return result

    def _finish(self, g: _Graph, bsdf, look: _Look, wet: bool, puddles: bool, coords) -> None:
        """Weather on top of the look, then the Principled inputs."""
        base, rough, normal = look.base, look.roughness, None
        if look.height is not None:
            bump = g.node("ShaderNodeBump", {"Strength": look.bump, "Distance": 0.02})
            g._set(bump.inputs["Height"], look.height)
            normal = bump.outputs["Normal"]
        w = float(self.weather.wetness) if wet else 0.0
        if w > 0:
            # wet surfaces: water fills the pores (darker albedo) and smooths the surface
            base = g.scale_color(base, 1.0 - 0.45 * w)
            rough = g.math("MULTIPLY_ADD", rough, 1.0 - 0.7 * w, 0.05 * w)
        if puddles:
            # standing water where low-frequency noise is high: dark, mirror-like, flat
            p = float(self.weather.puddles)
            threshold = 0.5 + 0.12 * float(np.sqrt(2.0) * _erfinv(1.0 - 2.0 * p))
            mask = g.ramp(g.noise(coords, 0.22, 1.0, 0.5, dims="2D"), threshold - 0.015, threshold + 0.015)
            base = g.mix(mask, base, g.scale_color(base, 0.35))
            rough = g.mix(mask, rough, 0.02, kind="FLOAT")
            if normal is not None:
                flat = g.node("ShaderNodeNewGeometry").outputs["Normal"]
                normal = g.mix(mask, normal, flat, kind="VECTOR")
        g._set(bsdf.inputs["Base Color"], base)
        g._set(bsdf.inputs["Roughness"], rough)
        g._set(bsdf.inputs["Metallic"], look.metallic)
        if normal is not None:
            g.links.new(normal, bsdf.inputs["Normal"])
        if look.specular is not None:
            g._set(bsdf.inputs["Specular IOR Level"], look.specular)
        if look.sheen:
            bsdf.inputs["Sheen Weight"].default_value = look.sheen
        if look.emission is not None and look.emission_strength:
            g._set(bsdf.inputs["Emission Color"], look.emission)
            bsdf.inputs["Emission Strength"].default_value = look.emission_strength

    @staticmethod
    def _tone(g: _Graph, vector, scale: float, lo: float, hi: float, detail: float = 1.0):
        """A grey multiplier in [lo, hi] from noise (patchy variation)."""
        return g.ramp(g.noise(vector, scale, detail), 0.3, 0.7, lo, hi)

    # ------------------------------------------------------------------ ground looks

    def _look_asphalt(self, g, color, vector, planar, rng) -> _Look:
        wear = float(rng.uniform(0.2, 1.0))
        tone = self._tone(g, vector, float(rng.uniform(0.05, 0.1)), 0.8, 1.15, 1.0)
        speckle = g.ramp(g.noise(vector, 40.0, 0.0), 0.3, 0.7, 0.85, 1.15)   # aggregate
        patch_mask = g.ramp(g.noise(vector, float(rng.uniform(0.04, 0.08)), 1.0), 0.62, 0.64)
        patch = g.math("MULTIPLY_ADD", patch_mask, -0.3 * wear, 1.0)       # darker repairs
        edge = g.voronoi(vector, float(rng.uniform(0.25, 0.5)), "DISTANCE_TO_EDGE")
        crack = g.math("MULTIPLY", g.ramp(edge, 0.0, 0.02, 1.0, 0.0),
                       g.ramp(g.noise(vector, 0.7, 0.0), 0.55 - 0.1 * wear, 0.6 - 0.1 * wear))
        factor = g.math("MULTIPLY", g.math("MULTIPLY", tone, speckle),
                        g.math("MULTIPLY", patch, g.math("MULTIPLY_ADD", crack, -0.6, 1.0)))
        base = g.scale_color(g.scale_color(color, factor), _tint(rng))
        # painted markings: dashed lane lines (and a solid pair) along a per-sequence direction
        angle = float(rng.choice([0.0, 0.5 * np.pi]) + rng.normal(0.0, 0.05))
        road = g.node("ShaderNodeMapping", {"Rotation": (0.0, 0.0, angle)})
        g._set(road.inputs["Vector"], vector)
        x, y, _ = g.xyz(road.outputs[0])
        spacing = float(rng.uniform(3.2, 12.0))
        width = float(rng.uniform(0.10, 0.15))
        lines = g.band(y, spacing, width, float(rng.uniform(0, spacing)))
        dash = g.math("LESS_THAN", g.math("FRACT", g.math("MULTIPLY", x, 1.0 / float(rng.uniform(3.0, 9.0)))),
                      float(rng.uniform(0.35, 0.6)))
        solid = g.band(y, spacing * 4.0, width * 1.2, float(rng.uniform(0, spacing * 4.0)))
        worn = g.ramp(g.noise(vector, 2.5, 0.0), 0.25 + 0.2 * wear, 0.45 + 0.2 * wear)
        marking = g.math("MULTIPLY", g.math("MAXIMUM", g.math("MULTIPLY", lines, dash), solid), worn)
        paint = (0.85, 0.85, 0.8) if rng.random() < 0.7 else (0.85, 0.68, 0.15)
        base = g.mix(marking, base, paint)
        rough = g.math("MULTIPLY_ADD", marking, -0.3, 0.9)
        return _Look(base, rough, height=speckle, bump=0.15)   # cracks only darken: a bump would evaluate them thrice

    def _look_paving(self, g, color, vector, planar, rng) -> _Look:
        width = float(rng.uniform(0.2, 0.4))
        c2 = g.scale_color(color, _tint(rng, 0.08))
        mortar = g.scale_color(color, 0.55)
        col, fac = g.brick(planar, color, c2, mortar, width, width * float(rng.uniform(0.5, 1.0)),
                           float(rng.uniform(0.006, 0.012)), offset=float(rng.choice([0.5, 0.33])), bias=0.0)
        base = g.scale_color(col, self._tone(g, vector, 0.15, 0.8, 1.1))
        return _Look(base, 0.8, height=g.math("SUBTRACT", 1.0, fac), bump=0.4)

    def _look_cobble(self, g, color, vector, planar, rng) -> _Look:
        scale = 1.0 / float(rng.uniform(0.09, 0.15))
        cell = g.voronoi(planar, scale, "F1", output=1)            # per-stone colour
        edge = g.voronoi(planar, scale, "DISTANCE_TO_EDGE")
        stone, _, _ = g.xyz(cell)
        joint = g.ramp(edge, 0.0, 0.03 * 10.0 / scale, 0.45, 1.0, smooth=True)
        factor = g.math("MULTIPLY", joint, g.ramp(stone, 0.0, 1.0, 0.75, 1.2))
        base = g.scale_color(g.scale_color(color, factor), _tint(rng))
        return _Look(base, 0.75, height=g.ramp(edge, 0.0, 0.3 * 10.0 / scale, 0.0, 1.0, smooth=True), bump=0.5)

    def _look_grass(self, g, color, vector, planar, rng, worn: bool = False) -> _Look:
        tone = g.math("MULTIPLY", self._tone(g, vector, float(rng.uniform(0.1, 0.2)), 0.75, 1.2, 1.0),
                      g.ramp(g.noise(vector, 3.0, 0.0), 0.3, 0.7, 0.85, 1.15))   # patches and clumps
        base = g.scale_color(g.scale_color(color, tone), _tint(rng, 0.04))
        dry = g.ramp(g.noise(vector, float(rng.uniform(0.05, 0.12)), 0.0), 0.55, 0.7)
        base = g.mix(g.math("MULTIPLY", dry, 0.6), base, g.scale_color(base, (1.25, 1.1, 0.55)))   # yellowed
        if worn:
            # mown stripes along a per-sequence direction, and bare earth where people walk
            angle = float(rng.uniform(0.0, np.pi))
            along = g.node("ShaderNodeMapping", {"Rotation": (0.0, 0.0, angle)})
            g._set(along.inputs["Vector"], vector)
            x, _, _ = g.xyz(along.outputs[0])
            stripe = g.math("LESS_THAN", g.math("FRACT", g.math("MULTIPLY", x, 1.0 / float(rng.uniform(1.2, 2.5)))), 0.5)
            base = g.scale_color(base, g.math("MULTIPLY_ADD", stripe, 0.12, 0.94))
            bare = g.ramp(g.noise(vector, float(rng.uniform(0.15, 0.3)), 1.0),
                          0.62 - 0.1 * float(rng.uniform()), 0.7)
            base = g.mix(bare, base, (0.28, 0.22, 0.15))
        # blades scatter little specular light: a low IOR level and a faint sheen keep a lawn green
        # (and its mown stripes and patches visible) at grazing angles instead of sky-grey
        return _Look(base, 0.95, height=g.noise(vector, 8.0, 0.0), bump=0.3, specular=0.2, sheen=0.1)

    def _look_grass_worn(self, g, color, vector, planar, rng) -> _Look:
        return self._look_grass(g, color, vector, planar, rng, worn=True)

    def _look_gravel(self, g, color, vector, planar, rng) -> _Look:
        scale = float(rng.uniform(25.0, 45.0))
        cell = g.voronoi(vector, scale, "F1", output=1)
        distance = g.voronoi(vector, scale, "F1", output=0)
        stone, _, _ = g.xyz(cell)
        factor = g.math("MULTIPLY", g.ramp(stone, 0.0, 1.0, 0.7, 1.25), self._tone(g, vector, 0.1, 0.85, 1.1, 1.0))
        base = g.scale_color(g.scale_color(color, factor), _tint(rng))
        return _Look(base, 0.9, height=g.math("SUBTRACT", 1.0, distance), bump=0.5)

    def _look_dirt(self, g, color, vector, planar, rng) -> _Look:
        tone = g.math("MULTIPLY", self._tone(g, vector, float(rng.uniform(0.08, 0.2)), 0.75, 1.2, 1.0),
                      g.ramp(g.noise(vector, 4.0, 0.0), 0.3, 0.7, 0.85, 1.1))
        base = g.scale_color(g.scale_color(color, tone), _tint(rng))
        # tyre tracks: pairs of ruts 1.7 m apart, wobbling, along a per-sequence direction
        along = g.node("ShaderNodeMapping", {"Rotation": (0.0, 0.0, float(rng.uniform(0.0, np.pi)))})
        g._set(along.inputs["Vector"], vector)
        _, y, _ = g.xyz(along.outputs[0])
        y = g.math("ADD", y, g.math("MULTIPLY", g.noise(along.outputs[0], 0.05, 0.0), 3.0))
        spacing = float(rng.uniform(10.0, 25.0))
        track = g.math("MAXIMUM", g.band(y, spacing, 0.28), g.band(y, spacing, 0.28, 1.7))
        base = g.mix(g.math("MULTIPLY", track, 0.8), base, g.scale_color(base, 0.7))
        rough = g.math("MULTIPLY_ADD", track, -0.2, 0.95)
        return _Look(base, rough, height=g.noise(vector, 5.0, 0.0), bump=0.3)

    def _look_concrete(self, g, color, vector, planar, rng) -> _Look:
        size = float(rng.uniform(2.5, 5.0))
        x, y, _ = g.xyz(planar)
        joint = g.math("MAXIMUM", g.band(x, size, 0.02), g.band(y, size, 0.02))
        stains = g.ramp(g.noise(vector, float(rng.uniform(0.2, 0.5)), 1.0), 0.4, 0.75, 1.05, 0.75)
        factor = g.math("MULTIPLY", stains, g.math("MULTIPLY_ADD", joint, -0.5, 1.0))
        base = g.scale_color(g.scale_color(color, factor), _tint(rng, 0.03))
        return _Look(base, 0.8, height=g.math("MULTIPLY", joint, -1.0), bump=0.15)

    def _look_carpet(self, g, color, vector, planar, rng) -> _Look:
        base = g.scale_color(color, self._tone(g, vector, 1.5, 0.85, 1.1))
        return _Look(base, 1.0, height=g.noise(vector, 60.0, 0.0), bump=0.2, sheen=0.6)

    def _look_tiles(self, g, color, vector, planar, rng) -> _Look:
        size = float(rng.uniform(0.3, 0.6))
        col, fac = g.brick(planar, color, g.scale_color(color, _tint(rng, 0.04)), g.scale_color(color, 0.5), size,
                           size, 0.008, offset=0.0)
        return _Look(col, g.math("MULTIPLY_ADD", fac, 0.6, 0.2), height=g.math("SUBTRACT", 1.0, fac), bump=0.3)

    # ------------------------------------------------------------------ wall and prop looks

    def _look_wood(self, g, color, vector, planar, rng) -> _Look:
        board = float(rng.uniform(0.10, 0.2))
        col, fac = g.brick(planar, color, g.scale_color(color, (0.82, 0.78, 0.72)), g.scale_color(color, 0.35),
                           float(rng.uniform(1.5, 3.0)), board, 0.004, offset=0.37)
        stretch = g.node("ShaderNodeMapping", {"Scale": (0.3, 12.0, 1.0)})   # grain along the boards
        g._set(stretch.inputs["Vector"], planar)
        grain = g.ramp(g.noise(stretch.outputs[0], 2.0, 1.0), 0.3, 0.7, 0.85, 1.1)
        base = g.scale_color(g.scale_color(col, grain), _tint(rng))
        return _Look(base, 0.7, height=g.math("SUBTRACT", 1.0, fac), bump=0.3)

    def _look_canvas(self, g, color, vector, planar, rng) -> _Look:
        _, _, z = g.xyz(vector)
        soil = self._tone(g, vector, 0.6, 0.88, 1.05, 1.0)
        splash = g.ramp(z, 0.0, 0.6, 0.75, 1.0)   # dirt splashed up the walls (object z: 0 = ground)
        base = g.scale_color(g.scale_color(color, g.math("MULTIPLY", soil, splash)), _tint(rng, 0.03))
        return _Look(base, 0.85, sheen=0.4)   # the weave is far below a pixel: no bump

    def _look_metal(self, g, color, vector, planar, rng) -> _Look:
        spots = g.ramp(g.noise(vector, float(rng.uniform(1.0, 3.0)), 1.0), 0.55, 0.7)   # dirt and rust
        base = g.mix(g.math("MULTIPLY", spots, 0.6), g.scale_color(color, _tint(rng, 0.03)),
                     g.scale_color(color, (0.55, 0.42, 0.32)))
        rough = g.math("MULTIPLY_ADD", spots, 0.4, float(rng.uniform(0.25, 0.4)))
        return _Look(base, rough, metallic=g.math("MULTIPLY_ADD", spots, -0.6, 0.9))

    def _look_glass(self, g, color, vector, planar, rng) -> _Look:
        x, y, _ = g.xyz(planar)
        pane = g.combine(g.math("FLOOR", g.math("MULTIPLY", x, 0.6)), g.math("FLOOR", g.math("MULTIPLY", y, 0.33)),
                         float(rng.uniform(0, 100)))
        value, _ = g.white(pane)
        base = g.scale_color(color, g.ramp(value, 0.0, 1.0, 0.7, 1.1))
        look = _Look(base, g.ramp(value, 0.0, 1.0, 0.02, 0.08), metallic=0.3, specular=1.0)
        if self.night:   # some rooms behind the glass are lit
            lit = g.math("LESS_THAN", value, 0.3)
            look.emission = g.scale_color((1.0, 0.78, 0.5), lit)
            look.emission_strength = 1.2
        return look

    def _look_brick(self, g, color, vector, planar, rng) -> _Look:
        col, fac = g.brick(planar, color, g.scale_color(color, _tint(rng, 0.1)), (0.55, 0.53, 0.5),
                           0.225, 0.075, 0.01, offset=0.5, bias=float(rng.uniform(-0.2, 0.2)))
        base = g.scale_color(col, self._tone(g, vector, 0.4, 0.85, 1.1))
        return _Look(base, 0.85, height=g.math("SUBTRACT", 1.0, fac), bump=0.4)

    def _look_plaster(self, g, color, vector, planar, rng) -> _Look:
        _, _, z = g.xyz(vector)
        stains = g.ramp(g.noise(vector, float(rng.uniform(0.15, 0.4)), 1.0), 0.4, 0.75, 1.05, 0.8)
        plinth = g.ramp(z, 0.0, 0.8, 0.7, 1.0)   # splashed dirt at the foot of the wall
        base = g.scale_color(g.scale_color(color, g.math("MULTIPLY", stains, plinth)), _tint(rng, 0.03))
        return _Look(base, 0.85)

    def _look_facade(self, g, color, vector, planar, rng) -> _Look:
        """A wall with a window grid on the upper floors and shop fronts with doors and signs below."""
        wall = self._look_plaster(g, color, vector, planar, rng)
        u, z, _ = g.xyz(planar)
        _, _, nz = g.xyz(g.node("ShaderNodeNewGeometry").outputs["True Normal"])
        vertical = g.math("LESS_THAN", g.math("ABSOLUTE", nz), 0.7)
        floor_h, bay = float(rng.uniform(3.0, 3.6)), float(rng.uniform(2.4, 3.6))
        win_w, win_h, sill = bay * float(rng.uniform(0.4, 0.6)), floor_h * float(rng.uniform(0.4, 0.55)), 0.9
        key = float(rng.uniform(0, 100))
        cell = g.combine(g.math("FLOOR", g.math("MULTIPLY", u, 1.0 / bay)),
                         g.math("FLOOR", g.math("MULTIPLY", z, 1.0 / floor_h)), key)
        value, _ = g.white(cell)
        upper = g.math("MULTIPLY", vertical, g.math("GREATER_THAN", z, floor_h))
        in_x = g.band(u, bay, win_w, bay / 2)
        in_z = g.band(z, floor_h, win_h, sill + win_h / 2)
        window = g.math("MULTIPLY", upper, g.math("MULTIPLY", in_x, in_z))
        frame = g.math("MULTIPLY", upper, g.math("MULTIPLY", g.band(u, bay, win_w + 0.16, bay / 2),
                                                 g.band(z, floor_h, win_h + 0.16, sill + win_h / 2)))
        # ground floor: a glazed shop front per bay (some bays are doors), a sign band above
        ground_floor = g.math("MULTIPLY", vertical, g.math("LESS_THAN", z, floor_h))
        shop = g.math("MULTIPLY", ground_floor, g.math("MULTIPLY", g.band(u, bay, bay - 0.35, bay / 2),
                                                       g.math("LESS_THAN", g.math("ABSOLUTE", g.math("SUBTRACT", z, 1.45)), 1.15)))
        door = g.math("MULTIPLY", shop, g.math("MULTIPLY", g.math("LESS_THAN", value, 0.3),
                                               g.math("MULTIPLY", g.band(u, bay, 1.1, bay / 2), g.math("LESS_THAN", z, 2.2))))
        sign = g.math("MULTIPLY", ground_floor, g.math("LESS_THAN", g.math("ABSOLUTE", g.math("SUBTRACT", z, floor_h - 0.35)), 0.22))
        sign_cell = g.combine(g.math("FLOOR", g.math("MULTIPLY", u, 0.5 / bay)), key, 1.0)
        _, sign_colour = g.white(sign_cell)
        glass = g.math("MAXIMUM", window, g.math("SUBTRACT", shop, door))
        base = g.mix(frame, wall.base, g.scale_color(color, 0.6))
        base = g.mix(sign, base, g.scale_color(sign_colour, 0.8))
        base = g.mix(door, base, (0.12, 0.08, 0.05))
        base = g.mix(glass, base, g.scale_color((0.05, 0.06, 0.07), g.ramp(value, 0.0, 1.0, 0.6, 1.4)))
        rough = g.mix(glass, g.mix(sign, 0.85, 0.35, kind="FLOAT"), 0.04, kind="FLOAT")
        look = _Look(base, rough, metallic=g.math("MULTIPLY", glass, 0.3), height=wall.height, bump=0.1)
        if self.night:   # some windows lit, shop fronts and signs glowing
            lit = g.math("MAXIMUM", g.math("MULTIPLY", window, g.math("LESS_THAN", g.math("FRACT", g.math("MULTIPLY", value, 7.0)), 0.35)),
                         g.math("MULTIPLY", g.math("SUBTRACT", shop, door), 0.8))
            look.emission = g.mix(sign, g.scale_color((1.0, 0.78, 0.5), lit), sign_colour)
            look.emission_strength = 1.5
        return look


def _erfinv(y: float) -> float:
    """Inverse error function (Winitzki's approximation, |error| < 2e-3): enough for a threshold."""
    y = float(np.clip(y, -0.999999, 0.999999))
    a = 0.147
    ln = np.log(1.0 - y * y)
    t = 2.0 / (np.pi * a) + ln / 2.0
    return float(np.sign(y) * np.sqrt(np.sqrt(t * t - ln / a) - t))


# ---------------------------------------------------------------------- the sky


def overcast(weather: Weather) -> float:
    """0 (clear sky, hard sun) .. 1 (closed cloud deck: the sun's disc is gone, light is diffuse)."""
    return float(np.clip((weather.cloud_cover - 0.6) / 0.35, 0.0, 1.0))


def build_sky(world, scene, weather: Weather, seed: int) -> None:
    """World nodes: Blender's physical sky, clouds on the view direction, and the night sky.

    Clouds are 2D noise on the view ray's intersection with a cloud deck
    (``direction.xy / (z + 0.06)``), thresholded so that ``weather.cloud_cover`` of
    the sky is covered; their brightness follows the sky's (white in daylight, dark
    grey at dusk, lit orange by the town at night), thicker parts darker.  A closed
    deck (overcast) is a uniform, brighter grey: the sky then carries the light.
    """
    g = _Graph(world.node_tree)
    g.nodes.remove(g.nodes.get("Background"))
    elevation = float(scene.sun_elevation)
    rng = np.random.default_rng([int(seed) & 0xFFFFFFFF, 98])
    sky = g.node("ShaderNodeTexSky", sky_type="MULTIPLE_SCATTERING", sun_disc=False,
                 sun_elevation=float(np.radians(max(elevation, -10.0))),
                 # Blender's sky puts the sun at bearing (pi - rotation); ours is a compass bearing
                 sun_rotation=float(np.pi - np.radians(scene.sun_azimuth)))
    cover, o = float(np.clip(weather.cloud_cover, 0.0, 1.0)), overcast(weather)
    # the physical sky is far brighter than the 0..1 display range; scale it to sit with the
    # sun lamp, and fade it out through nautical twilight (sun -4..-10 deg)
    fade = float(np.clip((elevation + 10.0) / 6.0, 0.0, 1.0))
    sky_colour = sky.outputs["Color"]
    night_colour = (0.004, 0.006, 0.014)    # moonlit / light-polluted sky
    night_deck = (0.012, 0.010, 0.009)      # the town's light on the underside of clouds
    luma = g.node("ShaderNodeRGBToBW")
    g._set(luma.inputs[0], sky_colour)
    brightness = 1.5 + 0.3 * o

    def background(colour, night):
        sky_bg = g.node("ShaderNodeBackground", {"Strength": 0.12 * fade})
        g._set(sky_bg.inputs["Color"], colour)
        night_bg = g.node("ShaderNodeBackground", {"Strength": 1.0})
        g._set(night_bg.inputs["Color"], night)
        add = g.node("ShaderNodeAddShader")
        g.links.new(sky_bg.outputs[0], add.inputs[0])
        g.links.new(night_bg.outputs[0], add.inputs[1])
        return add.outputs[0]

    # light on the scene: the sky with its clouds averaged (no noise per ray: it only costs)
    share = max(cover, o) if cover > 0.02 else 0.0
    grey = g.math("MULTIPLY", luma.outputs[0], 0.85 * brightness)
    average = g.mix(share, sky_colour, g.mix(1.0, g.combine(grey, grey, grey), (1.0, 0.99, 0.97), "MULTIPLY"))
    lighting = background(average, tuple(float(a + (b - a) * share) for a, b in zip(night_colour, night_deck)))
    if share == 0.0:
        g.links.new(lighting, g.nodes.get("World Output").inputs["Surface"])
    else:
        # seen from the camera: the clouds themselves (Cycles skips this branch for other rays)
        direction = g.node("ShaderNodeTexCoord").outputs["Generated"]
        _, _, dz = g.xyz(direction)
        inv = g.math("DIVIDE", 1.0, g.math("ADD", g.math("MAXIMUM", dz, 0.0), 0.06))
        deck = g.vmath("ADD", g.scale_color(direction, inv), tuple(float(x) for x in rng.uniform(-50.0, 50.0, 3)))
        n = g.noise(deck, float(rng.uniform(0.5, 0.9)), 3.0, 0.55, dims="2D")
        threshold = 0.66 - 0.36 * cover
        mask = g.math("MAXIMUM", g.ramp(n, threshold - 0.06, threshold + 0.06, smooth=True), o)
        thick = g.ramp(n, threshold, threshold + 0.25, 1.0, 0.7 - 0.1 * o)
        grey = g.math("MULTIPLY", luma.outputs[0], g.math("MULTIPLY", thick, brightness))
        cloud = g.mix(1.0, g.combine(grey, grey, grey), (1.0, 0.99, 0.97), "MULTIPLY")
        seen = background(g.mix(mask, sky_colour, cloud), g.mix(mask, night_colour, night_deck))
        path = g.node("ShaderNodeLightPath")
        mix = g.node("ShaderNodeMixShader")
        g.links.new(path.outputs["Is Camera Ray"], mix.inputs[0])
        g.links.new(lighting, mix.inputs[1])
        g.links.new(seen, mix.inputs[2])
        g.links.new(mix.outputs[0], g.nodes.get("World Output").inputs["Surface"])
