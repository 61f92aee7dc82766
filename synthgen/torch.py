"""PyTorch access to a synthgen dataset: :class:`FrameDataset` and :func:`collate_frames`.

This is the only module of the ``synthgen`` package that imports torch, and
``import synthgen`` does not import it; use it explicitly::

    from torch.utils.data import DataLoader
    from synthgen.torch import FrameDataset, collate_frames

    ds = FrameDataset("out/demo", hours=(9, 17), min_people=20)
    for batch in DataLoader(ds, batch_size=8, shuffle=True, collate_fn=collate_frames):
        rgb, depth, people = batch["rgb"], batch["depth"], batch["people"]   # (8, 3, H, W), (8, 1, H, W), 8 lists

Arrays come from :class:`synthgen.dataset.reader.Frame` unchanged except for
layout (channels first) and dtype: no resizing, no normalisation beyond RGB to
[0, 1].
"""

from __future__ import annotations

import os
from typing import Any, Callable, Iterable, Sequence

import numpy as np
import torch
from torch.utils.data import Dataset as _TorchDataset

from synthgen.dataset.reader import Dataset, open_dataset
from synthgen.errors import UsageError

#: The image passes an item holds by default (every dataset has them).
PASSES: tuple[str, ...] = ("rgb", "depth", "instance", "semantic", "sky", "roi")
#: The ``--passes`` extras an item can hold too, when the dataset has them (ask with ``passes=``).
EXTRA_PASSES: tuple[str, ...] = ("normal", "flow_fw", "flow_fw_valid", "flow_bw", "flow_bw_valid")


def _to_tensor(name: str, array: np.ndarray) -> torch.Tensor:
    if name == "rgb":       # (H, W, 3) uint8 -> (3, H, W) float32 in [0, 1]
        return torch.from_numpy(np.ascontiguousarray(array.transpose(2, 0, 1))).float().div_(255.0)
    if name == "depth":     # (H, W) float32 metres -> (1, H, W), +inf kept for sky
        return torch.from_numpy(np.ascontiguousarray(array, dtype=np.float32))[None]
    if name in ("sky", "roi", "flow_fw_valid", "flow_bw_valid"):  # (H, W) uint8 0/255 -> (1, H, W) bool
        return torch.from_numpy(np.asarray(array) > 0)[None]
    if name in ("normal", "flow_fw", "flow_bw"):   # (H, W, C) float32 -> (C, H, W)
        return torch.from_numpy(np.ascontiguousarray(np.asarray(array, dtype=np.float32).transpose(2, 0, 1)))
    return torch.from_numpy(np.asarray(array, dtype=np.int64))  # instance, semantic: (H, W) int64


