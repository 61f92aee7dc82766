"""``cycles+raster``: RGB path traced by Cycles, ground truth rasterised.

Cycles renders every frame twice (RGB, then a 1-spp ground-truth pass written
to and read back from EXR).  This backend keeps the Cycles RGB and replaces
the second Cycles render by the raster backend's depth / instance / semantic
passes of the same triangles (see ``docs/backends.md`` for the measured
speed-up and the agreement between the two).

Needs both ``bpy`` and ``pyrender``.
"""

from __future__ import annotations

from synthgen.backends import RenderResult, RenderSettings
from synthgen.backends.cycles import CyclesBackend
from synthgen.backends.raster import RasterBackend


class CyclesRasterBackend(CyclesBackend):
    """Cycles RGB + raster ground truth, from one scene build."""

    cycles_ground_truth = False   # no CPU ground-truth process with a GPU device either

    def __init__(self, settings: RenderSettings) -> None:
        super().__init__(settings)
        self._raster = RasterBackend(settings, rgb=False)

    def build(self, scene, environment, people) -> None:
        super().build(scene, environment, people)
        self._raster.build(scene, environment, people)

    def set_camera(self, scene) -> None:
        super().set_camera(scene)
        self._raster.set_camera(scene)

    def render(self, people, velocities=None, motion=None) -> RenderResult:
        """Path-trace RGB with Cycles (motion blurred as the Cycles backend's), then rasterise
        depth / instance / semantic of the frame instant."""
        rgb = self.render_rgb(people, velocities)
        truth = self._raster.render(people, motion)
        return RenderResult(rgb=rgb, depth=truth.depth, instance=truth.instance, semantic=truth.semantic,
                            extra=truth.extra)

    def close(self) -> None:
        try:
            self._raster.close()
        finally:
            super().close()
