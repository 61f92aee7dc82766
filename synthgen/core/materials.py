"""The material vocabulary: the names a :class:`~synthgen.core.geometry.MeshPart` may carry.

A name chooses a shading model and, in Cycles, a procedural texture; colour
always starts from the part's vertex colours, so the raster backend (which only
reads colours) and every label pass are independent of it.  Two families:

* **generic** names used by people and small props, shaded by a plain
  Principled BSDF (``matte``, ``glossy``, ...);
* **surface** names for large surfaces (ground, walls, canopies), each a
  procedural physically based node setup in the Cycles backend, randomised per
  sequence from the scene seed.

``ground`` is the historical generic ground name; presets name the surface instead.
"""

from __future__ import annotations

#: Generic shading models.
GENERIC_MATERIALS: dict[str, str] = {
    "matte": "diffuse, rough",
    "glossy": "painted or plastic, low roughness",
    "metal": "brushed metal",
    "fabric": "very rough cloth",
    "skin": "skin",
    "foliage": "leaves and hedges",
    "emissive": "lamps, screens and signs; glows at night",
    "ground": "generic ground (older presets)",
}

#: Procedural surface materials (large surfaces).
SURFACE_MATERIALS: dict[str, str] = {
    "asphalt": "asphalt with aggregate, cracks, patches and painted road markings",
    "paving": "rectangular paving stones with mortar joints",
    "cobble": "rounded cobbles set in sand joints",
    "grass": "grass with clumps and colour variation",
    "grass_worn": "mown, worn grass with bare patches",
    "gravel": "loose gravel",
    "dirt": "packed dirt with tyre and foot tracks",
    "concrete": "cast concrete slabs with expansion joints and stains",
    "wood": "wooden boards",
    "carpet": "indoor carpet",
    "tiles": "indoor floor tiles",
    "canvas": "tent canvas, slightly translucent weave",
    "facade": "building facade: wall with a window grid, doors and shop fronts",
    "glass": "glazing that reflects the sky",
    "brick": "brick wall",
}

#: Every name a backend must understand.
MATERIALS: tuple[str, ...] = tuple(GENERIC_MATERIALS) + tuple(SURFACE_MATERIALS)

#: Ground surface names a preset's ``[ground]`` and path patches may use.
GROUND_MATERIALS: tuple[str, ...] = ("grass", "grass_worn", "asphalt", "paving", "cobble", "gravel", "dirt",
                                     "concrete", "wood", "carpet", "tiles")
