"""Data loading: a generic depth "sample structure" and a torch ``Dataset`` over it.

Any source of (RGB, metric depth, valid mask) triples plugs in through
:class:`SampleSource` (``__len__`` + ``load(i) -> DepthSample``);
:class:`SynthgenSource` reads synthgen datasets with ``synthgen.open_dataset``.
A real-data loader (NYU, ...) only has to provide the same two methods.

:class:`DepthDataset` resizes to the training size (area/bilinear for RGB,
nearest for depth and masks, so depth is never interpolated across sky/inf or
object edges), applies the seeded flips and encodes depth.  Augmentation is
drawn from ``(seed, epoch, index)``, so the result does not depend on worker
processes or on where a resumed run restarts.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol, Sequence

import cv2
import numpy as np
import torch
from torch.utils.data import Dataset

from synthgen.errors import DataError, UsageError

from .encoding import DepthEncoding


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

    Optional extras: ``default_max_depth`` (metres, used when the config's
    ``max_depth`` is None; 10 m is assumed without it) and
    ``previous_rgb(index, k)`` (k previous frames of a sequence, for temporal
    models; without it the current frame is repeated).
    """

    def __len__(self) -> int: ...

    def load(self, index: int) -> DepthSample: ...


class SynthgenSource:
    """A synthgen dataset folder as a :class:`SampleSource`.

    Parameters
    ----------
    root : path-like
        Dataset folder (``dataset.json`` + ``manifest.jsonl`` + ``sequences/``).

    Raises
    ------
    UsageError
        Missing folder, not a synthgen dataset, or no completed frame.

    :meth:`load` and :meth:`previous_rgb` raise :class:`synthgen.errors.DataError`
    for a frame whose files are missing or corrupt.
    """

    def __init__(self, root: str | os.PathLike) -> None:
        from synthgen import open_dataset
        from synthgen.dataset.format import FormatError

        root = Path(root)
        if not root.exists():
            raise UsageError(f"data {root}: no such directory")
        if not root.is_dir():
            raise UsageError(f"data {root}: not a directory")
        try:
            self.dataset = open_dataset(root)
        except FormatError as exc:
            raise UsageError(f"data {root}: not a synthgen dataset ({exc})") from None
        self.root = root
        self.frames = self.dataset.frames()
        if not self.frames:
            raise UsageError(f"data {root}: the dataset has no completed frame (empty manifest)")
        self._index = {(f.sequence, f.index): i for i, f in enumerate(self.frames)}

    kind = "synthgen"

    @property
    def roi_max_depth(self) -> float:
        """Metres (from ``dataset.json``)."""
        return self.dataset.roi_max_depth

    @property
    def default_max_depth(self) -> float:
        """The dataset's ``roi_max_depth``."""
        return self.roi_max_depth

    def previous_rgb(self, index: int, k: int) -> list[np.ndarray]:
        """RGB of the k frames before ``index`` in its sequence, nearest first.

        Frame ``f - j`` for j = 1..k; where it does not exist (the start of a
        sequence, or a frame missing from the manifest) the nearest earlier
        existing frame is used, and at the very start the current frame itself.
        """
        from synthgen.dataset.format import FormatError

        frame = self.frames[index]
        out: list[np.ndarray] = []
        last = index
        for j in range(1, k + 1):
            i = self._index.get((frame.sequence, frame.index - j))
            last = i if i is not None else last
            f = self.frames[last]
            try:
                out.append(f.rgb)
            except FormatError as exc:
                raise DataError(f"data {self.root}: frame {f.key}: {exc}") from None
            finally:
                f.release()
        return out

    def __len__(self) -> int:
        return len(self.frames)

    def load(self, index: int) -> DepthSample:
        """Read frame ``index``: RGB, depth (metres), valid = ROI pass & finite depth."""
        from synthgen.dataset.format import FormatError

        frame = self.frames[index]
        try:
            rgb, depth, roi = frame.rgb, frame.depth, frame.roi
        except FormatError as exc:
            raise DataError(f"data {self.root}: frame {frame.key}: {exc}") from None
        finally:
            frame.release()  # keep memory flat: Frame caches every pass it reads
        with np.errstate(invalid="ignore"):
            valid = (roi > 0) & np.isfinite(depth) & (depth > 0)
        return DepthSample(rgb=rgb, depth=depth, valid=valid, key=frame.key)


class MixSource:
    """Several synthgen datasets as one :class:`SampleSource` (a pre-training mix), in the given order.

    Frame ``i`` is frame ``i - offset`` of the dataset it falls into; ``previous_rgb``
    stays within that dataset's sequences.  ``default_max_depth`` is the largest
    ``roi_max_depth``; ``root`` the first dataset's folder; keys are prefixed
    ``"m<k>/"`` with the dataset's position.
    """

    kind = "synthgen"

    def __init__(self, sources: Sequence[SynthgenSource]) -> None:
        if not sources:
            raise UsageError("a mix needs at least one synthgen dataset")
        self.sources = list(sources)
        self.root = self.sources[0].root
        self.roots = [s.root for s in self.sources]
        self._starts = np.cumsum([0] + [len(s) for s in self.sources])

    def __len__(self) -> int:
        return int(self._starts[-1])

    @property
    def default_max_depth(self) -> float:
        return max(s.default_max_depth for s in self.sources)

    def _locate(self, index: int) -> tuple[int, int]:
        if not 0 <= index < len(self):
            raise IndexError(index)
        k = int(np.searchsorted(self._starts, index, side="right") - 1)
        return k, index - int(self._starts[k])

    def load(self, index: int) -> DepthSample:
        k, i = self._locate(index)
        s = self.sources[k].load(i)
        s.key = f"m{k}/{s.key}"
        return s

    def previous_rgb(self, index: int, k: int) -> list[np.ndarray]:
        j, i = self._locate(index)
        return self.sources[j].previous_rgb(i, k)

    def frame_labels(self, index: int) -> tuple[np.ndarray, dict[str, Any]]:
        from .people import synthgen_frame_labels

        j, i = self._locate(index)
        return synthgen_frame_labels(self.sources[j], i)


