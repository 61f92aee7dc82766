"""Render cost of ``--camera cctv`` against ``--camera clean``, measured in one run.

Renders the same dataset (same seed: same scenes, cameras and crowds) under
both cameras, alternating clean/cctv ``--repeat`` times so that a change of
machine load hits both alike, and prints the seconds per frame of each (wall
and process CPU, Blender's threads included), their ratio, and where the extra
cost of cctv comes from:

* the wider pinhole render the lens is resampled from (its pixel ratio);
* the camera model itself (lens resampling of RGB and labels, noise,
  exposure, white balance, resampling, H.264/JPEG), timed alone on a
  canvas-sized frame.

    python benchmarks/camera_effects.py                      # 320x240, 16 samples, 2 x 3 frames, Cycles
    python benchmarks/camera_effects.py --backend raster --frames 10
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from common import add_render_args, timed_render  # noqa: E402



def camera_model_ms(args, frames: int = 20) -> tuple[float, tuple[int, int]]:
    """Median milliseconds of ``CctvCamera.process`` per frame on a canvas-sized synthetic frame."""
    import numpy as np

    from synthgen.backends import RenderResult
    from synthgen.core.camera import Camera
    from synthgen.render.cameras.cctv import CctvCamera
    from synthgen.render.cameras.sampling import dataset_render_size, sample_camera_effects
    from synthgen.render.config import parse_resolution
    from synthgen.scene.presets import load_preset

    width, height = parse_resolution(args.resolution)
    preset = load_preset("festival_entrance")
    canvas = dataset_render_size([preset], width, height)
    camera = Camera(width, height, 70.0, np.array([0.0, -20.0, 8.0]), 90.0, 25.0)
    effects = sample_camera_effects(preset.camera_effects, camera, seed=args.seed, sun_elevation=-20.0,
                                    indoor=False, frames=max(args.frames, 2), canvas=canvas)
    model = CctvCamera(effects, camera, seed=args.seed)
    rng = np.random.default_rng(0)
    cw, ch = canvas
    result = RenderResult(rgb=rng.integers(0, 255, (ch, cw, 3), dtype=np.uint8),
                          depth=rng.uniform(1, 100, (ch, cw)).astype(np.float32),
                          instance=rng.integers(0, 50, (ch, cw)).astype(np.uint16),
                          semantic=rng.integers(0, 9, (ch, cw)).astype(np.uint8))
    times = []
    for f in range(frames):
        t0 = time.perf_counter()
        model.process(result, f)
        times.append(time.perf_counter() - t0)
    model.close()
    return 1000.0 * statistics.median(times), canvas


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_render_args(p, sequences=2, frames=3)
    p.add_argument("--repeat", type=int, default=2, help="clean/cctv pairs, alternating")
    args = p.parse_args()

    tmp = Path(tempfile.mkdtemp(prefix="synthgen-bench-cctv-"))
    results: dict[str, list[tuple[float, float, int]]] = {"clean": [], "cctv": []}
    try:
        for r in range(args.repeat):
            for camera in ("clean", "cctv") if r % 2 == 0 else ("cctv", "clean"):
                results[camera].append(timed_render(tmp / camera, args, camera=camera))
                wall, cpu, n = results[camera][-1]
                print(f"run {r + 1} {camera:5s}: {wall / n:.3f} s/frame wall, {cpu / n:.3f} s/frame CPU ({n} frames)")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    per = {c: (statistics.median(w / n for w, _, n in v), statistics.median(c_ / n for _, c_, n in v))
           for c, v in results.items()}
    ms, canvas = camera_model_ms(args)
    width, height = (int(x) for x in args.resolution.lower().split("x"))
    print(f"{args.backend}, {args.resolution}, {args.samples} samples, crowd {args.crowd}, {args.hours}, "
          f"{args.sequences} x {args.frames} frames, median of {args.repeat}:")
    print(f"  clean: {per['clean'][0]:.3f} s/frame wall, {per['clean'][1]:.3f} s/frame CPU")
    print(f"  cctv:  {per['cctv'][0]:.3f} s/frame wall, {per['cctv'][1]:.3f} s/frame CPU")
    print(f"  pinhole render {canvas[0]}x{canvas[1]} for {width}x{height} output: "
          f"{canvas[0] * canvas[1] / (width * height):.3f}x the pixels")
    print(f"  camera model alone: {ms:.1f} ms/frame")
    print(f"cctv/clean render cost: {per['cctv'][0] / per['clean'][0]:.3f}x wall, "
          f"{per['cctv'][1] / per['clean'][1]:.3f}x CPU")


if __name__ == "__main__":
    main()
