"""Real RGB-D data as :class:`training.data.SampleSource`: NYU Depth v2 (``.mat`` or the labeled folder),
outdoor LiDAR frames, image-pair folders.

Every source returns the synthetic loader's sample structure,
:class:`training.data.DepthSample` ``(rgb (H, W, 3) uint8, depth (H, W) float32
metres, valid (H, W) bool, key)``, so training, evaluation and the experiment
treat real and synthetic data alike.  Depth 0 (and non-finite values) means "no
measurement": ``valid`` is False there and such pixels never enter a loss or a
metric.  Resizing to the training size happens later, in
:class:`training.data.DepthDataset` (nearest neighbour for depth and valid).

Sources
-------
:class:`NyuMatSource`
    ``nyu_depth_v2_labeled.mat`` (MATLAB v7.3 = HDF5, read with h5py) and the
    official ``splits.mat`` (``trainNdxs`` / ``testNdxs``, 1-based, 795 / 654).
    Axis order: h5py shows MATLAB arrays with the axes reversed, so in the file
    ``images`` is (N, 3, W, H) uint8 and ``depths`` is (N, W, H) float metres
    (W = 640, H = 480).  Image i is ``images[i].transpose(2, 1, 0)`` -> (H, W, 3)
    and its depth ``depths[i].T`` -> (H, W).
:class:`PairSource`
    A folder of RGB / depth image pairs, paired by a filename pattern with an
    ``{id}`` placeholder (``image_{id}.png`` + ``depth_{id}.png``, or
    ``rgb/{id}.png`` + ``depth/{id}.png``, ...) and a depth encoding
    (:data:`DEPTH_FORMATS`).
:class:`NyuLabeledSource`
    ``../shared/real-samples/nyu_v2_labeled`` (1449 JPEG / uint16 mm pairs, official
    795 / 654 split in ``train.txt`` / ``test.txt``; frames flipped back to the official
    orientation, +19.6 mm truncation bias correction).
:class:`LidarSource`
    ``../shared/real-samples/outdoor_lidar`` (30 outdoor frames, sparse LiDAR depth in
    1/256 m, 0 = invalid, ``intrinsics.json``).
:func:`nyu_mini`
    ``../shared/real-samples/nyu2_mini`` (10 NYU pairs, uint16 mm) with the
    fixed split used by the experiment: ids 0-5 train, 6-9 test.

:func:`open_source` picks one from ``--data-kind`` (or auto-detects it).
"""

from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Any, Sequence

import cv2
import numpy as np

from synthgen.errors import DataError, UsageError

from .data import DepthSample

#: Depth encodings of image-pair folders: name -> (description, divisor to metres or None for float).
DEPTH_FORMATS: dict[str, tuple[str, float | None]] = {
    "mm": ("16-bit PNG, millimetres (NYU, ScanNet, nyu2_mini)", 1000.0),
    "tum": ("16-bit PNG, 1/5000 m (TUM RGB-D)", 5000.0),
    "kitti": ("16-bit PNG, 1/256 m (KITTI depth)", 256.0),
    "float": ("EXR or NPY holding metres as floats", None),
}

#: Pair patterns tried by auto-detection (rgb pattern, depth pattern).
PAIR_PATTERNS: tuple[tuple[str, str], ...] = (
    ("image_{id}.png", "depth_{id}.png"),
    ("rgb/{id}.png", "depth/{id}.png"),
    ("rgb/{id}.jpg", "depth/{id}.png"),
    ("image/{id}.png", "depth/{id}.png"),
    ("{id}_rgb.png", "{id}_depth.png"),
)

#: Fixed nyu2_mini split: ids 0-5 train, 6-9 test.
NYU_MINI_SPLIT = {"train": ("0", "1", "2", "3", "4", "5"), "test": ("6", "7", "8", "9")}

NYU_MAX_DEPTH = 10.0
DATA_KINDS = ("auto", "synthgen", "nyu-mat", "nyu-labeled", "lidar", "pairs", "nyu-mini")
SPLITS = ("train", "test", "all")


# ----------------------------------------------------------------------------- depth decoding

