"""Inputs of ``localize``: MOTChallenge boxes, frames (folder or video), intrinsics, pose, oracle depth.

Every reader raises :class:`synthgen.errors.UsageError` (a flag's value) or
:class:`~synthgen.errors.DataError` (a file's content) with one line, before anything is written.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator

import numpy as np

from synthgen.errors import DataError, UsageError

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff")
DEPTH_SUFFIXES = (".exr", ".npy", ".png")
#: MOTChallenge ground-truth class of a pedestrian (MOT17/MOT20 ``gt.txt`` column 8).
MOT_PEDESTRIAN = 1


@dataclass(frozen=True)
class Box:
    """One person box of one frame: 0-based ``frame`` index, track ``id`` (-1 = untracked),
    ``bbox`` ``[x0, y0, x1, y1]`` in continuous pixel coordinates (pixel centres at integers),
    ``visibility`` (gt.txt's 9th column, the visible fraction; NaN when not given)."""

    frame: int
    id: int
    bbox: tuple[float, float, float, float]
    conf: float
    visibility: float = math.nan


def read_mot(path: str | os.PathLike, min_conf: float | None = None) -> list[Box]:
    """Boxes of a MOTChallenge ``gt.txt`` / ``det.txt``.

    Rows are ``frame, id, bb_left, bb_top, bb_width, bb_height, conf, ...`` with 1-based frames
    and pixel indices (as ``synthgen export mot`` writes them: ``bb_left`` is the 1-based column of
    the leftmost pixel), so the continuous box is ``x0 = bb_left - 1.5``, ``x1 = x0 + bb_width``
    (likewise y).  A file with ids > 0 and a class column (``gt.txt``) keeps the rows with
    ``conf`` 1 (MOT's "consider" flag) and class 1 (pedestrian); a detection file (ids -1) keeps
    the rows with ``conf >= min_conf`` (default: all).
    """
    p = Path(path)
    if not p.is_file():
        raise UsageError(f"--boxes {p}: no such file")
    rows = []
    for n, line in enumerate(p.read_text().splitlines(), start=1):
        if not line.strip():
            continue
        try:
            vals = [float(v) for v in line.replace(" ", "").split(",")]
        except ValueError:
            raise DataError(f"{p}:{n}: not a MOTChallenge CSV row: {line[:60]!r}") from None
        if len(vals) < 7 or not all(math.isfinite(v) for v in vals[:7]):
            raise DataError(f"{p}:{n}: a MOTChallenge row has at least 7 numbers, got {line[:60]!r}")
        if vals[4] <= 0 or vals[5] <= 0 or vals[0] < 1:
            raise DataError(f"{p}:{n}: frame must be >= 1 and the box size positive: {line[:60]!r}")
        rows.append(vals)
    if not rows:
        raise DataError(f"{p}: no boxes")
    tracked = any(r[1] > 0 for r in rows)
    is_gt = tracked and all(len(r) >= 8 for r in rows) and all(r[6] in (0.0, 1.0) for r in rows)
    out = []
    for r in rows:
        if is_gt and (r[6] != 1.0 or int(r[7]) != MOT_PEDESTRIAN):
            continue
        if not is_gt and min_conf is not None and r[6] < min_conf:
            continue
        x0, y0 = r[2] - 1.5, r[3] - 1.5
        vis = r[8] if is_gt and len(r) >= 9 and math.isfinite(r[8]) else math.nan
        out.append(Box(int(r[0]) - 1, int(r[1]) if r[1] > 0 else -1, (x0, y0, x0 + r[4], y0 + r[5]), r[6], vis))
    if not out:
        raise DataError(f"{p}: no box passes the filters (gt: conf 1 and class 1; det: --min-conf)")
    return out


class FrameSource:
    """Frames of a folder of images (sorted by name) or of a video (OpenCV, else PyAV).

    ``size`` is ``(width, height)``; :meth:`__iter__` gives ``(index, rgb uint8 (H, W, 3))``.
    """

    def __init__(self, path: str | os.PathLike) -> None:
        self.path = Path(path)
        if self.path.is_dir():
            self.files = sorted(f for f in self.path.iterdir() if f.suffix.lower() in IMAGE_SUFFIXES)
            if not self.files:
                raise UsageError(f"input {self.path}: no images ({', '.join(IMAGE_SUFFIXES)})")
        elif self.path.is_file():
            self.files = None
        else:
            raise UsageError(f"input {self.path}: no such file or folder")
        first = next(iter(self), None)
        if first is None:
            raise DataError(f"input {self.path}: no readable frame")
        self.size = (first[1].shape[1], first[1].shape[0])

    def __iter__(self) -> Iterator[tuple[int, np.ndarray]]:
        import cv2

        if self.files is not None:
            for i, f in enumerate(self.files):
                img = cv2.imread(str(f), cv2.IMREAD_COLOR)
                if img is None:
                    raise DataError(f"{f}: not a readable image")
                yield i, np.ascontiguousarray(img[..., ::-1])
            return
        cap = cv2.VideoCapture(str(self.path))
        if cap.isOpened():
            i = 0
            while True:
                ok, img = cap.read()
                if not ok:
                    break
                yield i, np.ascontiguousarray(img[..., ::-1])
                i += 1
            cap.release()
            if i:
                return
        yield from self._pyav()

    def _pyav(self) -> Iterator[tuple[int, np.ndarray]]:
        try:
            import av
        except ImportError:
            raise DataError(f"input {self.path}: OpenCV cannot read it and PyAV is not installed") from None
        try:
            with av.open(str(self.path)) as container:
                for i, frame in enumerate(container.decode(video=0)):
                    yield i, frame.to_ndarray(format="rgb24")
        except av.error.FFmpegError as exc:  # type: ignore[attr-defined]
            raise DataError(f"input {self.path}: not a readable video ({exc})") from None


def intrinsics_from(width: int, height: int, hfov: float | None, K: str | None) -> np.ndarray:
    """(3, 3) ``K`` from ``--hfov DEG`` (centred, square pixels) or ``--K fx,fy,cx,cy``
    (or 9 numbers, or a JSON file)."""
    from ..camera import hfov_intrinsics, parse_intrinsics

    if (hfov is None) == (K is None):
        raise UsageError("give exactly one of --hfov DEG and --K fx,fy,cx,cy")
    return hfov_intrinsics(width, height, hfov) if hfov is not None else parse_intrinsics(K)


def read_pose(path: str | os.PathLike) -> np.ndarray:
    """``--pose FILE``: a JSON 4x4 ``world_from_camera`` (world z up, ground z = 0), bare or under that key."""
    p = Path(path)
    if not p.is_file():
        raise UsageError(f"--pose {p}: no such file")
    try:
        doc = json.loads(p.read_text())
    except json.JSONDecodeError as exc:
        raise DataError(f"--pose {p}: not valid JSON ({exc})") from None
    T = np.asarray(doc.get("world_from_camera") if isinstance(doc, dict) else doc, dtype=np.float64)
    if T.shape != (4, 4) or not np.all(np.isfinite(T)) or not np.allclose(T[3], [0, 0, 0, 1]):
        raise DataError(f"--pose {p}: expected a 4x4 world_from_camera matrix with last row 0 0 0 1")
    return T


class OracleDepth:
    """``--depth oracle DIR``: true depth maps, the k-th file (sorted) for the k-th frame.

    ``.exr`` (channel ``Z``, metres), ``.npy`` (metres) or a uint16 ``.png`` in 1/256 m (KITTI);
    non-finite or 0 = no measurement (NaN).
    """

    def __init__(self, folder: str | os.PathLike) -> None:
        self.folder = Path(folder)
        if not self.folder.is_dir():
            raise UsageError(f"--depth oracle {self.folder}: no such folder")
        self.files = sorted(f for f in self.folder.iterdir() if f.suffix.lower() in DEPTH_SUFFIXES)
        if not self.files:
            raise UsageError(f"--depth oracle {self.folder}: no depth files ({', '.join(DEPTH_SUFFIXES)})")

    def __len__(self) -> int:
        return len(self.files)

    def depth(self, index: int, shape: tuple[int, int]) -> np.ndarray:
        """(H, W) float32 metres of frame ``index``; NaN = no measurement."""
        from synthgen.dataset.people_v1 import read_depth_file

        if index >= len(self.files):
            raise DataError(f"--depth oracle {self.folder}: no depth file for frame {index + 1} "
                            f"({len(self.files)} files)")
        return read_depth_file(self.files[index], 1.0 / 256.0, shape)
