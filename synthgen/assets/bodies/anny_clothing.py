"""Clothing, skin and hair of an anny body as vertex colours and per-face materials (numpy only).

anny's own segmentation has no torso or pelvis parts, so regions come from the rig:
each vertex belongs to its dominant bone (largest skinning weight), refined by cuts
relative to the rest-pose joints (sleeve and leg length along the limb, the waist above
the hip joints, the shoe top above the ankle, the hairline on the scalp).  A person is
never nude: every vertex whose dominant bone is a spine, clavicle, shoulder or pelvis bone
is covered by the top or the bottom garment.

Frames: anny's rest frame, metres, ``+z`` up, facing ``-y``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from synthgen.assets.humans.appearance import Appearance

#: Material names of an anny person, in ``PersonGeometry.materials`` order.
MATERIALS: tuple[str, ...] = ("skin", "fabric", "matte")
SKIN, FABRIC, MATTE = range(3)

#: Region codes per vertex.
REGIONS: tuple[str, ...] = ("skin", "top", "bottom", "shoes", "hair", "eyes")

#: Bones whose vertices are torso or pelvis (always clothed).
TORSO_PREFIXES = ("spine", "clavicle", "shoulder01", "pelvis", "root")


@dataclass
class Dressing:
    """The result of :func:`dress`.

    Attributes
    ----------
    region : (V,) int8
        Index into :data:`REGIONS` per vertex.
    colors : (V, 4) uint8
        sRGBA vertex colours.
    face_materials : (F,) int64
        Index into :data:`MATERIALS` per face.
    """

    region: np.ndarray
    colors: np.ndarray
    face_materials: np.ndarray


def _bone_prefix_mask(dominant: np.ndarray, bone_labels: list[str], prefixes: tuple[str, ...]) -> np.ndarray:
    """(V,) bool: the vertex's dominant bone name starts with one of ``prefixes``.

    Decided once per bone (B names) and looked up per vertex, instead of a Python
    ``str.startswith`` per vertex (13718 on the full mesh, for every person).
    """
    per_bone = np.fromiter((str(n).startswith(prefixes) for n in bone_labels), dtype=bool, count=len(bone_labels))
    return per_bone[dominant]


def _along(v: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Position of points ``v`` (N,3) along the segment a->b: 0 at a, 1 at b."""
    d = b - a
    return (v - a) @ d / max(float(d @ d), 1e-9)


