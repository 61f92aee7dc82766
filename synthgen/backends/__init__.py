"""Render backends, chosen by name and imported only when chosen.

A backend turns a :class:`synthgen.scene.model.Scene` into image passes.  Every
backend returns the same :class:`RenderResult`; this docstring is the one
place that defines the passes:

============  ================  ========  ==================================================
pass          shape             dtype     meaning
============  ================  ========  ==================================================
rgb           (H, W, 3)         uint8     sRGB colour (Cycles: path traced; raster: shaded)
depth         (H, W)            float32   planar camera-z depth in metres; +inf = no surface
instance      (H, W)            uint16    person id (1..65535); 0 = not a person
semantic      (H, W)            uint8     class id, see :data:`synthgen.core.labels.CLASS_NAMES`
============  ================  ========  ==================================================

Ground-truth passes (depth, instance, semantic) are neither anti-aliased nor
denoised: each pixel is the one surface seen through the pixel centre.  The
sky and ROI passes are derived from depth by :mod:`synthgen.dataset.format`.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from synthgen.errors import UsageError

#: name -> "module:class"; modules are imported only when the backend is chosen.
BACKENDS: dict[str, str] = {
    "cycles": "synthgen.backends.cycles:CyclesBackend",
    "raster": "synthgen.backends.raster:RasterBackend",
    "cycles+raster": "synthgen.backends.hybrid:CyclesRasterBackend",
}


@dataclass
class RenderSettings:
    """Settings shared by backends.

    Attributes
    ----------
    width, height : int
        Pixels.
    samples : int
        RGB samples per pixel (Cycles).
    threads : int
        CPU threads, 0 = all.
    """

    width: int
    height: int
    samples: int = 16
    threads: int = 0


@dataclass
class RenderResult:
    """One frame's passes (see the module docstring for shapes, dtypes and units)."""

    rgb: np.ndarray
    depth: np.ndarray
    instance: np.ndarray
    semantic: np.ndarray


class Backend(Protocol):
    """What the pipeline needs from a renderer."""

    def build(self, scene, environment, people) -> None:
        """Build the static scene once per sequence; ``people`` is frame 0's
        list of :class:`synthgen.scene.model.PersonGeometry`."""

    def render(self, people) -> RenderResult:
        """Move the people to this frame's geometry (same topology) and render."""

    def close(self) -> None:
        """Free everything the backend holds."""


class BackendError(UsageError):
    """The backend is unknown or its dependencies are missing."""


def get_backend(name: str) -> type:
    """Import and return the backend class registered as ``name``."""
    try:
        target = BACKENDS[name]
    except KeyError:
        raise BackendError(f"unknown backend {name!r}; known: {', '.join(BACKENDS)}") from None
    module_name, class_name = target.split(":")
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        raise BackendError(f"backend {name!r} needs a missing package: {exc}") from None
    return getattr(module, class_name)
