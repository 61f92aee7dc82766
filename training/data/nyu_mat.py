"""NYU Depth v2 labeled ``.mat`` (``nyu_depth_v2_labeled.mat``, MATLAB v7.3 = HDF5, read with h5py).

The official ``splits.mat`` (``trainNdxs`` / ``testNdxs``, 1-based, 795 / 654) gives
the train / test split.  Axis order: h5py shows MATLAB arrays with the axes
reversed, so in the file ``images`` is (N, 3, W, H) uint8 and ``depths`` is
(N, W, H) float metres (W = 640, H = 480).  Image i is
``images[i].transpose(2, 1, 0)`` -> (H, W, 3) and its depth ``depths[i].T`` -> (H, W).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from synthgen.errors import DataError, UsageError

from .checks import check_split, data_file
from .decode import decode_depth, valid_depth
from .sample import NYU_INTRINSICS, NYU_MAX_DEPTH, DepthSample, RegisteredSource


def _mat_vector(path: Path, key: str) -> np.ndarray:
    """A MATLAB vector from a v7.3 (HDF5) or older (scipy) ``.mat`` file, flattened to int64."""
    try:
        import h5py

        if h5py.is_hdf5(str(path)):
            with h5py.File(path, "r") as f:
                if key not in f:
                    raise DataError(f"splits {path}: no {key!r} (has {', '.join(sorted(f.keys()))})")
                return np.asarray(f[key][()]).astype(np.int64).ravel()
    except ImportError:
        raise UsageError("reading NYU .mat files needs h5py (pip install h5py)") from None
    try:
        from scipy.io import loadmat
    except ImportError:
        raise UsageError(f"splits {path}: not HDF5 (MATLAB < v7.3); reading it needs scipy") from None
    try:
        data = loadmat(str(path))
    except Exception as exc:
        raise DataError(f"splits {path}: not a readable .mat file ({exc})") from None
    if key not in data:
        raise DataError(f"splits {path}: no {key!r}")
    return np.asarray(data[key]).astype(np.int64).ravel()


class NyuMatSource(RegisteredSource):
    """NYU Depth v2 labeled ``.mat`` (``nyu_depth_v2_labeled.mat``, HDF5 v7.3) as a sample source.

    Parameters
    ----------
    path : path-like
        The labeled ``.mat`` file.
    split : {"train", "test", "all"}
        ``train`` / ``test``: the official split (795 / 654 images) from
        ``splits.mat``; ``all``: every image in file order.
    splits_path : path-like, optional
        ``splits.mat`` with ``trainNdxs`` / ``testNdxs`` (1-based MATLAB indices);
        default: ``splits.mat`` next to ``path``.  Required for train / test.
    depth_key : str
        ``"depths"`` (in-painted, every pixel valid) or ``"rawDepths"`` (0 = missing).

    Layout (as h5py shows it; MATLAB's axes reversed)
    -------------------------------------------------
    ``images``: (N, 3, W, H) uint8 -> sample ``rgb = images[i].transpose(2, 1, 0)`` (H, W, 3);
    ``depths``: (N, W, H) float metres -> sample ``depth = depths[i].T`` (H, W).
    Keys are ``"nyu/NNNN"`` with the 1-based MATLAB index.
    """

    kind = "nyu-mat"
    default_max_depth = NYU_MAX_DEPTH
    @staticmethod
    def detect(path: Path) -> bool:
        """Any ``.mat`` file."""
        return path.is_file() and path.suffix.lower() == ".mat"

    @classmethod
    def open(cls, path: str | os.PathLike, split: str, *, splits_path: str | os.PathLike | None = None,
             **_: Any) -> "NyuMatSource":
        """The file with ``split`` from ``splits_path`` (default: ``splits.mat`` next to it)."""
        return cls(path, split, splits_path)

    def __init__(self, path: str | os.PathLike, split: str = "all", splits_path: str | os.PathLike | None = None,
                 depth_key: str = "depths") -> None:
        path = data_file(path)
        try:
            import h5py
        except ImportError:
            raise UsageError("reading NYU .mat files needs h5py (pip install h5py)") from None
        if not h5py.is_hdf5(str(path)):
            raise DataError(f"data {path}: not an HDF5 (MATLAB v7.3) .mat file")
        check_split(split)
        with h5py.File(path, "r") as f:
            for key in ("images", depth_key):
                if key not in f:
                    raise DataError(f"data {path}: no {key!r} dataset (has {', '.join(sorted(f.keys()))})")
            n, c = f["images"].shape[:2]
            if f["images"].ndim != 4 or c != 3 or f[depth_key].shape != (n, *f["images"].shape[2:]):
                raise DataError(f"data {path}: images {f['images'].shape} / {depth_key} {f[depth_key].shape} "
                                f"are not (N, 3, W, H) / (N, W, H)")
        self.path, self.split, self.depth_key, self.n_total = path, split, depth_key, int(n)
        self.root = path
        if split == "all":
            self.indices = np.arange(1, n + 1)
        else:
            sp = Path(splits_path) if splits_path is not None else path.with_name("splits.mat")
            if not sp.is_file():
                raise UsageError(f"splits {sp}: no such file (the official NYU splits.mat is needed "
                                 f"for split {split!r}; or use split 'all')")
            self.indices = _mat_vector(sp, "trainNdxs" if split == "train" else "testNdxs")
            if self.indices.size == 0 or self.indices.min() < 1 or self.indices.max() > n:
                raise DataError(f"splits {sp}: indices outside 1..{n} (they are 1-based)")
        self._file: Any = None

    def __len__(self) -> int:
        return int(len(self.indices))

    def _h5(self) -> Any:
        if self._file is None:  # opened lazily (and per process: DataLoader workers fork)
            import h5py

            self._file = h5py.File(self.path, "r")
        return self._file

    def __getstate__(self) -> dict[str, Any]:
        return {k: (None if k == "_file" else v) for k, v in self.__dict__.items()}

    @property
    def nyu_indices(self) -> frozenset[int]:
        """The 0-based NYU labeled indices this source holds (for train/test leak checks)."""
        return frozenset(int(i) - 1 for i in self.indices)

    def intrinsics(self, index: int) -> tuple[float, float, float, float]:
        """[fx, fy, cx, cy] at 640 x 480 (the standard NYU colour camera)."""
        return NYU_INTRINSICS

    def load(self, index: int) -> DepthSample:
        """Image ``indices[index]`` (1-based) with the axes put right."""
        i = int(self.indices[index]) - 1
        f = self._h5()
        rgb = np.ascontiguousarray(np.asarray(f["images"][i]).transpose(2, 1, 0), dtype=np.uint8)
        depth = np.ascontiguousarray(np.asarray(f[self.depth_key][i], dtype=np.float32).T)
        depth = decode_depth(depth, "float")
        return DepthSample(rgb=rgb, depth=depth, valid=valid_depth(depth), key=f"nyu/{i + 1:04d}")
