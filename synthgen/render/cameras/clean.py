"""``--camera clean``: the perfect pinhole image the backend renders, recorded as it is."""

from __future__ import annotations

from typing import Sequence

from synthgen.render.cameras.base import SequenceCamera


class CleanCamera:
    """The pinhole camera model: the output size is the render size, and frames pass unchanged."""

    def canvas(self, presets: Sequence, width: int, height: int) -> tuple[int, int]:
        return int(width), int(height)

    def sequence(self, scene, canvas: tuple[int, int], frames: int) -> SequenceCamera:
        return SequenceCamera()
