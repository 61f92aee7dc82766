"""``../shared/real-samples/nyu_v2_labeled``: the 1449 NYU Depth v2 labeled pairs as files.

JPEG images and uint16 mm depth, the official 795 / 654 split in ``train.txt`` /
``test.txt``; frames flipped back to the official orientation, +19.6 mm
truncation bias correction (see :class:`NyuLabeledSource`).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from synthgen.errors import DataError, UsageError

from .checks import check_split, data_folder
from .decode import read_depth_file, read_rgb, valid_depth
from .sample import NYU_INTRINSICS, NYU_MAX_DEPTH, DepthSample, RegisteredSource

#: 8-bit source step of ``nyu_v2_labeled`` (10 m / 255) and the truncation half-step bias correction.
NYU_LABELED_STEP_M = 10.0 / 255.0
NYU_LABELED_BIAS_M = 0.0196


def _read_index_file(path: Path) -> np.ndarray:
    try:
        vals = [int(line) for line in path.read_text().split()]
    except ValueError:
        raise DataError(f"split {path}: not one integer index per line") from None
    return np.asarray(vals, dtype=np.int64)


def is_nyu_labeled(root: Path) -> bool:
    """A folder laid out like ``nyu_v2_labeled`` (``image_0.jpg``, ``depth_0.png``, ``train.txt``, ``test.txt``)."""
    return (root.is_dir() and (root / "train.txt").is_file() and (root / "test.txt").is_file()
            and (root / "image_0.jpg").is_file() and (root / "depth_0.png").is_file())


class NyuLabeledSource(RegisteredSource):
    """``../shared/real-samples/nyu_v2_labeled``: the 1449 NYU Depth v2 labeled pairs as files.

    Parameters
    ----------
    root : path-like
        Folder with ``image_{i}.jpg`` (640 x 480 RGB), ``depth_{i}.png`` (uint16 mm)
        and ``train.txt`` / ``test.txt`` (0-based indices, official 795 / 654 split).
    split : {"train", "test", "all"}
    bias_correction : bool
        Add :data:`NYU_LABELED_BIAS_M` (+19.6 mm, half an 8-bit step) to every
        measured depth (see below); default True.

    Conventions
    -----------
    * The stored frames are **mirrored left-right**; they are flipped back
      (``[:, ::-1]``) so that samples are in the official NYU orientation.
    * The depth came from 8-bit values ``v = floor(d * 25.5)`` (39.2 mm steps,
      truncation), so the stored ``round(v * 10000 / 255)`` mm is on average half
      a step *below* the true depth.  ``bias_correction`` adds 19.6 mm (the
      midpoint of the step), then clips to 10 m (the saturated 255 = 10 m pixels
      stay at 10 m, inside the usual 10 m evaluation cap).  Precision stays ~±20 mm.
    * Keys are ``nyu/NNNN`` with the 1-based MATLAB index (``i + 1``), the same as
      :class:`NyuMatSource`'s, so both loaders name a frame alike.
    * ``nyu_indices``: the 0-based labeled indices (for train/test leak checks).
    """

    kind = "nyu-labeled"
    default_max_depth = NYU_MAX_DEPTH
    detect = staticmethod(is_nyu_labeled)

    def __init__(self, root: str | os.PathLike, split: str = "all", bias_correction: bool = True) -> None:
        root = data_folder(root)
        check_split(split)
        if not is_nyu_labeled(root):
            raise UsageError(f"data {root}: not an nyu_v2_labeled folder (image_0.jpg, depth_0.png, train.txt, "
                             f"test.txt)")
        train, test = _read_index_file(root / "train.txt"), _read_index_file(root / "test.txt")
        self.indices = {"train": train, "test": test, "all": np.sort(np.concatenate([train, test]))}[split]
        if self.indices.size == 0:
            raise DataError(f"data {root}: split {split!r} is empty")
        self.root, self.split, self.bias_correction = root, split, bool(bias_correction)

    @property
    def nyu_indices(self) -> frozenset[int]:
        """The 0-based NYU labeled indices this source holds (for train/test leak checks)."""
        return frozenset(int(i) for i in self.indices)

    def __len__(self) -> int:
        return int(len(self.indices))

    def intrinsics(self, index: int) -> tuple[float, float, float, float]:
        """[fx, fy, cx, cy] at 640 x 480, official orientation (standard NYU colour camera)."""
        return NYU_INTRINSICS

    def load(self, index: int) -> DepthSample:
        i = int(self.indices[index])
        rgb_path, depth_path = self.root / f"image_{i}.jpg", self.root / f"depth_{i}.png"
        if not rgb_path.is_file() or not depth_path.is_file():
            raise DataError(f"data {self.root}: frame {i}: image_{i}.jpg or depth_{i}.png is missing")
        rgb = read_rgb(rgb_path)[:, ::-1]
        depth = read_depth_file(depth_path, "mm")[:, ::-1]
        if depth.shape != rgb.shape[:2]:
            raise DataError(f"data {self.root}: frame {i}: image and depth differ in size")
        if self.bias_correction:
            depth = np.where(depth > 0, np.minimum(depth + np.float32(NYU_LABELED_BIAS_M), NYU_MAX_DEPTH),
                             0.0).astype(np.float32)
        depth = np.ascontiguousarray(depth, dtype=np.float32)
        return DepthSample(rgb=np.ascontiguousarray(rgb), depth=depth, valid=valid_depth(depth),
                           key=f"nyu/{i + 1:04d}")
