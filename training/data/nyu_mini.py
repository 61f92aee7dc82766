"""``../shared/real-samples/nyu2_mini``: 10 NYU pairs (``image_N.png`` / ``depth_N.png``, uint16 mm).

The fixed split used by the experiment: ids 0-5 train, 6-9 test.  The ten images
are the first ten official NYU *test* frames (:data:`NYU_MINI_INDICES`), which
:func:`training.data.overlap.check_no_overlap` uses to refuse training on them
when testing on the NYU test split.
"""

from __future__ import annotations

import os
from pathlib import Path

from .checks import SPLITS, check_split
from .pairs import PairSource
from .sample import NYU_INTRINSICS, RegisteredSource

#: Fixed nyu2_mini split: ids 0-5 train, 6-9 test.
NYU_MINI_SPLIT = {"train": ("0", "1", "2", "3", "4", "5"), "test": ("6", "7", "8", "9")}
#: ``nyu2_mini`` image_k is NYU labeled frame NYU_MINI_INDICES[k] (0-based; the first 10 official test frames).
NYU_MINI_INDICES = (0, 1, 8, 13, 14, 15, 16, 17, 20, 27)


def is_nyu_mini(root: Path) -> bool:
    """A folder laid out like ``nyu2_mini`` (``image_N.png`` / ``depth_N.png`` + ``nyu2_mini_test.csv``)."""
    return root.is_dir() and ((root / "nyu2_mini_test.csv").is_file() or root.name.startswith("nyu2_mini")) \
        and (root / "image_0.png").is_file()


class NyuMiniSource(PairSource):
    """The bundled 10-pair NYU sample (uint16 mm) with the fixed split :data:`NYU_MINI_SPLIT`.

    ``train``: ids 0-5 (6 images), ``test``: ids 6-9 (4 images), ``all``: 0-9.
    Keys are the ids.
    """

    kind = "nyu-mini"
    splits = SPLITS
    split_by_default = True
    detect = staticmethod(is_nyu_mini)
    open = classmethod(RegisteredSource.open.__func__)  # cls(path, split), not PairSource's patterns

    def __init__(self, root: str | os.PathLike, split: str = "all") -> None:  # type: ignore[override]
        check_split(split)
        ids = NYU_MINI_SPLIT["train"] + NYU_MINI_SPLIT["test"] if split == "all" else NYU_MINI_SPLIT[split]
        super().__init__(root, "image_{id}.png", "depth_{id}.png", "mm", ids=ids)
        self.split = split

    def intrinsics(self, index: int) -> tuple[float, float, float, float]:
        """[fx, fy, cx, cy] at 640 x 480 (NYU frames: the standard NYU colour camera)."""
        return NYU_INTRINSICS

    @property
    def nyu_indices(self) -> frozenset[int]:
        """The 0-based NYU labeled indices of the ids this source holds."""
        return frozenset(NYU_MINI_INDICES[int(p[0])] for p in self.pairs if str(p[0]).isdigit()
                         and int(p[0]) < len(NYU_MINI_INDICES))