def decode_depth(raw: np.ndarray, depth_format: str) -> np.ndarray:
    """Raw depth image -> (H, W) float32 metres, 0 where there is no measurement.

    Parameters
    ----------
    raw : (H, W) array
        As read from the file: uint16 for ``mm`` / ``tum`` / ``kitti``, float for ``float``.
    depth_format : str
        A key of :data:`DEPTH_FORMATS`.

    Returns
    -------
    (H, W) float32 metres; invalid (0, negative, NaN, inf) pixels are 0.
    """
    if depth_format not in DEPTH_FORMATS:
        raise UsageError(f"depth format {depth_format!r}: must be one of {', '.join(DEPTH_FORMATS)}")
    raw = np.asarray(raw)
    if raw.ndim == 3:  # a 16-bit PNG saved with 3 identical channels, or a multi-channel EXR
        raw = raw[..., 0]
    divisor = DEPTH_FORMATS[depth_format][1]
    if divisor is not None:
        if raw.dtype.kind not in "ui":
            raise UsageError(f"depth format {depth_format!r} expects an integer (16-bit) image, got {raw.dtype}")
        depth = raw.astype(np.float32) / np.float32(divisor)
    else:
        depth = raw.astype(np.float32)
    with np.errstate(invalid="ignore"):
        depth[~np.isfinite(depth) | (depth < 0)] = 0.0
    return depth


def valid_depth(depth: np.ndarray) -> np.ndarray:
    """(H, W) bool: finite and > 0 (0 = no measurement)."""
    with np.errstate(invalid="ignore"):
        return np.isfinite(depth) & (depth > 0)


def read_depth_file(path: Path, depth_format: str) -> np.ndarray:
    """Read and decode one depth file (PNG via ``cv2.IMREAD_UNCHANGED``, EXR, NPY)."""
    suffix = path.suffix.lower()
    if suffix == ".npy":
        raw = np.load(path, allow_pickle=False)
    elif suffix == ".exr":
        raw = _read_exr(path)
    else:
        raw = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)  # IMREAD_GRAYSCALE would truncate to 8 bits
        if raw is None:
            raise DataError(f"depth {path}: not a readable image")
    if depth_format != "float" and suffix in (".npy", ".exr") and np.asarray(raw).dtype.kind == "f":
        raise UsageError(f"depth {path}: holds floats; use --depth-format float")
    if depth_format == "float" and np.asarray(raw).dtype.kind in "ui":
        raise UsageError(f"depth {path}: holds integers ({np.asarray(raw).dtype}); pick mm, tum or kitti")
    return decode_depth(raw, depth_format)


def _read_exr(path: Path) -> np.ndarray:
    """First usable channel (``Z``, ``Y``, ``R``, else any) of an EXR as float32."""
    import OpenEXR

    try:
        with OpenEXR.File(str(path)) as f:
            channels = f.channels()
            for name in ("Z", "Y", "R", "depth", *sorted(channels)):
                if name in channels:
                    return np.asarray(channels[name].pixels, dtype=np.float32)
    except Exception as exc:
        raise DataError(f"depth {path}: not a readable EXR ({exc})") from None
    raise DataError(f"depth {path}: EXR without channels")


