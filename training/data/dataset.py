"""The torch ``Dataset`` over a sample source: resized, flipped and encoded tensors.

:class:`DepthDataset` resizes to the training size (:mod:`training.data.resize`),
applies the seeded flips and encodes depth.  Augmentation is drawn from
``(seed, epoch, index)``, so the result does not depend on worker processes or on
where a resumed run restarts; :func:`epoch_batches` is the data order.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np
import torch
from torch.utils.data import Dataset

from ..camera import DEFAULT_HFOV_DEG, focal_from_hfov, input_focal, to_canonical
from ..encoding import DepthEncoding
from .resize import resize_sample
from .sample import DepthSample, SampleSource, source_intrinsics


def rgb_to_tensor(rgb: np.ndarray) -> torch.Tensor:
    """(H, W, 3) uint8 -> (3, H, W) float32 in [-1, 1]."""
    return torch.from_numpy(np.ascontiguousarray(rgb.transpose(2, 0, 1))).float().div_(127.5).sub_(1.0)


def to_tensors(sample: DepthSample, encoding: DepthEncoding, temporal_frames: int = 0) -> dict[str, Any]:
    """Tensors of an already-resized sample (see :class:`DepthDataset` for the keys)."""
    mask = sample.valid & encoding.valid(sample.depth)  # beyond max_depth / sky: out of every loss
    extra: dict[str, Any] = {}
    if temporal_frames > 0:
        prev = list(sample.prev_rgb[:temporal_frames])
        prev += [prev[-1] if prev else sample.rgb] * (temporal_frames - len(prev))  # no sequence: repeat
        extra["rgb_in"] = torch.cat([rgb_to_tensor(a) for a in [sample.rgb, *prev]], dim=0)
    return extra | {
        "rgb": rgb_to_tensor(sample.rgb),
        "depth": torch.from_numpy(encoding.encode(sample.depth)[None]),
        "mask": torch.from_numpy(mask[None].astype(np.float32)),
        "depth_m": torch.from_numpy(np.ascontiguousarray(sample.depth, dtype=np.float32)[None]),
        "key": sample.key,
    }


class DepthDataset(Dataset):
    """torch ``Dataset`` of resized, encoded samples.

    Parameters
    ----------
    source : SampleSource
    size : int
        Output S.
    encoding : DepthEncoding
    resize_mode : {"squash", "crop"}
    flip_horizontal, flip_vertical : bool
        Random flips (p = 0.5 each) when ``augment``.
    augment : bool
        Training mode: flips and random crops.  Needs ``(epoch, index)`` keys.
    seed : int
    temporal_frames : int
        k > 0: also load the k previous frames (``source.previous_rgb``; the
        current frame repeated for sources without sequences) and return the
        stack as ``rgb_in``.  Flips and crops apply to the whole stack.
    canonical_focal : float, optional
        A camera-aware model (:mod:`training.camera`): the canonical focal length in
        pixels at ``size``; every depth target (and ``depth_m``) is scaled by
        ``canonical_focal / f``, ``f`` the frame's horizontal focal length in input
        pixels from ``source.intrinsics(i)`` (the default camera,
        :data:`training.camera.DEFAULT_HFOV_DEG`, for a source without one).
        None: metric targets, as they are.

    Items
    -----
    ``ds[i]`` (no augmentation) or ``ds[(epoch, i)]`` / ``ds[(epoch, i, rep)]``
    (augmentation from ``(seed, epoch, i)``, or ``(seed, epoch, i, rep)`` for the
    rep-th repetition of a sample within one epoch, rep >= 1) -> dict:

    * ``rgb``: (3, S, S) float32 in [-1, 1] (the current frame)
    * ``rgb_in``: (3 (k + 1), S, S) current + k previous frames (only when k > 0)
    * ``depth``: (1, S, S) float32 encoded in [-1, 1]
    * ``mask``: (1, S, S) float32 0/1, valid (ROI) and representable by the encoding
    * ``depth_m``: (1, S, S) float32 metres (+inf for sky; canonical metres for a camera-aware model)
    * ``key``: str, ``index``: int
    """

    def __init__(self, source: SampleSource, size: int, encoding: DepthEncoding, resize_mode: str = "squash",
                 flip_horizontal: bool = True, flip_vertical: bool = False, augment: bool = False,
                 seed: int = 0, temporal_frames: int = 0, canonical_focal: float | None = None) -> None:
        self.source, self.size, self.encoding, self.canonical_focal = source, size, encoding, canonical_focal
        self.resize_mode, self.flip_h, self.flip_v = resize_mode, flip_horizontal, flip_vertical
        self.augment, self.seed, self.temporal_frames = augment, seed, temporal_frames

    def __len__(self) -> int:
        return len(self.source)

    def load(self, index: int) -> DepthSample:
        """The source's sample, with ``prev_rgb`` filled for a temporal model."""
        s = self.source.load(index)
        if self.temporal_frames > 0 and hasattr(self.source, "previous_rgb"):
            s = s.with_arrays(s.rgb, s.depth, s.valid, self.source.previous_rgb(index, self.temporal_frames))
        return s

    def focal(self, index: int, width: int, height: int) -> float:
        """The frame's horizontal focal length in input pixels (the default camera's when it has no K)."""
        K = source_intrinsics(self.source, index)
        fx = K[0] if K is not None else focal_from_hfov(width, DEFAULT_HFOV_DEG)
        return input_focal(fx, width, height, self.size, self.resize_mode)

    def __getitem__(self, item: int | tuple[int, ...]) -> dict[str, Any]:
        epoch, index, rep = (tuple(item) + (0,))[:3] if isinstance(item, tuple) else (None, item, 0)
        key = [self.seed, epoch, index] + ([rep] if rep else [])  # rep 0: the pre-repetition stream
        rng = np.random.default_rng(key) if (self.augment and epoch is not None) else None
        s = self.load(index)
        f = self.focal(index, s.depth.shape[1], s.depth.shape[0]) if self.canonical_focal is not None else None
        s = resize_sample(s, self.size, self.resize_mode, rng)
        if f is not None:  # crops and flips keep the focal length: the scale is the frame's
            s = s.with_arrays(s.rgb, to_canonical(s.depth, f, self.canonical_focal).astype(np.float32), s.valid)
        if rng is not None:
            # Always draw both, so enabling one flip does not change the other's stream.
            fh, fv = rng.random() < 0.5, rng.random() < 0.5
            if self.flip_h and fh:
                s = s.with_arrays(s.rgb[:, ::-1], s.depth[:, ::-1], s.valid[:, ::-1], [p[:, ::-1] for p in s.prev_rgb])
            if self.flip_v and fv:
                s = s.with_arrays(s.rgb[::-1], s.depth[::-1], s.valid[::-1], [p[::-1] for p in s.prev_rgb])
            s = s.with_arrays(*(np.ascontiguousarray(a) for a in (s.rgb, s.depth, s.valid)),
                              [np.ascontiguousarray(p) for p in s.prev_rgb])
        out = to_tensors(s, self.encoding, self.temporal_frames)
        out["index"] = index
        return out


