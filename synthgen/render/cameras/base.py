"""The camera-model protocol: what a ``--camera`` model decides, and the pinhole defaults.

A render asks its camera model four things, and nothing else about it:

1. **the render size** (:meth:`CameraModel.canvas`): the pinhole image the backend
   renders for the whole dataset (one size, so one backend serves every sequence);
2. **what is built into the scene** (:meth:`SequenceCamera.render_camera`, the pinhole
   camera the backend renders, and :attr:`SequenceCamera.shutter_s`, the motion blur);
3. **per-frame processing** (:meth:`SequenceCamera.process`): the backend's RGB and
   labels -> the recorded passes;
4. **what goes into meta** (:class:`ProcessedFrame` ``dist`` and ``meta``).

:class:`SequenceCamera` is the perfect pinhole camera; a model overrides what it changes.
A camera that carries state from frame to frame (auto-exposure, a video stream) sets
``stateful``: its frames are then processed strictly in order, and on ``--resume``
:meth:`SequenceCamera.frames_before` names the frames to render again and
:meth:`SequenceCamera.feed` it before the first missing one.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Callable, Protocol, Sequence

import numpy as np

from synthgen.core.camera import Camera

if TYPE_CHECKING:
    from synthgen.render.cameras.lens import LensWarp
    from synthgen.scene.model import Scene
    from synthgen.scene.schema import Preset

#: ``read_meta(frame)``: the written ``meta`` of an earlier frame of the sequence, or None.
MetaReader = Callable[[int], "dict | None"]


@dataclass
class ProcessedFrame:
    """A frame through the camera: the passes the dataset stores and what ``meta`` records.

    Attributes
    ----------
    rgb : (H, W, 3) uint8
        The recorded colour image.
    depth : (H, W) float32
        Planar camera-z depth, metres (+inf for sky).
    instance : (H, W) uint16
        Person instance ids (0 = none).
    semantic : (H, W) uint8
        Semantic class ids.
    meta : dict or None
        The camera's parameters and per-frame state, recorded as ``meta["camera_effects"]``
        (None: nothing recorded, as for ``clean``).
    dist : (5,) sequence of float or None
        ``[k1, k2, p1, p2, k3]`` of the output ``K``, recorded as ``meta["dist"]`` (None: a pinhole).
    lens : LensWarp or None
        The map the labels went through, for the annotations (joints, boxes); None: a pinhole.
    pinhole : (H, W, 3) uint8 or None
        Frame 0 only: the view a pinhole camera had, written as ``pinhole_preview`` (None: none).
    extra : dict
        The backend's extra ground-truth passes (:data:`synthgen.backends.EXTRA_PASSES`), through
        the lens like the other labels (nearest neighbour).
    """

    rgb: np.ndarray
    depth: np.ndarray
    instance: np.ndarray
    semantic: np.ndarray
    meta: dict[str, Any] | None = None
    dist: Sequence[float] | None = None
    lens: "LensWarp | None" = None
    pinhole: np.ndarray | None = None
    extra: dict = field(default_factory=dict)


class SequenceCamera:
    """One sequence's camera: the perfect pinhole (every hook a no-op); models override hooks.

    Attributes
    ----------
    stateful : bool
        Frames carry state (exposure, a video stream): processed strictly in order, and
        resumed through :meth:`frames_before` / :meth:`feed`.
    shutter_s : float
        Exposure time, seconds: the RGB is motion blurred over it where the backend renders
        blur and people move (0: sharp).
    """

    stateful: bool = False
    shutter_s: float = 0.0

    def render_camera(self, camera: Camera) -> Camera:
        """The pinhole camera the backend renders for output ``camera`` (itself for a pinhole)."""
        return camera

    def record_motion_blur(self, blurred: bool) -> None:
        """Told once, before the first frame, whether the backend blurs the RGB over ``shutter_s``."""

    def frames_before(self, frame: int, read_meta: MetaReader) -> list[int]:
        """Frames to render again and :meth:`feed` before ``frame`` (a stateful camera after a gap)."""
        return []

    def feed(self, rgb: np.ndarray, frame: int) -> None:
        """Advance the camera's state through an already-written frame's rendered RGB."""

    def process(self, result, frame: int) -> ProcessedFrame:
        """A backend's :class:`~synthgen.backends.RenderResult` -> the recorded frame."""
        return ProcessedFrame(result.rgb, result.depth, result.instance, result.semantic,
                              extra=dict(getattr(result, "extra", {})))

    def close(self) -> None:
        """Free what the camera holds (a video stream)."""


class CameraModel(Protocol):
    """A ``--camera`` model, registered by name in :mod:`synthgen.render.cameras`."""

    def canvas(self, presets: Sequence["Preset"], width: int, height: int) -> tuple[int, int]:
        """The backend's render size for a ``width`` x ``height`` dataset drawn from ``presets``."""

    def sequence(self, scene: "Scene", canvas: tuple[int, int], frames: int) -> SequenceCamera:
        """The camera of one sequence of ``frames`` frames (rendered at ``canvas``)."""