# ---------------------------------------------------------------------------- resizing

def _resize_rgb(rgb: np.ndarray, w: int, h: int) -> np.ndarray:
    shrink = w < rgb.shape[1] or h < rgb.shape[0]
    return cv2.resize(rgb, (w, h), interpolation=cv2.INTER_AREA if shrink else cv2.INTER_LINEAR)


def _resize_nearest(a: np.ndarray, w: int, h: int) -> np.ndarray:
    # NEAREST_EXACT samples pixel centres (plain NEAREST is shifted by half a pixel);
    # it copies values, so +inf stays +inf and no depth is invented at edges.
    if a.dtype == bool:
        return cv2.resize(a.astype(np.uint8), (w, h), interpolation=cv2.INTER_NEAREST_EXACT).astype(bool)
    return cv2.resize(a, (w, h), interpolation=cv2.INTER_NEAREST_EXACT)


def resize_sample(sample: DepthSample, size: int, mode: str = "squash",
                  rng: np.random.Generator | None = None) -> DepthSample:
    """Bring a sample to ``size`` x ``size``.

    Parameters
    ----------
    sample : DepthSample
    size : int
    mode : {"squash", "crop"}
        ``squash``: resize the whole image (aspect not kept, like ``predict``);
        ``crop``: resize the shorter side to ``size`` then crop.
    rng : numpy Generator, optional
        ``crop`` mode: random crop offset from it; None: centre crop.

    Returns
    -------
    DepthSample with (size, size) arrays; depth still in metres.
    """
    h, w = sample.depth.shape
    if mode == "squash":
        nw = nh = size
    elif mode == "crop":
        s = size / min(h, w)
        nw, nh = max(size, int(round(w * s))), max(size, int(round(h * s)))
    else:
        raise ValueError(f"resize mode {mode!r}")
    rgb = _resize_rgb(sample.rgb, nw, nh)
    prev = [_resize_rgb(p, nw, nh) for p in sample.prev_rgb]
    depth = _resize_nearest(np.ascontiguousarray(sample.depth, dtype=np.float32), nw, nh)
    valid = _resize_nearest(sample.valid, nw, nh)
    if (nh, nw) != (size, size):
        dy, dx = nh - size, nw - size
        y0, x0 = (int(rng.integers(0, dy + 1)), int(rng.integers(0, dx + 1))) if rng is not None else (dy // 2, dx // 2)
        rgb, depth, valid = (a[y0:y0 + size, x0:x0 + size] for a in (rgb, depth, valid))
        prev = [p[y0:y0 + size, x0:x0 + size] for p in prev]
    return DepthSample(np.ascontiguousarray(rgb), np.ascontiguousarray(depth), np.ascontiguousarray(valid),
                       sample.key, tuple(np.ascontiguousarray(p) for p in prev))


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

    Items
    -----
    ``ds[i]`` (no augmentation) or ``ds[(epoch, i)]`` / ``ds[(epoch, i, rep)]``
    (augmentation from ``(seed, epoch, i)``, or ``(seed, epoch, i, rep)`` for the
    rep-th repetition of a sample within one epoch, rep >= 1) -> dict:

    * ``rgb``: (3, S, S) float32 in [-1, 1] (the current frame)
    * ``rgb_in``: (3 (k + 1), S, S) current + k previous frames (only when k > 0)
    * ``depth``: (1, S, S) float32 encoded in [-1, 1]
    * ``mask``: (1, S, S) float32 0/1, valid (ROI) and representable by the encoding
    * ``depth_m``: (1, S, S) float32 metres (+inf for sky)
    * ``key``: str, ``index``: int
    """

    def __init__(self, source: SampleSource, size: int, encoding: DepthEncoding, resize_mode: str = "squash",
                 flip_horizontal: bool = True, flip_vertical: bool = False, augment: bool = False,
                 seed: int = 0, temporal_frames: int = 0) -> None:
        self.source, self.size, self.encoding = source, size, encoding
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

    def __getitem__(self, item: int | tuple[int, ...]) -> dict[str, Any]:
        epoch, index, rep = (tuple(item) + (0,))[:3] if isinstance(item, tuple) else (None, item, 0)
        key = [self.seed, epoch, index] + ([rep] if rep else [])  # rep 0: the pre-repetition stream
        rng = np.random.default_rng(key) if (self.augment and epoch is not None) else None
        s = resize_sample(self.load(index), self.size, self.resize_mode, rng)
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