class FrameDataset(_TorchDataset):
    """The completed frames of a synthgen dataset as a map-style ``torch.utils.data.Dataset``.

    Parameters
    ----------
    path_or_dataset : path-like or synthgen.Dataset
        A dataset folder (opened with :func:`synthgen.open_dataset`) or an opened dataset.
    sequences : int or iterable of int, optional
        Keep only these sequences.
    hours : (float, float), optional
        Keep frames whose local time of day (hours) lies in ``[lo, hi]``; ``lo > hi`` wraps midnight.
    min_people : int, optional
        Keep frames with at least this many *visible* people.
    passes : sequence of str
        Image passes to read, among :data:`PASSES` (the default) and the extras of
        :data:`EXTRA_PASSES` the dataset was rendered with (``--passes``).  Unread
        passes cost no I/O and are absent from the item.
    transform : callable, optional
        ``transform(item) -> item``, applied to each item dict last (augmentation, cropping).

    Notes
    -----
    Frames are ordered by (sequence, frame), as :meth:`synthgen.Dataset.frames`
    returns them; ``len(ds)`` is the number of selected frames.  An item is a dict:

    =====================  ==================  =============  ==========================================
    key                    shape               dtype          content
    =====================  ==================  =============  ==========================================
    ``rgb``                (3, H, W)           float32        sRGB in [0, 1]
    ``depth``              (1, H, W)           float32        planar camera-z depth, metres; +inf = sky
    ``instance``           (H, W)              int64          person id, 0 = no person
    ``semantic``           (H, W)              int64          class id (``Dataset.class_map``)
    ``sky``                (1, H, W)           bool           True where depth is not finite
    ``roi``                (1, H, W)           bool           True where depth <= ``roi_max_depth``
    ``normal``             (3, H, W)           float32        unit normal, OpenCV camera axes (asked for)
    ``flow_fw``            (2, H, W)           float32        flow (u, v) to the next frame, px (asked for)
    ``flow_fw_valid``      (1, H, W)           bool           where ``flow_fw`` is valid (asked for)
    ``flow_bw``            (2, H, W)           float32        flow to the previous frame (asked for)
    ``flow_bw_valid``      (1, H, W)           bool           where ``flow_bw`` is valid (asked for)
    ``K``                  (3, 3)              float32        intrinsics, pixels (OpenCV)
    ``world_to_camera``    (4, 4)              float32        extrinsics, metres, OpenCV camera axes
    ``people``             list of dict                       per-person metadata (``meta["people"]``)
    ``key``                (int, int)                         (sequence, frame)
    =====================  ==================  =============  ==========================================

    Reading a missing or corrupt file raises :class:`synthgen.dataset.format.FormatError`
    (a :class:`synthgen.errors.DataError`) naming it.
    """

    def __init__(self, path_or_dataset: str | os.PathLike | Dataset, *,
                 sequences: int | Iterable[int] | None = None, hours: tuple[float, float] | None = None,
                 min_people: int | None = None, passes: Sequence[str] = PASSES,
                 transform: Callable[[dict[str, Any]], Any] | None = None) -> None:
        unknown = [p for p in passes if p not in PASSES + EXTRA_PASSES]
        if unknown:
            raise UsageError(f"passes {', '.join(map(repr, unknown))}: not among {', '.join(PASSES + EXTRA_PASSES)}")
        ds = path_or_dataset if isinstance(path_or_dataset, Dataset) else open_dataset(path_or_dataset)
        self.dataset = ds
        self.passes = tuple(passes)
        self.transform = transform
        self.frames = ds.frames(sequences, hours=hours, min_people=min_people)

    def __len__(self) -> int:
        return len(self.frames)

    def __getitem__(self, index: int) -> dict[str, Any]:
        frame = self.frames[index]
        try:
            item: dict[str, Any] = {name: _to_tensor(name, frame.read(name)) for name in self.passes}
            meta = frame.meta
        finally:
            frame.release()  # the Frame cache would otherwise keep every array read
        item["K"] = torch.tensor(meta["K"], dtype=torch.float32)
        item["world_to_camera"] = torch.tensor(meta["world_to_camera"], dtype=torch.float32)
        item["people"] = list(meta["people"])
        item["key"] = (frame.sequence, frame.index)
        return self.transform(item) if self.transform is not None else item


def collate_frames(items: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """``collate_fn`` for a ``DataLoader`` over :class:`FrameDataset`.

    Parameters
    ----------
    items : sequence of dict
        Items of :class:`FrameDataset` (after any ``transform``), all of one resolution.

    Returns
    -------
    dict
        Every tensor stacked along a new batch dimension B (``rgb`` (B, 3, H, W)
        float32, ``depth`` (B, 1, H, W) float32 metres, ``instance`` / ``semantic``
        (B, H, W) int64, ``sky`` / ``roi`` (B, 1, H, W) bool, ``K`` (B, 3, 3),
        ``world_to_camera`` (B, 4, 4)); everything else as a list of length B:
        ``people`` a list of per-frame lists of person dicts (their number varies
        per frame), ``key`` a list of (sequence, frame).
    """
    return {name: torch.stack([it[name] for it in items]) if torch.is_tensor(items[0][name])
            else [it[name] for it in items] for name in items[0]}
