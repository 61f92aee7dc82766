"""Sequence rendering throughput: synthgen's pipeline against a naive bpy loop, in one run.

synthgen builds a sequence's Blender scene once and then only rewrites the
people's vertex positions per frame; RGB is path traced with adaptive sampling
and low bounce counts, and ground truth is one unfiltered sample.  The naive
baseline is what a user would write with bpy: every frame, reset Blender,
rebuild every object and material, render RGB and the passes at the same
sample count with Cycles' default settings (12 bounces, 1.5 px filter), in
one render with the Depth and Object Index passes enabled.

Both render the same scene model (same triangles, same camera, same lights)
and both write the same files (RGB PNG, depth EXR, instance, semantic).

    .venv/bin/python benchmarks/sequence_throughput.py --crowd 200 --resolution 256x256 --frames 8
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from common import rss_mb  # noqa: E402

from synthgen.backends import RenderSettings, get_backend  # noqa: E402
from synthgen.presets import load_preset  # noqa: E402
from synthgen.scene import person_geometry, sample_scene  # noqa: E402


def synthgen_sequence(scene, settings, frames: int, out: Path) -> list[float]:
    from synthgen.pipeline import write_frame

    backend = get_backend("cycles")(settings)
    times = []
    start = time.perf_counter()
    geometry = [person_geometry(p, s) for p, s in zip(scene.people, scene.frames[0])]
    backend.build(scene, scene.geometry(), geometry)
    for f in range(frames):
        if f:
            geometry = [person_geometry(p, s) for p, s in zip(scene.people, scene.frames[f])]
        result = backend.render(geometry)
        write_frame(out, scene, 0, f, result, 200.0, geometry)
        times.append(time.perf_counter() - start)
        start = time.perf_counter()
    backend.close()
    return times


def naive_sequence(scene, settings, frames: int, out: Path) -> list[float]:
    """Rebuild everything every frame; one render at N samples with the passes enabled
    (so, unlike synthgen's, its depth and ids are filtered samples, not pixel centres)."""
    import bpy
    import OpenEXR

    from synthgen.backends.cycles import CyclesBackend, _quiet

    times = []
    for f in range(frames):
        start = time.perf_counter()
        backend = CyclesBackend(settings)
        geometry = [person_geometry(p, s) for p, s in zip(scene.people, scene.frames[f])]
        backend.build(scene, scene.geometry(), geometry)
        s = bpy.context.scene
        # undo synthgen's tuning: Cycles defaults, no persistent data
        s.render.use_persistent_data = False
        s.cycles.max_bounces, s.cycles.diffuse_bounces, s.cycles.glossy_bounces = 12, 4, 4
        s.cycles.transmission_bounces, s.cycles.volume_bounces, s.cycles.transparent_max_bounces = 12, 0, 8
        s.cycles.samples = settings.samples
        s.cycles.use_adaptive_sampling = False
        s.cycles.use_denoising = False
        s.cycles.filter_width = 1.5
        s.render.image_settings.media_type = "MULTI_LAYER_IMAGE"
        s.render.image_settings.color_depth = "32"
        s.render.filepath = str(out / f"naive_{f:06d}.exr")
        with _quiet():
            bpy.ops.render.render(write_still=True)
            with OpenEXR.File(s.render.filepath) as exr:   # RGB (Combined), Depth and Object Index
                _ = {n: c.pixels for part in exr.parts for n, c in part.channels.items()}
        backend.close()
        times.append(time.perf_counter() - start)
    return times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--crowd", type=int, default=200)
    parser.add_argument("--resolution", default="256x256")
    parser.add_argument("--frames", type=int, default=8)
    parser.add_argument("--samples", type=int, default=16)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--skip-naive", action="store_true")
    args = parser.parse_args()
    width, height = (int(x) for x in args.resolution.split("x"))
    settings = RenderSettings(width, height, args.samples)
    scene = sample_scene(load_preset("festival_entrance"), seed=args.seed, crowd=args.crowd, hours=(13.0, 13.0),
                         width=width, height=height, frames=args.frames, fps=10.0)
    print(f"scene: {args.crowd} people, {args.frames} frames at {width}x{height}, {args.samples} samples, "
          f"{os.cpu_count()} CPUs")
    with tempfile.TemporaryDirectory() as tmp:
        ours = synthgen_sequence(scene, settings, args.frames, Path(tmp))
        print(f"synthgen : first frame {ours[0]:.2f} s (includes the build), then "
              f"{np.median(ours[1:]) if len(ours) > 1 else float('nan'):.2f} s/frame median; "
              f"mean {np.mean(ours):.2f} s/frame; RSS {rss_mb():.0f} MB")
        if not args.skip_naive:
            naive = naive_sequence(scene, settings, args.frames, Path(tmp))
            print(f"naive    : {np.median(naive):.2f} s/frame median; mean {np.mean(naive):.2f} s/frame")
            print(f"speed-up : {np.mean(naive) / np.mean(ours):.2f}x (mean over the sequence), "
                  f"{np.median(naive) / np.median(ours[1:] if len(ours) > 1 else ours):.2f}x per frame after the build")


if __name__ == "__main__":
    main()