def epoch_batches(n: int, batch_size: int, seed: int, epoch: int,
                  samples_per_epoch: int = 0) -> list[list[tuple[int, ...]]]:
    """Deterministic data order of one epoch, as batches of ``(epoch, index)`` items.

    The permutation depends only on ``(seed, epoch)`` - this *is* the data-order
    generator, so a resumed run needs only the epoch and the position within it.
    The last batch may be smaller.

    ``samples_per_epoch`` > 0 draws that many samples instead of ``n``: the
    permutation above, then further permutations from ``(seed, epoch, 7, rep)``,
    cut to length.  Repeated samples are ``(epoch, index, rep)`` items so each
    repetition gets its own augmentation.
    """
    order = [(epoch, int(i)) for i in np.random.default_rng([seed, epoch, 7]).permutation(n)]
    total = samples_per_epoch or n
    rep = 1
    while len(order) < total:
        order += [(epoch, int(i), rep) for i in np.random.default_rng([seed, epoch, 7, rep]).permutation(n)]
        rep += 1
    order = order[:total]
    return [order[k:k + batch_size] for k in range(0, total, batch_size)]


def collate(items: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Stack tensors, keep lists for ``key``/``index``."""
    out: dict[str, Any] = {}
    for k in items[0]:
        vals = [it[k] for it in items]
        out[k] = torch.stack(vals) if torch.is_tensor(vals[0]) else vals
    return out
