"""The data kinds: one table of name -> source class, each imported only when chosen or auto-detected.

Every source returns the same sample structure, :class:`training.data.sample.DepthSample`
``(rgb (H, W, 3) uint8, depth (H, W) float32 metres, valid (H, W) bool, key)``, so
training, evaluation and the experiment treat real and synthetic data alike.
Depth 0 (and non-finite values) means "no measurement": ``valid`` is False there
and such pixels never enter a loss or a metric.  Resizing to the training size
happens later, in :class:`training.data.dataset.DepthDataset`.

A source class (one per module of :mod:`training.data`) declares, besides the
:class:`~training.data.sample.SampleSource` methods:

``kind``
    Its key in :data:`SOURCES`.
``splits``
    The splits it has: :data:`~training.data.checks.SPLITS`, or ``("all",)`` for
    data without a split (then ``no_split`` says why a split is refused).
``split_by_default``
    ``train`` trains on its train split and ``evaluate`` tests on its test split
    unless ``--split`` says otherwise (else: every frame).
``detect(path) -> bool``
    Whether ``path`` looks like this kind (auto-detection asks in table order).
``open(path, split, **options)``
    The source, from the path, the split and the options of :func:`open_source`
    it uses (the others are ignored).

A new kind is one module with such a class and one line in :data:`SOURCES`.
"""

from __future__ import annotations

import importlib
import os
from pathlib import Path
from typing import Any

from synthgen.errors import UsageError

from .checks import check_split

#: Data kinds in auto-detection order (the first whose ``detect`` accepts a path wins; pairs last, as the
#: catch-all): name -> ``module:Class``.
SOURCES: dict[str, str] = {
    "synthgen": "training.data.synthgen:SynthgenSource",
    "nyu-mat": "training.data.nyu_mat:NyuMatSource",
    "nyu-labeled": "training.data.nyu_labeled:NyuLabeledSource",
    "lidar": "training.data.lidar:LidarSource",
    "nyu-mini": "training.data.nyu_mini:NyuMiniSource",
    "pairs": "training.data.pairs:PairSource",
}
#: ``--data-kind`` choices.
DATA_KINDS = ("auto", *SOURCES)


def source_class(kind: str) -> Any:
    """The source class of a data kind (imports its module)."""
    if kind not in SOURCES:
        raise UsageError(f"data kind {kind!r}: must be one of {', '.join(DATA_KINDS)}")
    module, _, name = SOURCES[kind].partition(":")
    return getattr(importlib.import_module(module), name)


def has_split(kind: str) -> bool:
    """Whether data of this kind has train / test splits."""
    return tuple(source_class(kind).splits) != ("all",)


def default_split(kind: str, purpose: str) -> str | None:
    """The split ``train`` (``purpose="train"``) or ``evaluate`` (``"test"``) uses without ``--split``."""
    return purpose if source_class(kind).split_by_default else None


def detect_kind(path: str | os.PathLike) -> str:
    """The first kind of :data:`SOURCES` whose ``detect`` accepts ``path``.

    ``synthgen`` (``dataset.json``), ``nyu-mat`` (a ``.mat`` file), ``nyu-labeled``
    (``train.txt`` + ``test.txt`` + ``image_0.jpg``), ``lidar`` (``intrinsics.json`` +
    ``*_depth.png``), ``nyu-mini`` or ``pairs``.
    """
    p = Path(path)
    if not p.exists():
        raise UsageError(f"data {p}: no such file or directory")
    for kind in SOURCES:
        if source_class(kind).detect(p):
            return kind
    if p.is_file():
        raise UsageError(f"data {p}: a file that is not a .mat (expected a dataset folder or an NYU .mat)")
    raise UsageError(f"data {p}: not a synthgen dataset, an NYU .mat or a folder of RGB/depth pairs")


def open_source(path: str | os.PathLike, kind: str = "auto", split: str | None = None, *,
                rgb_pattern: str | None = None, depth_pattern: str | None = None, depth_format: str = "mm",
                splits_path: str | os.PathLike | None = None) -> Any:
    """Open any supported data as a :class:`training.data.sample.SampleSource`.

    Parameters
    ----------
    path : path-like
    kind : str
        ``auto`` (detected from ``path``) or a key of :data:`SOURCES`.
    split : {"train", "test", "all"} or None
        For the kinds with splits (``nyu-mat`` / ``nyu-labeled``: official split;
        ``lidar``: by scene; ``nyu-mini``: ids 0-5 / 6-9).  None: ``all``.
        Synthgen data and plain pair folders only have ``all``.
    rgb_pattern, depth_pattern, depth_format
        For ``pairs`` (see :class:`training.data.pairs.PairSource`).
    splits_path
        For ``nyu-mat``: ``splits.mat`` (default: next to the ``.mat``).

    Raises
    ------
    UsageError
        An unknown kind or split, a split the kind has not, or data the source refuses.
    """
    if kind != "auto":
        source_class(kind)
    if split is not None:
        check_split(split)
    kind = detect_kind(path) if kind == "auto" else kind
    cls = source_class(kind)
    if split not in (None, "all") and split not in cls.splits:
        raise UsageError(f"split {split!r}: {cls.no_split}")
    return cls.open(path, split or "all", rgb_pattern=rgb_pattern, depth_pattern=depth_pattern,
                    depth_format=depth_format, splits_path=splits_path)
