"""The sample structure every data source yields, and the source protocol.

Any source of (RGB, metric depth, valid mask) triples plugs in through
:class:`SampleSource` (``__len__`` + ``load(i) -> DepthSample``): synthgen datasets
(:mod:`training.data.synthgen`) and the real RGB-D sources alike.  numpy only.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol, Sequence

import numpy as np

from .checks import SPLITS

#: Metres: the default ``max_depth`` of indoor RGB-D data (NYU's 10 m cap).
NYU_MAX_DEPTH = 10.0
#: NYU colour-camera intrinsics [fx, fy, cx, cy] at 640 x 480 in the *official* orientation.
NYU_INTRINSICS = (518.86, 519.47, 325.58, 253.74)


@dataclass
class DepthSample:
    """One RGB-D training/evaluation sample at its native resolution.

    Attributes
    ----------
    rgb : (H, W, 3) uint8
        sRGB image.
    depth : (H, W) float32
        Metres; +inf (or NaN) where there is no value (sky).
    valid : (H, W) bool
        Pixels with usable ground truth (synthgen: the ROI pass).
    key : str
        Identifier (synthgen: ``"SSSS/FFFFFF"``).
    prev_rgb : tuple of (H, W, 3) uint8
        Previous frames of the same sequence, nearest first (only filled for a
        temporal model; empty otherwise and for data without sequences).
    """

    rgb: np.ndarray
    depth: np.ndarray
    valid: np.ndarray
    key: str = ""
    prev_rgb: tuple = ()

    def with_arrays(self, rgb: np.ndarray, depth: np.ndarray, valid: np.ndarray,
                    prev_rgb: Sequence[np.ndarray] | None = None) -> "DepthSample":
        """A copy with new arrays (``prev_rgb`` unchanged unless given)."""
        return DepthSample(rgb, depth, valid, self.key, tuple(self.prev_rgb if prev_rgb is None else prev_rgb))


class SampleSource(Protocol):
    """Anything that yields :class:`DepthSample` by index.

    Every source also names its ``kind`` (a key of
    :data:`training.data.registry.SOURCES`, recorded in a run's ``config.json``) and
    its ``root`` (the folder or file it reads).  Optional extras: ``split`` (the
    split it holds), ``default_max_depth`` (metres, used when the config's
    ``max_depth`` is None; 10 m is assumed without it), ``previous_rgb(index, k)``
    (k previous frames of a sequence, for temporal models; without it the current
    frame is repeated), ``intrinsics(index)`` (``(fx, fy, cx, cy)`` in pixels at the
    sample's own size: synthgen meta K, outdoor_lidar's intrinsics.json, NYU's known
    camera; used by camera-aware models, :mod:`training.camera`) and ``nyu_indices``
    (the 0-based NYU labeled frames it holds, for :func:`training.data.overlap.check_no_overlap`).
    """

    kind: str
    root: Path

    def __len__(self) -> int: ...

    def load(self, index: int) -> DepthSample: ...


class RegisteredSource:
    """Base of the source classes of :data:`training.data.registry.SOURCES`: what they declare, with defaults.

    A subclass sets ``kind`` and ``detect``, and ``splits`` / ``split_by_default`` /
    ``no_split`` where they differ; ``open`` calls ``cls(path, split)`` unless it is
    overridden (see :mod:`training.data.registry`).
    """

    kind: str = ""
    #: The splits it has (``("all",)``: none).
    splits: tuple[str, ...] = SPLITS
    #: ``train`` / ``evaluate`` take the train / test split unless ``--split`` is given.
    split_by_default: bool = True
    #: Data without splits: why asking for one is refused.
    no_split: str = ""

    @staticmethod
    def detect(path: Path) -> bool:
        """Whether ``path`` looks like data of this kind."""
        raise NotImplementedError

    @classmethod
    def open(cls, path: str | os.PathLike, split: str, **options: Any) -> Any:
        """The source of ``path`` and ``split``; ``options`` (see ``open_source``) it does not use are ignored."""
        return cls(path, split)  # type: ignore[call-arg]


def source_intrinsics(source: Any, index: int) -> tuple[float, float, float, float] | None:
    """``source.intrinsics(index)`` as ``(fx, fy, cx, cy)``, or None when the source has no camera model."""
    get = getattr(source, "intrinsics", None)
    if get is None:
        return None
    fx, fy, cx, cy = (float(v) for v in get(index))
    return fx, fy, cx, cy