def dress(appearance: Appearance, rest_vertices: np.ndarray, faces: np.ndarray, dominant: np.ndarray,
          bone_labels: list[str], bone_heads: np.ndarray) -> Dressing:
    """Colour one body.

    Parameters
    ----------
    appearance : Appearance
        Colours and cuts: ``skin``, ``hair_style`` / ``hair_color``, ``top_color``,
        ``top_pattern`` / ``top_pattern_color``, ``sleeves`` (short: T-shirt, long:
        shirt or jacket), ``bottom_style`` (trousers, shorts, skirt) / ``bottom_color``,
        ``shoe_color``.
    rest_vertices : (V, 3) float
        The body in its rest pose, anny frame, metres.
    faces : (F, 3) int64
    dominant : (V,) int64
        Dominant bone per vertex.
    bone_labels : list of str
        anny bone names (``m.bone_labels``).
    bone_heads : (B, 3) float
        Rest-pose bone heads, metres.
    """
    v = np.asarray(rest_vertices, dtype=np.float64)
    J = {n: i for i, n in enumerate(bone_labels)}
    starts = lambda *p: _bone_prefix_mask(dominant, bone_labels, p)  # noqa: E731
    head = lambda n: bone_heads[J[n]]  # noqa: E731
    region = np.zeros(len(v), dtype=np.int8)
    top, bottom, shoes, hair, eyes = (REGIONS.index(r) for r in ("top", "bottom", "shoes", "hair", "eyes"))

    hip_z = 0.5 * (head("upperleg01.L")[2] + head("upperleg01.R")[2])
    neck_z = head("neck01")[2]
    waist_z = hip_z + 0.24 * (neck_z - hip_z)
    torso = starts(*TORSO_PREFIXES)
    region[torso] = top
    region[torso & (v[:, 2] < waist_z)] = bottom

    sleeve = 0.5 if appearance.sleeves == "short" else 2.0
    for s in "LR":
        upper = starts(f"upperarm01.{s}", f"upperarm02.{s}")
        t = _along(v, head(f"upperarm01.{s}"), head(f"lowerarm01.{s}"))
        region[upper & (t < sleeve)] = top
        if sleeve > 1:
            fore = starts(f"lowerarm01.{s}", f"lowerarm02.{s}")
            tf = _along(v, head(f"lowerarm01.{s}"), head(f"wrist.{s}"))
            region[fore & (tf < 0.93)] = top
        legs = starts(f"upperleg01.{s}", f"upperleg02.{s}", f"lowerleg01.{s}", f"lowerleg02.{s}")
        tl = _along(v, head(f"upperleg01.{s}"), head(f"foot.{s}"))      # 0 at the hip, 1 at the ankle
        cut = {"trousers": 0.97, "shorts": 0.4, "skirt": 0.52}[appearance.bottom_style]
        region[legs & (tl < cut)] = bottom
        region[starts(f"foot.{s}", f"toe")] = shoes
        region[legs & (tl > 0.985)] = shoes
    # the garment reaches over the hip joints whatever the leg cut
    region[starts("upperleg01") & (v[:, 2] > hip_z - 0.03 * (neck_z - hip_z))] = bottom

    eye = 0.5 * (head("eye.L")[2] + head("eye.R")[2]) if "eye.L" in J else head("head")[2] + 0.08
    top_z = v[:, 2].max()
    skull = starts("head")
    if appearance.hair_style != "bald":
        back_y = head("head")[1] + 0.02
        region[skull & ((v[:, 2] > eye + 0.38 * (top_z - eye)) | ((v[:, 1] > back_y) & (v[:, 2] > eye - 0.03)))] = hair
    region[starts("eye")] = eyes

    colors = _colors(appearance, v, region)
    material_of = np.array([SKIN, FABRIC, FABRIC, MATTE, MATTE, MATTE], dtype=np.int64)
    face_materials = material_of[region][faces].max(axis=1)
    return Dressing(region, colors, face_materials)


def _colors(a: Appearance, v: np.ndarray, region: np.ndarray) -> np.ndarray:
    """(V, 4) uint8 sRGBA colours of the regions, with stripes or checks on the top."""
    palette = np.array([a.skin, a.top_color, a.bottom_color, a.shoe_color, a.hair_color, (0.12, 0.08, 0.06)])
    rgb = palette[region]
    stature = max(float(np.ptp(v[:, 2])), 0.5)
    on_top = region == REGIONS.index("top")
    band = np.floor(v[:, 2] / (0.045 * stature)).astype(np.int64)
    if a.top_pattern == "stripes":
        rgb[on_top & (band % 2 == 1)] = a.top_pattern_color
    elif a.top_pattern == "checks":
        cell = np.floor(v[:, 0] / (0.045 * stature)).astype(np.int64)
        rgb[on_top & ((band + cell) % 2 == 1)] = a.top_pattern_color
    out = np.full((len(v), 4), 255, dtype=np.uint8)
    out[:, :3] = np.clip(np.round(rgb * 255), 0, 255).astype(np.uint8)
    return out


def clothed_torso(region: np.ndarray, dominant: np.ndarray, bone_labels: list[str]) -> bool:
    """True when every torso and pelvis vertex (by dominant bone) wears the top or the bottom."""
    torso = _bone_prefix_mask(dominant, bone_labels, TORSO_PREFIXES)
    return bool(np.isin(region[torso], [REGIONS.index("top"), REGIONS.index("bottom")]).all())
