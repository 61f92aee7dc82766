"""The checks every data source makes of its arguments, written once.

Each raises :class:`synthgen.errors.UsageError` with one line naming the value,
before anything is read or written.
"""

from __future__ import annotations

import os
from pathlib import Path

from synthgen.errors import UsageError

#: The splits a source may be asked for; ``all`` is every frame (sources without a split have only it).
SPLITS = ("train", "test", "all")

#: Depth encodings of image files (pair folders): name -> (description, divisor to metres or None for float).
DEPTH_FORMATS: dict[str, tuple[str, float | None]] = {
    "mm": ("16-bit PNG, millimetres (NYU, ScanNet, nyu2_mini)", 1000.0),
    "tum": ("16-bit PNG, 1/5000 m (TUM RGB-D)", 5000.0),
    "kitti": ("16-bit PNG, 1/256 m (KITTI depth)", 256.0),
    "float": ("EXR or NPY holding metres as floats", None),
}


def check_depth_format(depth_format: str) -> str:
    """``depth_format`` itself when it is a key of :data:`DEPTH_FORMATS`."""
    if depth_format not in DEPTH_FORMATS:
        raise UsageError(f"depth format {depth_format!r}: must be one of {', '.join(DEPTH_FORMATS)}")
    return depth_format


def check_split(split: str) -> str:
    """``split`` itself when it is one of :data:`SPLITS`."""
    if split not in SPLITS:
        raise UsageError(f"split {split!r}: must be one of {', '.join(SPLITS)}")
    return split


def data_folder(path: str | os.PathLike) -> Path:
    """``path`` as a :class:`~pathlib.Path` when it is an existing folder."""
    root = Path(path)
    if not root.is_dir():
        raise UsageError(f"data {root}: {'not a directory' if root.exists() else 'no such directory'}")
    return root


def data_file(path: str | os.PathLike) -> Path:
    """``path`` as a :class:`~pathlib.Path` when it is an existing file."""
    path = Path(path)
    if not path.is_file():
        raise UsageError(f"data {path}: no such file")
    return path
