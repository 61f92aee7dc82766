"""synthgen datasets as sample sources: one folder (:class:`SynthgenSource`) or a mix (:class:`MixSource`).

Read with ``synthgen.open_dataset``; the valid mask is the ROI pass where the
depth is finite.  Also the per-frame people labels (instance pass and metadata)
that the people-level evaluation needs (:func:`synthgen_frame_labels`).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from synthgen.errors import DataError, UsageError

from .checks import data_folder
from .sample import DepthSample, RegisteredSource


#: Share of a synthgen dataset's scene builds in its ``test`` split.
BUILD_TEST_FRACTION = 0.2


class SynthgenSource(RegisteredSource):
    """A synthgen dataset folder as a :class:`SampleSource`.

    Parameters
    ----------
    root : path-like
        Dataset folder (``dataset.json`` + ``manifest.jsonl`` + ``sequences/``).
    split : {"all", "train", "test"}
        ``train`` / ``test``: the frames of the train or test scene builds
        (:meth:`synthgen.dataset.reader.Dataset.split_by_build`, 20 % of the builds
        for test): all the views of one build fall on the same side, so a test scene is
        never seen in training from another camera.

    Raises
    ------
    UsageError
        Missing folder, not a synthgen dataset, or no completed frame.

    :meth:`load` and :meth:`previous_rgb` raise :class:`synthgen.errors.DataError`
    for a frame whose files are missing or corrupt.
    """

    def __init__(self, root: str | os.PathLike, split: str = "all") -> None:
        from synthgen import open_dataset
        from synthgen.dataset.format import FormatError

        root = data_folder(root)
        try:
            self.dataset = open_dataset(root)
        except FormatError as exc:
            raise UsageError(f"data {root}: not a synthgen dataset ({exc})") from None
        self.root = root
        self.split = split
        if split == "all":
            self.frames = self.dataset.frames()
        elif split in ("train", "test"):
            train, test = self.dataset.split_by_build(BUILD_TEST_FRACTION)
            self.frames = self.dataset.frames(sequence=train if split == "train" else test)
        else:
            raise UsageError(f"split {split!r}: synthgen data splits are all, train and test (by build)")
        if not self.frames:
            raise UsageError(f"data {root}: the dataset has no completed frame"
                             + (" (empty manifest)" if split == "all" else f" in its {split} builds"))
        self._index = {(f.sequence, f.index): i for i, f in enumerate(self.frames)}
        #: sequence -> (group name, preset), read once from the sequence's first frame's meta
        self._sequence_info: dict[int, tuple[str, str | None]] = {}
        self._first_of: dict[int, int] = {}
        for i, f in enumerate(self.frames):
            self._first_of.setdefault(f.sequence, i)

    kind = "synthgen"
    splits = ("all", "train", "test")
    split_by_default = False
    no_split = "synthgen datasets split by scene build: all, train or test"

    @staticmethod
    def detect(path: Path) -> bool:
        """A folder with a ``dataset.json``."""
        return (path / "dataset.json").is_file()

    @classmethod
    def open(cls, path: str | os.PathLike, split: str, **_: Any) -> "SynthgenSource":
        """The dataset folder, or its train / test builds."""
        return cls(path, split)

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

    def frame_labels(self, index: int) -> tuple[np.ndarray, dict[str, Any]]:
        """``(instance (H, W) int, meta dict)`` of frame ``index``; :class:`DataError` when they are unreadable."""
        from synthgen.dataset.format import FormatError

        frame = self.frames[index]
        try:
            return np.asarray(frame.instance), dict(frame.meta)
        except FormatError as exc:
            raise DataError(f"frame {frame.key}: {exc}") from None
        finally:
            frame.release()

    def intrinsics(self, index: int) -> tuple[float, float, float, float]:
        """[fx, fy, cx, cy] of frame ``index`` at its stored size (the frame's meta ``K``)."""
        from synthgen.dataset.format import FormatError

        frame = self.frames[index]
        try:
            K = frame.K
        except (FormatError, KeyError) as exc:
            raise DataError(f"data {self.root}: frame {frame.key}: no readable K ({exc})") from None
        finally:
            frame.release()
        return float(K[0, 0]), float(K[1, 1]), float(K[0, 2]), float(K[1, 2])

    def group(self, index: int) -> str:
        """The frame's build (meta ``build``, from issue 22's sets on) or else its sequence: the unit of a split."""
        return self._info(index)[0]

    def preset(self, index: int) -> str | None:
        """The scene preset the frame was rendered from (meta ``scene``); None where it is unreadable."""
        return self._info(index)[1]

    def _info(self, index: int) -> tuple[str, str | None]:
        seq = self.frames[index].sequence
        if seq not in self._sequence_info:
            from synthgen.dataset.format import read_frame_origin

            first = self.frames[self._first_of[seq]]
            try:  # without decoding the people: a 10,000-view set is read in seconds, not minutes
                origin = read_frame_origin(first.path("meta"))
                build, preset = origin["build"], origin["scene"]
            except Exception:  # unreadable meta: the sequence is its own group (load() reports the error)
                build = preset = None
            self._sequence_info[seq] = (f"build {build}" if build is not None else f"sequence {seq}", preset)
        return self._sequence_info[seq]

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

    def intrinsics(self, index: int) -> tuple[float, float, float, float]:
        """:meth:`SynthgenSource.intrinsics` of the dataset frame ``index`` falls into."""
        j, i = self._locate(index)
        return self.sources[j].intrinsics(i)

    def group(self, index: int) -> str:
        """:meth:`SynthgenSource.group`, prefixed with the dataset's position."""
        j, i = self._locate(index)
        return f"m{j}/{self.sources[j].group(i)}"

    def preset(self, index: int) -> str | None:
        """:meth:`SynthgenSource.preset` of the dataset frame ``index`` falls into."""
        j, i = self._locate(index)
        return self.sources[j].preset(i)

    def frame_labels(self, index: int) -> tuple[np.ndarray, dict[str, Any]]:
        """:meth:`SynthgenSource.frame_labels` of the dataset frame ``index`` falls into."""
        j, i = self._locate(index)
        return self.sources[j].frame_labels(i)


def synthgen_frame_labels(source: Any, index: int) -> tuple[np.ndarray, dict[str, Any]]:
    """``(instance, meta)`` of frame ``index`` of a :class:`SynthgenSource` or :class:`MixSource`.

    Raises
    ------
    UsageError
        Other data: it has no people labels.
    """
    if not hasattr(source, "frame_labels"):
        raise UsageError(f"--people: {getattr(source, 'kind', 'this')} data has no people labels "
                         f"(a synthgen dataset is needed)")
    return source.frame_labels(index)
