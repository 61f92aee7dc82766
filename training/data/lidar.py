"""``../shared/real-samples/outdoor_lidar``: outdoor frames with sparse LiDAR depth (KITTI convention)."""

from __future__ import annotations

import json
import os
from pathlib import Path

from synthgen.errors import DataError, UsageError

from .checks import check_split, data_folder
from .decode import natural_key, read_pair
from .sample import DepthSample, RegisteredSource

#: outdoor_lidar fixed split: DDAD scene 01 (9 frames) train; DDAD scene 02 and KITTI (21 frames) test.
LIDAR_TRAIN_PREFIX = "ddad_s01_"
LIDAR_MAX_DEPTH = 80.0


def is_lidar(root: Path) -> bool:
    """A folder laid out like ``outdoor_lidar`` (``intrinsics.json`` + ``{name}_rgb.*`` / ``{name}_depth.png``)."""
    return root.is_dir() and (root / "intrinsics.json").is_file() and any(root.glob("*_depth.png"))


class LidarSource(RegisteredSource):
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
    #: ``evaluate`` caps the metrics here unless ``--max-depth`` is given (not at the model's range).
    evaluation_max_depth = LIDAR_MAX_DEPTH
    split_by_default = False  # every frame unless a split is asked for: the zero-shot set
    detect = staticmethod(is_lidar)

    def __init__(self, root: str | os.PathLike, split: str = "all") -> None:
        root = data_folder(root)
        check_split(split)
        if not is_lidar(root):
            raise UsageError(f"data {root}: not an outdoor_lidar folder (intrinsics.json + NAME_depth.png)")
        try:
            intr = json.loads((root / "intrinsics.json").read_text())
        except (OSError, ValueError) as exc:
            raise DataError(f"data {root}: intrinsics.json is not readable JSON ({exc})") from None
        pairs = []
        for d in sorted(root.glob("*_depth.png"), key=lambda p: natural_key(p.name)):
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
        return read_pair(*self.pairs[index], "kitti")
