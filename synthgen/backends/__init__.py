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
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from synthgen.backends.devices import DeviceChoice, check_device_flag
from synthgen.backends.quality import DEFAULT_QUALITY, Quality, get_quality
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
    samples : int or None
        RGB samples per pixel (Cycles); None takes the quality's.
    threads : int
        CPU threads, 0 = all.
    quality : str or Quality
        A ``--quality`` name (:data:`synthgen.backends.quality.QUALITIES`), or the settings
        themselves (benchmarks): the Cycles RGB samples, denoising, bounces and adaptive threshold.
    device : synthgen.backends.devices.DeviceChoice or None
        The Cycles compute devices (:func:`synthgen.backends.devices.select_device`); None = the CPU.
    passes : frozenset of str
        Extra ground-truth passes to render besides depth, instance and semantic
        (:data:`EXTRA_PASSES`); each lands in :attr:`RenderResult.extra` under its name.
    """

    width: int
    height: int
    samples: int | None = None
    threads: int = 0
    quality: str | Quality = DEFAULT_QUALITY
    device: DeviceChoice | None = None
    passes: frozenset = frozenset()

    def rgb_quality(self) -> Quality:
        """The RGB settings: :attr:`quality`'s, with :attr:`samples` when given."""
        if isinstance(self.quality, Quality):
            return self.quality.with_samples(self.samples)
        return get_quality(self.quality, self.samples)


#: Extra ground-truth passes a backend renders when :attr:`RenderSettings.passes` names them
#: (in :attr:`RenderResult.extra`, the same single unfiltered sample as depth):
#:
#: * ``normal``: (H, W, 3) float32, the unit surface normal in OpenCV camera axes (x right,
#:   y down, z forward), turned towards the camera (smooth-shaded on people, flat elsewhere);
#:   0 where there is no surface (sky).
#: * ``motion``: (H, W, 6) float32, the world displacement in metres of the pixel's surface point
#:   to the next frame (channels 0-2) and to the previous one (3-5): the same mesh point, its
#:   vertices' displacements given to ``render(people, motion=[(fw, bw), ...])`` (one pair of
#:   (V, 3) arrays per person) interpolated at the hit; 0 on static surfaces and sky.
EXTRA_PASSES: tuple[str, ...] = ("normal", "motion")


@dataclass
class RenderResult:
    """One frame's passes (see the module docstring for shapes, dtypes and units)."""

    rgb: np.ndarray
    depth: np.ndarray
    instance: np.ndarray
    semantic: np.ndarray
    extra: dict = field(default_factory=dict)


class Backend(Protocol):
    """What the pipeline needs from a renderer."""

    def build(self, scene, environment, people) -> None:
        """Build the static scene once per sequence; ``people`` is frame 0's
        list of :class:`synthgen.scene.model.PersonGeometry`."""

    def render(self, people) -> RenderResult:
        """Move the people to this frame's geometry (same topology) and render.

        A backend with ``renders_motion_blur = True`` (Cycles) also has
        ``set_motion_blur(shutter_s, fps)`` and takes ``render(people, velocities=...)``:
        the RGB is blurred over the shutter around the frame instant, the labels never are.
        """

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


#: Backends that render with Cycles, and so take ``--device`` and ``--quality``.
CYCLES_BACKENDS: frozenset[str] = frozenset({"cycles", "cycles+raster"})


def check_device(backend: str, requested: str | None, probe: bool = True) -> None:
    """Refuse a ``--device`` value that cannot work, before anything is written.

    Unknown values, and a GPU kind with a backend that does not use Cycles, are refused
    without Blender.  A GPU kind named explicitly is probed (this imports bpy) unless
    ``probe`` is false (``--ray``: the GPUs are on the cluster's nodes, not here).

    Raises
    ------
    UsageError
        One line naming ``--device`` and the value.
    """
    if requested is None and backend not in CYCLES_BACKENDS:
        return   # what render_dataset records for a backend without Cycles
    value = check_device_flag(requested)
    if backend not in CYCLES_BACKENDS:
        if value not in ("auto", "cpu"):
            raise UsageError(f"--device {value}: only the Cycles backends use a compute device "
                             f"(--backend {backend})")
        return
    if probe and value not in ("auto", "cpu"):
        resolve_device(backend, value)


def resolve_device(backend: str, requested: str) -> DeviceChoice | None:
    """The devices ``--device requested`` selects on this machine (None: not a Cycles backend).

    ``cpu`` needs no probe; ``auto`` falls back to the CPU where bpy is missing (the backend
    itself then reports that).  Probing happens once per process.
    """
    if backend not in CYCLES_BACKENDS:
        return None
    value = check_device_flag(requested)
    if value == "cpu":
        return DeviceChoice("cpu")
    try:
        cycles = importlib.import_module("synthgen.backends.cycles")
    except ImportError as exc:
        if value == "auto":
            return DeviceChoice("cpu")
        raise BackendError(f"--device {value}: needs the bpy module ({exc})") from None
    return cycles.probe_device(value)
