"""Reading synthgen datasets: ``open_dataset(path)`` -> sequences -> frames -> lazy arrays.

No torch here: training code wraps :class:`Frame` in its own ``Dataset``.

Example
-------
>>> ds = open_dataset("out/demo")                      # doctest: +SKIP
>>> frame = ds.frames()[0]                             # doctest: +SKIP
>>> frame.depth.shape, frame.depth.dtype               # doctest: +SKIP
((240, 320), dtype('float32'))
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any, Callable, Iterable, Iterator

import numpy as np

from synthgen.dataset import format as fmt


@dataclass(frozen=True)
class Frame:
    """One rendered frame.  Arrays are read from disk on first access and cached.

    Attributes
    ----------
    root : Path
        Dataset folder.
    sequence, index : int
        Sequence number and frame number within it.
    """

    root: Path
    sequence: int
    index: int
    _cache: dict = field(default_factory=dict, compare=False, repr=False)

    @property
    def key(self) -> str:
        """``"SSSS/FFFFFF"``."""
        return fmt.frame_key(self.sequence, self.index)

    def path(self, name: str) -> Path:
        """File of pass ``name`` (``rgb``, ``depth``, ..., or ``meta``)."""
        return fmt.pass_path(self.root, self.sequence, self.index, name)

    def read(self, name: str) -> Any:
        """Read (and cache) pass ``name``; raises :class:`synthgen.dataset.format.FormatError`."""
        if name not in self._cache:
            self._cache[name] = fmt.read_pass(self.root, self.sequence, self.index, name)
        return self._cache[name]

    @property
    def rgb(self) -> np.ndarray:
        """(H, W, 3) uint8 sRGB."""
        return self.read("rgb")

    @property
    def depth(self) -> np.ndarray:
        """(H, W) float32 planar depth in metres; +inf for sky."""
        return self.read("depth")

    @property
    def instance(self) -> np.ndarray:
        """(H, W) uint16 person ids, 0 = none."""
        return self.read("instance")

    @property
    def semantic(self) -> np.ndarray:
        """(H, W) uint8 class ids."""
        return self.read("semantic")

    @property
    def sky(self) -> np.ndarray:
        """(H, W) uint8, 255 = sky."""
        return self.read("sky")

    @property
    def roi(self) -> np.ndarray:
        """(H, W) uint8, 255 = finite depth <= roi_max_depth."""
        return self.read("roi")

    @property
    def normal(self) -> np.ndarray:
        """(H, W, 3) float32 unit surface normals, OpenCV camera axes, 0 for sky (``--passes normal``)."""
        return self.read("normal")

    @property
    def flow_fw(self) -> np.ndarray:
        """(H, W, 2) float32 optical flow to the next frame, pixels (u, v) (``--passes flow``)."""
        return self.read("flow_fw")

    @property
    def flow_fw_valid(self) -> np.ndarray:
        """(H, W) bool: where :attr:`flow_fw` is valid (seen in the next frame)."""
        return self.read("flow_fw_valid") > 0

    @property
    def flow_bw(self) -> np.ndarray:
        """(H, W, 2) float32 optical flow to the previous frame, pixels (``--passes flow``)."""
        return self.read("flow_bw")

    @property
    def flow_bw_valid(self) -> np.ndarray:
        """(H, W) bool: where :attr:`flow_bw` is valid (seen in the previous frame)."""
        return self.read("flow_bw_valid") > 0

    @property
    def meta(self) -> dict[str, Any]:
        """Per-frame metadata (K, world_to_camera, time_of_day, sun, seed, people)."""
        return self.read("meta")

    @property
    def K(self) -> np.ndarray:
        """(3, 3) float64 intrinsics in pixels (OpenCV)."""
        return np.asarray(self.meta["K"], dtype=np.float64)

    @property
    def dist(self) -> np.ndarray:
        """(5,) float64 lens distortion ``[k1, k2, p1, p2, k3]`` of :attr:`K` (OpenCV); zeros unless
        the dataset was rendered with ``--camera cctv``."""
        return np.asarray(self.meta.get("dist", [0.0] * 5), dtype=np.float64)

    @property
    def world_to_camera(self) -> np.ndarray:
        """(4, 4) float64 extrinsics, OpenCV camera axes."""
        return np.asarray(self.meta["world_to_camera"], dtype=np.float64)

    def release(self) -> None:
        """Drop cached arrays (keeps memory flat when streaming many frames)."""
        self._cache.clear()


class Dataset:
    """A synthgen dataset folder.  Create with :func:`open_dataset`."""

    def __init__(self, root: str | os.PathLike) -> None:
        self.root = Path(root)
        self.header = fmt.read_header(self.root)
        self._entries = fmt.read_manifest(self.root)

    @cached_property
    def class_map(self) -> dict[int, str]:
        """Semantic id -> class name."""
        return {int(k): v for k, v in self.header["class_map"].items()}

    @property
    def roi_max_depth(self) -> float:
        """Metres; the ROI pass marks finite depth at or below it."""
        return float(self.header["roi_max_depth"])

    @property
    def entries(self) -> list[dict[str, Any]]:
        """Manifest lines: ``{sequence, frame, time_of_day, people, visible_people, ...}``."""
        return list(self._entries)

    @property
    def sequences(self) -> list[int]:
        """Sequence numbers with at least one completed frame."""
        return sorted({int(e["sequence"]) for e in self._entries})

    @property
    def views(self) -> int:
        """Cameras per scene build (``synthgen render --views``; 1 for a dataset rendered without it)."""
        return int((self.header.get("config") or {}).get("views", 1))

    def build_of(self, sequence: int) -> int:
        """The scene build sequence ``sequence`` is a view of (``meta["build"]`` of its frames)."""
        return int(sequence) // self.views

    @property
    def builds(self) -> list[int]:
        """Scene builds with at least one completed frame."""
        return sorted({self.build_of(s) for s in self.sequences})

    def split_by_build(self, test_fraction: float = 0.2, seed: int = 0) -> tuple[list[int], list[int]]:
        """(train, test) sequence numbers, split by scene build: every view of a build falls on
        the same side, so no test scene (crowd, props, hour) is seen in training from another
        camera.  A split by sequence (view) would leak the scene.

        ``round(test_fraction * builds)`` builds (at least one, and one fewer than all where
        there are two or more) are drawn for the test side by a permutation seeded ``seed``.
        """
        if not 0.0 <= test_fraction <= 1.0:
            raise ValueError(f"test_fraction {test_fraction}: must lie in 0..1")
        builds = self.builds
        n = int(round(test_fraction * len(builds)))
        if test_fraction > 0 and len(builds) >= 2:
            n = min(max(n, 1), len(builds) - 1)
        order = np.random.default_rng([int(seed), 22]).permutation(len(builds))
        test = {builds[i] for i in order[:n]}
        seqs = self.sequences
        return ([s for s in seqs if self.build_of(s) not in test], [s for s in seqs if self.build_of(s) in test])

    def frames(self, sequence: int | Iterable[int] | None = None,
               hours: tuple[float, float] | None = None,
               min_people: int | None = None, max_people: int | None = None,
               where: Callable[[dict[str, Any]], bool] | None = None) -> list[Frame]:
        """Completed frames, ordered by (sequence, frame), optionally filtered.

        Parameters
        ----------
        sequence : int or iterable of int, optional
            Keep only these sequences.
        hours : (float, float), optional
            Keep frames whose time of day (hours) lies in ``[lo, hi]``; ``lo > hi`` wraps midnight.
        min_people, max_people : int, optional
            Bounds on the number of *visible* people in the frame.
        where : callable, optional
            Extra predicate on the manifest entry.
        """
        seqs = None if sequence is None else ({sequence} if isinstance(sequence, int) else set(sequence))
        out = []
        for e in sorted(self._entries, key=lambda e: (e["sequence"], e["frame"])):
            if seqs is not None and e["sequence"] not in seqs:
                continue
            if hours is not None:
                t, (lo, hi) = float(e["time_of_day"]), hours
                if not (lo <= t <= hi if lo <= hi else (t >= lo or t <= hi)):
                    continue
            visible = int(e.get("visible_people", 0))
            if min_people is not None and visible < min_people:
                continue
            if max_people is not None and visible > max_people:
                continue
            if where is not None and not where(e):
                continue
            out.append(Frame(self.root, int(e["sequence"]), int(e["frame"])))
        return out

    def __len__(self) -> int:
        return len(self._entries)

    def __iter__(self) -> Iterator[Frame]:
        return iter(self.frames())

    def __getitem__(self, i: int) -> Frame:
        return self.frames()[i]

    def scene(self, sequence: int) -> dict[str, Any]:
        """The saved scene model (JSON) of a sequence."""
        return fmt.read_json(fmt.sequence_dir(self.root, sequence) / fmt.SCENE_FILE)

    def __repr__(self) -> str:
        return f"Dataset({str(self.root)!r}, sequences={len(self.sequences)}, frames={len(self)})"


def open_dataset(path: str | os.PathLike) -> Dataset:
    """Open the dataset at ``path``; raises :class:`synthgen.dataset.format.FormatError` if it is not one."""
    path = Path(path)
    if not path.is_dir():
        raise fmt.FormatError(f"{path}: not a directory")
    return Dataset(path)
