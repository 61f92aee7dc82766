"""A folder of RGB / depth image pairs, paired by file-name pattern, in any of the depth encodings.

Patterns have one ``{id}`` placeholder (``image_{id}.png`` + ``depth_{id}.png``,
``rgb/{id}.png`` + ``depth/{id}.png``, ...); without them the first of
:data:`PAIR_PATTERNS` that finds a pair is used.  The depth encoding is one of
:data:`training.data.decode.DEPTH_FORMATS`.
"""

from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Any, Sequence

from synthgen.errors import UsageError

from .checks import check_depth_format, data_folder
from .decode import natural_key, read_pair
from .sample import NYU_MAX_DEPTH, DepthSample, RegisteredSource

#: Pair patterns tried by auto-detection (rgb pattern, depth pattern).
PAIR_PATTERNS: tuple[tuple[str, str], ...] = (
    ("image_{id}.png", "depth_{id}.png"),
    ("rgb/{id}.png", "depth/{id}.png"),
    ("rgb/{id}.jpg", "depth/{id}.png"),
    ("image/{id}.png", "depth/{id}.png"),
    ("{id}_rgb.png", "{id}_depth.png"),
)


def _pattern_regex(pattern: str) -> re.Pattern[str]:
    if pattern.count("{id}") != 1:
        raise UsageError(f"pair pattern {pattern!r}: needs exactly one {{id}} placeholder")
    head, tail = pattern.split("{id}")
    return re.compile("^" + re.escape(head) + "(?P<id>.+?)" + re.escape(tail) + "$")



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
    return sorted(out, key=lambda t: natural_key(t[0]))


def detect_pair_pattern(root: Path) -> tuple[str, str] | None:
    """The first of :data:`PAIR_PATTERNS` that finds at least one pair in ``root``."""
    for rgb, depth in PAIR_PATTERNS:
        if find_pairs(root, rgb, depth):
            return rgb, depth
    return None


class PairSource(RegisteredSource):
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

    Keys are the ids.
    """

    kind = "pairs"
    splits = ("all",)
    split_by_default = False
    no_split = "a pairs folder has no split (use separate folders)"

    @staticmethod
    def detect(path: Path) -> bool:
        """A folder where one of :data:`PAIR_PATTERNS` finds a pair."""
        return path.is_dir() and detect_pair_pattern(path) is not None

    @classmethod
    def open(cls, path: str | os.PathLike, split: str, *, rgb_pattern: str | None = None,
             depth_pattern: str | None = None, depth_format: str = "mm", **_: Any) -> "PairSource":
        """The folder with these patterns (default: detected) and depth format; no split."""
        return cls(path, rgb_pattern, depth_pattern, depth_format)

    def __init__(self, root: str | os.PathLike, rgb_pattern: str | None = None, depth_pattern: str | None = None,
                 depth_format: str = "mm", ids: Sequence[str] | None = None, max_depth: float = NYU_MAX_DEPTH) -> None:
        root = data_folder(root)
        check_depth_format(depth_format)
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
        self.depth_format, self.pairs, self.default_max_depth = depth_format, pairs, max_depth

    def __len__(self) -> int:
        return len(self.pairs)

    def load(self, index: int) -> DepthSample:
        return read_pair(*self.pairs[index], self.depth_format)
