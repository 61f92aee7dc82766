"""Rigid pieces of a person, their colour slots, and their assembly into one mesh per material.

A piece is one loft attached to one bone.  Its vertices carry a colour *slot*
(skin, top, hair, ...) rather than a colour, so that the lofted geometry can be
shared by every person of the same style and build; :func:`slot_palette` turns
an appearance into the colours of the slots.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Union

import numpy as np

from .loft import LoftMesh
from .skeleton import BONE_INDEX

#: Materials of the parts returned by :func:`~synthgen.assets.humans.build_person`, in order.
PART_MATERIALS: tuple[str, ...] = ("skin", "fabric", "matte")

# colour slots of template vertices; the order is that of slot_palette()
SLOT_SKIN, SLOT_TOP, SLOT_TOP2, SLOT_BOTTOM, SLOT_HAIR, SLOT_SHOE, SLOT_ACC, SLOT_EYE, SLOT_LIP = range(9)

#: A colour slot for the whole piece, per-vertex slots, or ``f(band, cell) -> slots``
#: for patterns that follow the loft's colour cells.
SlotSpec = Union[int, np.ndarray, Callable[[np.ndarray, np.ndarray], np.ndarray]]


def slot_palette(appearance: Any) -> np.ndarray:
    """(9, 4) uint8 sRGBA colour of every slot for an :class:`~.appearance.Appearance`."""
    a = appearance
    skin = np.asarray(a.skin)
    palette = np.array([skin, a.top_color, a.top_pattern_color, a.bottom_color, a.hair_color, a.shoe_color,
                        a.accessory_color, skin * 0.45, skin * np.array([0.78, 0.60, 0.60])])
    rgba = np.empty((len(palette), 4), dtype=np.uint8)
    rgba[:, :3] = np.clip(np.round(palette * 255.0), 0, 255)
    rgba[:, 3] = 255
    return rgba


@dataclass
class Piece:
    """One rigid piece: vertices in rest-pose person coordinates (reference metres)."""

    bone: int
    verts: np.ndarray  # (V, 3) float64, rest pose
    faces: np.ndarray  # (F, 3) int64
    colors: np.ndarray  # (V,) int64 colour slot
    material: str


class PieceList:
    """The pieces of one component (body, hair or an accessory), in the order they were added."""

    def __init__(self) -> None:
        self.pieces: list[Piece] = []

    def add(self, bone: str, mesh: LoftMesh, colors: SlotSpec, material: str) -> None:
        """Attach ``mesh`` to ``bone`` with colour slots ``colors`` and ``material``."""
        verts, faces, band, cell = mesh
        if callable(colors):
            col = np.asarray(colors(band, cell), dtype=np.int64)
        elif isinstance(colors, np.ndarray):
            col = colors.astype(np.int64, copy=False)
        else:
            col = np.full(len(verts), int(colors), dtype=np.int64)
        self.pieces.append(Piece(BONE_INDEX[bone], verts, faces, col, material))

    def assemble(self, rest: np.ndarray) -> tuple[np.ndarray, np.ndarray, list[np.ndarray], list[int],
                                                  list[tuple[int, int, int]]]:
        """Concatenate the pieces per material, bone-sorted, in bone-local coordinates.

        Parameters
        ----------
        rest : (B, 3) float64
            Rest-pose bone origins (reference metres).

        Returns
        -------
        local : (V, 3) float64
            Vertex positions relative to their bone's rest origin (reference metres).
        slots : (V,) int64
            Colour slot of every vertex.
        faces : list of (F_i, 3) int64
            One per material of :data:`PART_MATERIALS`, indices local to that material.
        sizes : list of int
            Vertices per material.
        blocks : list of (start, stop, bone)
            Runs of vertices on one bone, so that posing is one matrix product per run.
        """
        local, slots, faces, sizes, blocks = [np.zeros((0, 3))], [np.zeros(0, dtype=np.int64)], [], [], []
        start = 0
        for mat in PART_MATERIALS:
            pieces = sorted((pc for pc in self.pieces if pc.material == mat), key=lambda pc: pc.bone)
            off = 0
            fs = []
            for pc in pieces:
                local.append(pc.verts - rest[pc.bone])
                slots.append(pc.colors)
                fs.append(pc.faces + off)
                n = len(pc.verts)
                if blocks and blocks[-1][2] == pc.bone and blocks[-1][1] == start + off:
                    blocks[-1] = (blocks[-1][0], start + off + n, pc.bone)
                else:
                    blocks.append((start + off, start + off + n, pc.bone))
                off += n
            faces.append(np.concatenate(fs).astype(np.int64) if fs else np.zeros((0, 3), dtype=np.int64))
            sizes.append(off)
            start += off
        return np.concatenate(local), np.concatenate(slots), faces, sizes, blocks
