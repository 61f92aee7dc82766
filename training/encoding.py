"""Depth encoding: metres <-> the generator's tanh range [-1, 1].

``linear``:  ``e = 2 * clip(d, 0, max_depth) / max_depth - 1``.
``log``:     ``e = 2 * (log clip(d, min_depth, max_depth) - log min_depth) / (log max_depth - log min_depth) - 1``.
``inverse``: ``e = 2 * (1/min_depth - 1/clip(d, min_depth, max_depth)) / (1/min_depth - 1/max_depth) - 1``
(inverse depth, i.e. disparity, increasing with depth like the others: near -1, far +1).

Each kind is ``e = 2 (g(d) - g(lower)) / (g(max_depth) - g(lower)) - 1`` with the
feature ``g`` = ``d``, ``log d`` or ``-1/d`` (:data:`KINDS`), so two encodings of one
kind are affine in each other (:func:`training.model.finetune.output_affine`).

Values beyond ``max_depth`` and sky (+inf, NaN) encode to +1; the training mask
excludes them from every loss, so the clip only keeps the target in range.
The encoding's ``(kind, max_depth, min_depth)`` is saved in each checkpoint, so
prediction inverts exactly the encoding the model was trained with.

Works on numpy arrays and on torch tensors (dispatching on the argument's type)
without importing torch itself.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any, TypeVar

import numpy as np

Array = TypeVar("Array")  # np.ndarray or torch.Tensor


#: The encoding kinds.
KINDS = ("linear", "log", "inverse")


def _is_torch(x: Any) -> bool:
    return type(x).__module__.startswith("torch")


def feature(kind: str, depth: Any) -> Any:
    """``g(d)`` of an encoding kind: ``d`` (linear), ``log d`` (log), ``-1/d`` (inverse); numpy or torch."""
    if kind == "linear":
        return depth
    if kind == "log":
        return depth.log() if _is_torch(depth) else np.log(depth)
    return -1.0 / depth


def feature_inverse(kind: str, g: Any) -> Any:
    """Inverse of :func:`feature`: metres from ``g``."""
    if kind == "linear":
        return g
    if kind == "log":
        return g.exp() if _is_torch(g) else np.exp(g)
    return -1.0 / g


@dataclass(frozen=True)
class DepthEncoding:
    """How depth in metres maps to [-1, 1].

    Parameters
    ----------
    kind : {"linear", "log", "inverse"}
    max_depth : float
        Metres encoded as +1 (the dataset's ``roi_max_depth`` for synthgen data,
        10 m for NYU).
    min_depth : float
        Metres encoded as -1 by the log and inverse encodings (ignored by ``linear``, whose -1 is 0 m).
    """

    kind: str = "linear"
    max_depth: float = 10.0
    min_depth: float = 0.1

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"depth encoding kind {self.kind!r}: must be one of {', '.join(KINDS)}")
        if not (math.isfinite(self.max_depth) and self.max_depth > 0):
            raise ValueError(f"max_depth {self.max_depth}: must be a positive finite number")
        if self.kind != "linear" and not 0 < self.min_depth < self.max_depth:
            raise ValueError(f"{self.kind} encoding needs 0 < min_depth < max_depth, "
                             f"got {self.min_depth}, {self.max_depth}")

    @property
    def lower(self) -> float:
        """Metres encoded as -1."""
        return 0.0 if self.kind == "linear" else self.min_depth

    def to_dict(self) -> dict[str, Any]:
        """``{"kind", "max_depth", "min_depth"}`` (stored in checkpoints)."""
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> "DepthEncoding":
        """Inverse of :meth:`to_dict`."""
        return cls(kind=str(d["kind"]), max_depth=float(d["max_depth"]), min_depth=float(d.get("min_depth", 0.1)))

    def _range(self) -> tuple[float, float]:
        """``(g(lower), g(max_depth) - g(lower))`` in float64."""
        g0 = float(feature(self.kind, np.float64(self.lower))) if self.kind != "linear" else 0.0
        return g0, float(feature(self.kind, np.float64(self.max_depth))) - g0

    def encode(self, depth_m: Array) -> Array:
        """Metres -> [-1, 1].

        Parameters
        ----------
        depth_m : ndarray or Tensor, any shape, float
            Depth in metres; +inf / NaN (sky) and values > max_depth map to +1.

        Returns
        -------
        Same type and shape, float32 (numpy) or the tensor's dtype.
        """
        g0, span = self._range()
        if _is_torch(depth_m):
            import torch

            d = torch.nan_to_num(depth_m, nan=self.max_depth, posinf=self.max_depth, neginf=self.lower)
            d = d.clamp(self.lower, self.max_depth)
            return (feature(self.kind, d) - g0) / span * 2.0 - 1.0
        d = np.nan_to_num(np.asarray(depth_m, dtype=np.float32), nan=self.max_depth,
                          posinf=self.max_depth, neginf=self.lower)
        d = np.clip(d, self.lower, self.max_depth)
        if self.kind == "linear":
            t = d / np.float32(self.max_depth)
        elif self.kind == "log":
            t = (np.log(d) - np.float32(math.log(self.min_depth))) / np.float32(math.log(self.max_depth / self.min_depth))
        else:
            t = (np.float32(1.0 / self.min_depth) - 1.0 / d) / np.float32(span)
        return (t * 2.0 - 1.0).astype(np.float32)

    def encode_unclipped(self, depth_m: Array) -> Array:
        """Metres -> the encoding's affine scale, *not* clipped to [-1, 1] (differentiable everywhere).

        Used by the fine-tuning output map (:mod:`training.model.finetune`): a depth
        beyond ``max_depth`` gives a value above +1, so the loss still pulls it back.
        ``depth_m`` must be positive (and finite for ``linear`` / ``log``).
        """
        g0, span = self._range()
        return (feature(self.kind, depth_m) - g0) / span * 2.0 - 1.0

    def decode(self, encoded: Array) -> Array:
        """[-1, 1] -> metres (input clipped to [-1, 1] first).

        Parameters
        ----------
        encoded : ndarray or Tensor, any shape, float

        Returns
        -------
        Same type and shape: metres in [lower, max_depth], float32 for numpy.
        """
        if _is_torch(encoded):
            t = (encoded.clamp(-1.0, 1.0) + 1.0) * 0.5
            if self.kind == "linear":
                return t * self.max_depth
            if self.kind == "log":
                return (t * math.log(self.max_depth / self.min_depth) + math.log(self.min_depth)).exp()
            g0, span = self._range()
            return -1.0 / (t * span + g0)
        t = (np.clip(np.asarray(encoded, dtype=np.float32), -1.0, 1.0) + 1.0) * 0.5
        if self.kind == "linear":
            return (t * np.float32(self.max_depth)).astype(np.float32)
        if self.kind == "log":
            return np.exp(t * np.float32(math.log(self.max_depth / self.min_depth))
                          + np.float32(math.log(self.min_depth))).astype(np.float32)
        g0, span = self._range()
        return (-1.0 / (t.astype(np.float64) * span + g0)).astype(np.float32)

    def valid(self, depth_m: np.ndarray) -> np.ndarray:
        """(same shape) bool: finite depth the encoding represents without clipping."""
        d = np.asarray(depth_m)
        with np.errstate(invalid="ignore"):
            return np.isfinite(d) & (d <= self.max_depth) & (d > 0) & (d >= self.lower)


def encode(depth_m: Array, enc: DepthEncoding) -> Array:
    """Functional form of :meth:`DepthEncoding.encode`."""
    return enc.encode(depth_m)


def decode(encoded: Array, enc: DepthEncoding) -> Array:
    """Functional form of :meth:`DepthEncoding.decode`."""
    return enc.decode(encoded)


def remap(encoded: Array, src: DepthEncoding, dst: DepthEncoding) -> Array:
    """Re-express values encoded with ``src`` in the ``dst`` encoding.

    For fine-tuning a model on data with another ``max_depth`` (e.g. a synthgen
    model with max 40 m on NYU with max 10 m): decode to metres, encode again.
    Depths beyond ``dst.max_depth`` saturate at +1.

    Parameters
    ----------
    encoded : ndarray or Tensor, any shape
        Values in [-1, 1] under ``src``.
    src, dst : DepthEncoding

    Returns
    -------
    Same type and shape, values in [-1, 1] under ``dst``.
    """
    return dst.encode(src.decode(encoded))