def read_rgb(path: Path) -> np.ndarray:
    """(H, W, 3) uint8 RGB (8-bit; 16-bit images are scaled down)."""
    img = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if img is None:
        raise DataError(f"image {path}: not a readable image")
    if img.dtype == np.uint16:
        img = (img // 257).astype(np.uint8)
    if img.ndim == 2:
        img = np.repeat(img[..., None], 3, axis=2)
    return np.ascontiguousarray(img[..., 2::-1] if img.shape[2] >= 3 else np.repeat(img[..., :1], 3, axis=2))


# ----------------------------------------------------------------------------- NYU .mat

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


class NyuMatSource:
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

    def __init__(self, path: str | os.PathLike, split: str = "all", splits_path: str | os.PathLike | None = None,
                 depth_key: str = "depths") -> None:
        path = Path(path)
        if not path.is_file():
            raise UsageError(f"data {path}: no such file")
        try:
            import h5py
        except ImportError:
            raise UsageError("reading NYU .mat files needs h5py (pip install h5py)") from None
        if not h5py.is_hdf5(str(path)):
            raise DataError(f"data {path}: not an HDF5 (MATLAB v7.3) .mat file")
        if split not in SPLITS:
            raise UsageError(f"split {split!r}: must be one of {', '.join(SPLITS)}")
        with h5py.File(path, "r") as f:
            for key in ("images", depth_key):
                if key not in f:
                    raise DataError(f"data {path}: no {key!r} dataset (has {', '.join(sorted(f.keys()))})")
            n, c = f["images"].shape[:2]
            if f["images"].ndim != 4 or c != 3 or f[depth_key].shape != (n, *f["images"].shape[2:]):
                raise DataError(f"data {path}: images {f['images'].shape} / {depth_key} {f[depth_key].shape} "
                                f"are not (N, 3, W, H) / (N, W, H)")
        self.path, self.split, self.depth_key, self.n_total = path, split, depth_key, int(n)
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

    def load(self, index: int) -> DepthSample:
        """Image ``indices[index]`` (1-based) with the axes put right."""
        i = int(self.indices[index]) - 1
        f = self._h5()
        rgb = np.ascontiguousarray(np.asarray(f["images"][i]).transpose(2, 1, 0), dtype=np.uint8)
        depth = np.ascontiguousarray(np.asarray(f[self.depth_key][i], dtype=np.float32).T)
        depth = decode_depth(depth, "float")
        return DepthSample(rgb=rgb, depth=depth, valid=valid_depth(depth), key=f"nyu/{i + 1:04d}")


# ----------------------------------------------------------------------------- image pairs

def _pattern_regex(pattern: str) -> re.Pattern[str]:
    if pattern.count("{id}") != 1:
        raise UsageError(f"pair pattern {pattern!r}: needs exactly one {{id}} placeholder")
    head, tail = pattern.split("{id}")
    return re.compile("^" + re.escape(head) + "(?P<id>.+?)" + re.escape(tail) + "$")


def _natural_key(s: str) -> tuple:
    return tuple(int(t) if t.isdigit() else t for t in re.split(r"(\d+)", s))


def find_pairs(root: Path, rgb_pattern: str, depth_pattern: str) -> list[tuple[str, Path, Path]]:
    """``[(id, rgb_path, depth_path)]`` in natural id order; ids without a depth file are dropped."""
    rx = _pattern_regex(rgb_pattern)
    _pattern_regex(depth_pattern)
    glob = rgb_pattern.replace("{id}", "*")
    out = []
    for p in root.glob(glob):
        rel = p.relative_to(root).as_posix()
        m = rx.match(rel)
        if m is None:
            continue
        d = root / depth_pattern.replace("{id}", m["id"])
        if d.is_file():
            out.append((m["id"], p, d))
    return sorted(out, key=lambda t: _natural_key(t[0]))


def detect_pair_pattern(root: Path) -> tuple[str, str] | None:
    """The first of :data:`PAIR_PATTERNS` that finds at least one pair in ``root``."""
    for rgb, depth in PAIR_PATTERNS:
        if find_pairs(root, rgb, depth):
            return rgb, depth
    return None


class PairSource:
    """A folder of RGB / depth image pairs as a sample source.

    Parameters
    ----------
    root : path-like
    rgb_pattern, depth_pattern : str, optional
        Paths relative to ``root`` with one ``{id}`` placeholder, e.g.
        ``"image_{id}.png"`` / ``"depth_{id}.png"`` or ``"rgb/{id}.png"`` /
        ``"depth/{id}.png"``.  Default: the first of :data:`PAIR_PATTERNS` that matches.
    depth_format : str
        ``mm`` (uint16 / 1000), ``tum`` (uint16 / 5000), ``kitti`` (uint16 / 256) or
        ``float`` (EXR / NPY metres).  0 = invalid in all of them.
    ids : sequence of str, optional
        Keep only these ids (in this order); e.g. a fixed train / test split.
    max_depth : float
        Default encoding ``max_depth`` for training on this data (metres).
    name : str
        ``kind`` reported in logs.

    Keys are the ids.
    """

    def __init__(self, root: str | os.PathLike, rgb_pattern: str | None = None, depth_pattern: str | None = None,
                 depth_format: str = "mm", ids: Sequence[str] | None = None, max_depth: float = NYU_MAX_DEPTH,
                 name: str = "pairs") -> None:
        root = Path(root)
        if not root.is_dir():
            raise UsageError(f"data {root}: no such directory")
        if depth_format not in DEPTH_FORMATS:
            raise UsageError(f"depth format {depth_format!r}: must be one of {', '.join(DEPTH_FORMATS)}")
        if (rgb_pattern is None) != (depth_pattern is None):
            raise UsageError("give both the rgb and the depth pair pattern, or neither")
        if rgb_pattern is None:
            found = detect_pair_pattern(root)
            if found is None:
                raise UsageError(f"data {root}: no RGB/depth pairs found (tried "
                                 f"{', '.join(f'{a} + {b}' for a, b in PAIR_PATTERNS)}; set the patterns)")
            rgb_pattern, depth_pattern = found
        pairs = find_pairs(root, rgb_pattern, depth_pattern)
        if ids is not None:
            by_id = {p[0]: p for p in pairs}
            missing = [i for i in ids if i not in by_id]
            if missing:
                raise UsageError(f"data {root}: no pair for id(s) {', '.join(missing)}")
            pairs = [by_id[i] for i in ids]
        if not pairs:
            raise UsageError(f"data {root}: no pairs match {rgb_pattern} + {depth_pattern}")
        self.root, self.rgb_pattern, self.depth_pattern = root, rgb_pattern, depth_pattern
        self.depth_format, self.pairs, self.default_max_depth, self.kind = depth_format, pairs, max_depth, name

    def __len__(self) -> int:
        return len(self.pairs)

    def load(self, index: int) -> DepthSample:
        key, rgb_path, depth_path = self.pairs[index]
        rgb = read_rgb(rgb_path)
        depth = read_depth_file(depth_path, self.depth_format)
        if depth.shape != rgb.shape[:2]:
            raise DataError(f"pair {key}: image {rgb.shape[1]}x{rgb.shape[0]} and depth "
                            f"{depth.shape[1]}x{depth.shape[0]} differ in size")
        return DepthSample(rgb=rgb, depth=depth, valid=valid_depth(depth), key=key)


def is_nyu_mini(root: Path) -> bool:
    """A folder laid out like ``nyu2_mini`` (``image_N.png`` / ``depth_N.png`` + ``nyu2_mini_test.csv``)."""
    return root.is_dir() and ((root / "nyu2_mini_test.csv").is_file() or root.name.startswith("nyu2_mini")) \
        and (root / "image_0.png").is_file()


def nyu_mini(root: str | os.PathLike, split: str = "all") -> PairSource:
    """The bundled 10-pair NYU sample (uint16 mm) with the fixed split :data:`NYU_MINI_SPLIT`.

    ``train``: ids 0-5 (6 images), ``test``: ids 6-9 (4 images), ``all``: 0-9.
    """
    if split not in SPLITS:
        raise UsageError(f"split {split!r}: must be one of {', '.join(SPLITS)}")
    ids = NYU_MINI_SPLIT["train"] + NYU_MINI_SPLIT["test"] if split == "all" else NYU_MINI_SPLIT[split]
    return PairSource(root, "image_{id}.png", "depth_{id}.png", "mm", ids=ids, name="nyu-mini")


# ----------------------------------------------------------------------------- NYU labeled folder, outdoor LiDAR

#: NYU colour-camera intrinsics [fx, fy, cx, cy] at 640 x 480 in the *official* orientation.
NYU_INTRINSICS = (518.86, 519.47, 325.58, 253.74)
#: 8-bit source step of ``nyu_v2_labeled`` (10 m / 255) and the truncation half-step bias correction.
NYU_LABELED_STEP_M = 10.0 / 255.0
NYU_LABELED_BIAS_M = 0.0196
#: ``nyu2_mini`` image_k is NYU labeled frame NYU_MINI_INDICES[k] (0-based; the first 10 official test frames).
NYU_MINI_INDICES = (0, 1, 8, 13, 14, 15, 16, 17, 20, 27)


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


class NyuLabeledSource:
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

    def __init__(self, root: str | os.PathLike, split: str = "all", bias_correction: bool = True) -> None:
        root = Path(root)
        if not root.is_dir():
            raise UsageError(f"data {root}: no such directory")
        if split not in SPLITS:
            raise UsageError(f"split {split!r}: must be one of {', '.join(SPLITS)}")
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


#: outdoor_lidar fixed split: DDAD scene 01 (9 frames) train; DDAD scene 02 and KITTI (21 frames) test.
LIDAR_TRAIN_PREFIX = "ddad_s01_"
LIDAR_MAX_DEPTH = 80.0


def is_lidar(root: Path) -> bool:
    """A folder laid out like ``outdoor_lidar`` (``intrinsics.json`` + ``{name}_rgb.*`` / ``{name}_depth.png``)."""
    return root.is_dir() and (root / "intrinsics.json").is_file() and any(root.glob("*_depth.png"))


class LidarSource:
    """``../shared/real-samples/outdoor_lidar``: outdoor frames with sparse LiDAR depth (KITTI convention).

    ``{name}_rgb.jpg`` or ``.png`` + ``{name}_depth.png`` (uint16, 1/256 m, 0 = no
    measurement -> invalid) + ``intrinsics.json`` (``{name: [fx, fy, cx, cy]}`` at the
    stored size).  Keys are the names.  Split (fixed, by scene): ``train`` = the 9
    DDAD scene-01 frames, ``test`` = the 18 DDAD scene-02 and 3 KITTI frames,
    ``all`` = all 30 (what the zero-shot evaluation uses).  The depth is camera z
    (planar), 3-230 m; :data:`LIDAR_MAX_DEPTH` (80 m, the KITTI cap) is the
    default evaluation cap.
    """

    kind = "lidar"
    default_max_depth = LIDAR_MAX_DEPTH

    def __init__(self, root: str | os.PathLike, split: str = "all") -> None:
        import json

        root = Path(root)
        if not root.is_dir():
            raise UsageError(f"data {root}: no such directory")
        if split not in SPLITS:
            raise UsageError(f"split {split!r}: must be one of {', '.join(SPLITS)}")
        if not is_lidar(root):
            raise UsageError(f"data {root}: not an outdoor_lidar folder (intrinsics.json + NAME_depth.png)")
        try:
            intr = json.loads((root / "intrinsics.json").read_text())
        except (OSError, ValueError) as exc:
            raise DataError(f"data {root}: intrinsics.json is not readable JSON ({exc})") from None
        pairs = []
        for d in sorted(root.glob("*_depth.png"), key=lambda p: _natural_key(p.name)):
            name = d.name[: -len("_depth.png")]
            rgb = next((root / f"{name}_rgb{ext}" for ext in (".jpg", ".png") if (root / f"{name}_rgb{ext}").is_file()),
                       None)
            if rgb is None:
                continue
            if name not in intr:
                raise DataError(f"data {root}: {name} has no entry in intrinsics.json")
            if split == "all" or (name.startswith(LIDAR_TRAIN_PREFIX)) == (split == "train"):
                pairs.append((name, rgb, d))
        if not pairs:
            raise UsageError(f"data {root}: no {split} pairs NAME_rgb.jpg|png + NAME_depth.png")
        self.root, self.split, self.pairs = root, split, pairs
        self._intrinsics = {k: tuple(float(x) for x in v) for k, v in intr.items()}

    def __len__(self) -> int:
        return len(self.pairs)

    def intrinsics(self, index: int) -> tuple[float, float, float, float]:
        """[fx, fy, cx, cy] at the stored image size."""
        return self._intrinsics[self.pairs[index][0]]  # type: ignore[return-value]

    def load(self, index: int) -> DepthSample:
        key, rgb_path, depth_path = self.pairs[index]
        rgb = read_rgb(rgb_path)
        depth = read_depth_file(depth_path, "kitti")
        if depth.shape != rgb.shape[:2]:
            raise DataError(f"pair {key}: image {rgb.shape[1]}x{rgb.shape[0]} and depth "
                            f"{depth.shape[1]}x{depth.shape[0]} differ in size")
        return DepthSample(rgb=rgb, depth=depth, valid=valid_depth(depth), key=key)


def nyu_labeled_indices(source: Any) -> frozenset[int]:
    """0-based NYU labeled indices a source holds (empty for non-NYU data)."""
    if isinstance(source, NyuLabeledSource):
        return source.nyu_indices
    if isinstance(source, NyuMatSource):
        return frozenset(int(i) - 1 for i in source.indices)
    if getattr(source, "kind", None) == "nyu-mini":
        return frozenset(NYU_MINI_INDICES[int(p[0])] for p in source.pairs if str(p[0]).isdigit()
                         and int(p[0]) < len(NYU_MINI_INDICES))
    return frozenset()


def check_no_overlap(train: Any, test: Any, what: str = "training") -> None:
    """:class:`UsageError` when ``train`` and ``test`` share NYU labeled frames.

    nyu2_mini holds the first 10 official NYU *test* frames (indices 0, 1, 8, ...),
    so training on it and testing on the NYU test split (labeled folder or .mat) is refused.
    """
    common = nyu_labeled_indices(train) & nyu_labeled_indices(test)
    if common:
        kinds = f"{getattr(train, 'kind', '?')} {what} data and {getattr(test, 'kind', '?')} test data"
        raise UsageError(f"{kinds} share {len(common)} NYU frame(s) (0-based {', '.join(map(str, sorted(common)[:10]))}"
                         f"{', ...' if len(common) > 10 else ''}): nyu2_mini is the first 10 NYU test frames; "
                         f"never train on it when testing on the NYU test split")


# ----------------------------------------------------------------------------- dispatch

def detect_kind(path: str | os.PathLike) -> str:
    """``synthgen`` (``dataset.json``), ``nyu-mat`` (a ``.mat`` file), ``nyu-labeled`` (``train.txt`` +
    ``test.txt`` + ``image_0.jpg``), ``lidar`` (``intrinsics.json`` + ``*_depth.png``), ``nyu-mini`` or ``pairs``."""
    p = Path(path)
    if p.is_file():
        if p.suffix.lower() == ".mat":
            return "nyu-mat"
        raise UsageError(f"data {p}: a file that is not a .mat (expected a dataset folder or an NYU .mat)")
    if not p.exists():
        raise UsageError(f"data {p}: no such file or directory")
    if (p / "dataset.json").is_file():
        return "synthgen"
    if is_nyu_labeled(p):
        return "nyu-labeled"
    if is_lidar(p):
        return "lidar"
    if is_nyu_mini(p):
        return "nyu-mini"
    if detect_pair_pattern(p) is not None:
        return "pairs"
    raise UsageError(f"data {p}: not a synthgen dataset, an NYU .mat or a folder of RGB/depth pairs")


def open_source(path: str | os.PathLike, kind: str = "auto", split: str | None = None, *,
                rgb_pattern: str | None = None, depth_pattern: str | None = None, depth_format: str = "mm",
                splits_path: str | os.PathLike | None = None) -> Any:
    """Open any supported data as a :class:`training.data.SampleSource`.

    Parameters
    ----------
    path : path-like
    kind : {"auto", "synthgen", "nyu-mat", "nyu-labeled", "lidar", "pairs", "nyu-mini"}
    split : {"train", "test", "all"} or None
        For ``nyu-mat`` / ``nyu-labeled`` (official split), ``lidar`` (by scene, see
        :class:`LidarSource`) and ``nyu-mini`` (ids 0-5 / 6-9).  None:
        ``all``.  Synthgen data and plain pair folders only have ``all``.
    rgb_pattern, depth_pattern, depth_format
        For ``pairs`` (see :class:`PairSource`).
    splits_path
        For ``nyu-mat``: ``splits.mat`` (default: next to the ``.mat``).
    """
    if kind not in DATA_KINDS:
        raise UsageError(f"data kind {kind!r}: must be one of {', '.join(DATA_KINDS)}")
    if split is not None and split not in SPLITS:
        raise UsageError(f"split {split!r}: must be one of {', '.join(SPLITS)}")
    kind = detect_kind(path) if kind == "auto" else kind
    if kind == "synthgen":
        from .data import SynthgenSource

        if split not in (None, "all"):
            raise UsageError(f"split {split!r}: synthgen datasets have no split (use another dataset folder)")
        return SynthgenSource(path)
    if kind == "nyu-mat":
        return NyuMatSource(path, split or "all", splits_path)
    if kind == "nyu-mini":
        return nyu_mini(path, split or "all")
    if kind == "nyu-labeled":
        return NyuLabeledSource(path, split or "all")
    if kind == "lidar":
        return LidarSource(path, split or "all")
    if split not in (None, "all"):
        raise UsageError(f"split {split!r}: a pairs folder has no split (use separate folders)")
    return PairSource(path, rgb_pattern, depth_pattern, depth_format)
