"""Unit loft templates: the rest geometry of a :class:`.styles.Style`, cached and linear in the build.

A person is made of components -- the body (by clothing style), the hair (by
hair style) and each accessory -- lofted once at build 0 and build 1 for a
1.75 m person.  Any other build interpolates linearly and any height scales
uniformly, so building a new person costs no lofting.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Callable

import numpy as np

from .accessories import add_backpack, add_bag
from .body import add_body
from .head import add_cap, add_hair
from .pieces import PART_MATERIALS, PieceList
from .proportions import Proportions, proportions
from .skeleton import joint_table
from .styles import Style

_COMPONENTS: dict[str, Callable[[PieceList, Style, Proportions], None]] = {
    "body": add_body,
    "hair": add_hair,
    "cap": add_cap,
    "backpack": add_backpack,
    "bag": add_bag,
}


@dataclass
class Template:
    """Appearance-independent-up-to-(height, build) rest geometry of one style.

    Bone-local vertices are ``s * (local0 + b * dlocal)`` for height scale
    ``s = height / 1.75`` and build ``b``; bone origins likewise from ``rest0``
    and ``drest``.

    Attributes
    ----------
    local0, dlocal : (V, 3) float64
        Bone-local vertices at build 0 and their change per unit build (reference metres).
    rest0, drest : (B, 3) float64
        Rest bone origins at build 0 and their change per unit build.
    slots : (V,) int64
        Colour slot of every vertex (see :mod:`.pieces`).
    faces : list of (F_i, 3) int64
        One per material of :data:`.pieces.PART_MATERIALS`; shared, never modify.
    sizes : list of int
        Vertices per material.
    blocks : list of (start, stop, bone)
        Runs of vertices on one bone.
    joint_bones : (J,) int64
    joint_offsets : (J, 3) float64
        See :func:`.skeleton.joint_table`.
    """

    local0: np.ndarray
    dlocal: np.ndarray
    rest0: np.ndarray
    drest: np.ndarray
    slots: np.ndarray
    faces: list[np.ndarray]
    sizes: list[int]
    blocks: list[tuple[int, int, int]]
    joint_bones: np.ndarray
    joint_offsets: np.ndarray


def _loft_component(style: Style, b: float, component: str) -> tuple[tuple, np.ndarray]:
    """The assembled pieces of one component at build ``b`` and the rest bone origins."""
    pr = proportions(b)
    pieces = PieceList()
    _COMPONENTS[component](pieces, style, pr)
    return pieces.assemble(pr.rest), pr.rest


@lru_cache(maxsize=None)
def _component(style: Style, component: str) -> tuple:
    """Assembled pieces of one component at build 0 and the per-unit-build slope."""
    (l0, slots, faces, sizes, blocks), rest0 = _loft_component(style, 0.0, component)
    (l1, _, faces1, sizes1, blocks1), rest1 = _loft_component(style, 1.0, component)
    if sizes != sizes1 or blocks != blocks1 or not all(np.array_equal(f0, f1) for f0, f1 in zip(faces, faces1)):
        raise RuntimeError("person topology depends on build")  # pragma: no cover - invariant
    return l0, l1 - l0, slots, faces, sizes, blocks, rest0.copy(), rest1 - rest0


@lru_cache(maxsize=192)
def template(style: Style) -> Template:
    """Unit loft template of a style, concatenated from cached components.

    Within each material the components follow each other in the order body,
    hair, accessories.
    """
    # each component is keyed by only the style fields it depends on, so that caches are shared
    comps = [(Style("bald", style.top_pattern, style.sleeves, style.bottom_style, ()), "body")]
    if style.hair_style != "bald":
        comps.append((Style(style.hair_style, "plain", "short", "trousers", ()), "hair"))
    for acc in style.accessories:
        comps.append((Style("bald", "plain", "short", "trousers", (acc,)), acc))
    built = [_component(st, name) for st, name in comps]
    rest0, drest = built[0][6], built[0][7]
    l0, dl, slots, blocks, faces, sizes = [], [], [], [], [], []
    start = 0
    for m in range(len(PART_MATERIALS)):
        fs, off = [], 0
        for c in built:
            c_l0, c_dl, c_slots, c_faces, c_sizes, c_blocks = c[:6]
            c_start = sum(c_sizes[:m])
            n = c_sizes[m]
            if n == 0:
                continue
            l0.append(c_l0[c_start:c_start + n])
            dl.append(c_dl[c_start:c_start + n])
            slots.append(c_slots[c_start:c_start + n])
            fs.append(c_faces[m] + off)
            for a, e, bone in c_blocks:
                if c_start <= a < c_start + n:
                    blocks.append((a - c_start + start + off, e - c_start + start + off, bone))
            off += n
        if off == 0:
            raise RuntimeError(f"person has no {PART_MATERIALS[m]} geometry")
        faces.append(np.concatenate(fs))
        sizes.append(off)
        start += off
    jb, jo = joint_table(style)
    return Template(np.concatenate(l0), np.concatenate(dl), rest0, drest, np.concatenate(slots), faces, sizes,
                    blocks, jb, jo)
