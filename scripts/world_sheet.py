"""Render the docs' world picture sheets: every preset at day, dusk and night, and each weather.

    .venv/bin/python scripts/world_sheet.py --out docs/images            # ~10 min on 2 cores

Each tile is one frame of ``synthgen render`` (the real pipeline, Cycles, --quality standard)
labelled with its preset, hour, weather and camera mount; the renders are kept under --work.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np

from synthgen.dataset.reader import open_dataset
from synthgen.tools.colorize import label

PRESETS = ("festival_entrance", "plaza", "street", "station_square", "indoor_room")
HOURS = ("day", "dusk", "night")
WEATHERS = ("clear", "overcast", "fog", "rain")


def render(out: Path, scene: str, hours: str, weather: str, seed: int, size: str) -> np.ndarray:
    """One frame rendered with synthgen, as an (H, W, 3) uint8 RGB tile with a caption."""
    if not (out / "dataset.json").is_file():
        crowd = ["--crowd", "6"] if scene == "indoor_room" else ["--crowd", "150"]
        subprocess.run([sys.executable, "-m", "synthgen", "render", "--scene", scene, "--hours", hours,
                        "--weather", weather, "--sequences", "1", "--frames", "1", "--resolution", size,
                        "--seed", str(seed), "--out", str(out), "--quiet", *crowd], check=True)
    frame = next(iter(open_dataset(out).frames()))
    meta = frame.meta
    mount = (meta.get("camera") or {}).get("mount", "mast")
    caption = f"{scene} {meta['time_of_day']:.1f}h {weather} {mount}"
    return label(np.ascontiguousarray(frame.rgb), caption, scale=0.32)


def sheet(tiles: list[list[np.ndarray]]) -> np.ndarray:
    return np.concatenate([np.concatenate(row, axis=1) for row in tiles], axis=0)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="docs/images", help="folder for world_presets.jpg and world_weather.jpg")
    ap.add_argument("--work", default="out/world_sheet", help="folder for the renders (reused when present)")
    ap.add_argument("--resolution", default="256x192")
    ap.add_argument("--seed", type=int, default=3)
    args = ap.parse_args(argv)
    work, out = Path(args.work), Path(args.out)
    presets = [[render(work / f"{p}_{h}", p, h, "clear", args.seed, args.resolution) for h in HOURS] for p in PRESETS]
    weather = [[render(work / f"{p}_{w}", p, "day", w, args.seed, args.resolution) for w in WEATHERS]
               for p in PRESETS if p != "indoor_room"]
    out.mkdir(parents=True, exist_ok=True)
    # JPEG: a photographic sheet is ~6x smaller than as PNG
    for name, image in (("world_presets.jpg", sheet(presets)), ("world_weather.jpg", sheet(weather))):
        cv2.imwrite(str(out / name), cv2.cvtColor(image, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, 85])
        print(json.dumps({"wrote": str(out / name), "size": list(image.shape[:2])}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
