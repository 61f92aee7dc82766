"""A pre-training set cut to N views by whole builds (``--views N`` of the transfer experiment).

The set is split by *build* - a group of views that share their geometry, so a view
and its near-duplicates never end up on both sides of a split - and the groups are
taken in a seeded order until N views are reached.  A synthgen source names a
frame's group with ``group(index)``: the sequence's meta ``build`` where the dataset
records it (the sets of issue 22 do), else the sequence itself (every dataset
rendered before them).  The last group taken is cut to reach exactly N.
:func:`without_preset` leaves out the builds of one preset (``--hold-out-preset``).
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from synthgen.errors import UsageError

from .sample import DepthSample


class ViewSubset:
    """The frames ``indices`` of ``source``, as a source of their own (everything else forwarded).

    Parameters
    ----------
    source : SampleSource
    indices : sequence of int
        Frames of ``source``, in the order this subset yields them.
    groups : int
        How many builds (or sequences) they come from (recorded in reports).
    """

    def __init__(self, source: Any, indices: Sequence[int], groups: int) -> None:
        self.source, self.indices, self.n_groups = source, [int(i) for i in indices], int(groups)
        self.kind, self.root = source.kind, source.root

    def __len__(self) -> int:
        return len(self.indices)

    def __getattr__(self, name: str) -> Any:
        if name in ("default_max_depth", "roi_max_depth", "split", "dataset", "sources"):  # the render config too
            return getattr(self.source, name)
        raise AttributeError(name)

    def load(self, index: int) -> DepthSample:
        return self.source.load(self.indices[index])

    def previous_rgb(self, index: int, k: int) -> list[np.ndarray]:
        return self.source.previous_rgb(self.indices[index], k)

    def intrinsics(self, index: int) -> tuple[float, float, float, float]:
        return self.source.intrinsics(self.indices[index])

    def frame_labels(self, index: int) -> tuple[np.ndarray, dict[str, Any]]:
        return self.source.frame_labels(self.indices[index])

    def group(self, index: int) -> str:
        return self.source.group(self.indices[index])

    def preset(self, index: int) -> str | None:
        return self.source.preset(self.indices[index])


def without_preset(source: Any, preset: str) -> ViewSubset:
    """The frames of ``source`` not rendered from ``preset`` (``--hold-out-preset``), in their order.

    Whole builds go, since a build has one preset.
    """
    keep = [i for i in range(len(source)) if source.preset(i) != preset]
    return ViewSubset(source, keep, len({source.group(i) for i in keep}))


def subsample_views(source: Any, n_views: int, seed: int = 0, flag: str = "--views") -> ViewSubset:
    """``n_views`` frames of ``source`` from whole groups (builds, else sequences) in a seeded order.

    Raises
    ------
    UsageError
        ``n_views`` < 1 or more than the source holds (naming ``flag``).
    """
    if n_views < 1:
        raise UsageError(f"{flag} {n_views}: must be >= 1")
    if n_views > len(source):
        raise UsageError(f"{flag} {n_views}: the pre-training set {source.root} has only {len(source)} views")
    by_group: dict[str, list[int]] = {}
    for i in range(len(source)):
        by_group.setdefault(source.group(i), []).append(i)
    names = sorted(by_group)
    order = np.random.default_rng([seed, 22]).permutation(len(names))
    picked: list[int] = []
    used = 0
    for k in order:
        if len(picked) >= n_views:
            break
        picked += by_group[names[k]]
        used += 1
    return ViewSubset(source, sorted(picked[:n_views]), used)
