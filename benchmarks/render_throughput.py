"""Render throughput: raster ground truth vs Cycles, on one scene in one run.

Times, per frame, on the same festival_entrance scene (dataset seed 0,
sequence 1: a camera that sees most of the crowd):

* raster GT        -- ``RasterBackend(rgb=False).render``: depth + instance + semantic
* raster RGB+GT    -- ``RasterBackend().render``: the same plus the shaded preview
* Cycles RGB       -- the path-traced RGB render alone (``CyclesBackend.render_rgb``)
* Cycles GT        -- Cycles' own 1-spp ground-truth render alone (``_render_ground_truth``)
* Cycles RGB+GT    -- ``CyclesBackend.render`` (what ``--backend cycles`` does per frame)
* Cycles RGB + raster GT -- ``CyclesRasterBackend.render`` (``--backend cycles+raster``)

Geometry (``person_geometry`` for every frame) is built before timing; every
timed frame moves the people (frame ``f`` of a walking sequence) so the raster
numbers include the per-frame vertex upload.  The first frame of each backend
is a warm-up and is not counted.

    python benchmarks/render_throughput.py --frames 5 --resolution 640x480 --samples 16
    python benchmarks/render_throughput.py --raster-only --frames 50
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from common import festival_scene, time_calls  # noqa: E402

CPU: dict[str, float] = {}


def _time(fn, frames, repeat_geometry, name=None):
    """:func:`common.time_calls`, keeping CPU seconds in :data:`CPU`."""
    return time_calls(fn, frames, repeat_geometry, CPU, name)


def write_figure(path, cycles, raster, panel_width=320):
    """Cycles RGB | raster RGB | Cycles depth | raster depth, one row, labelled, depth on one scale."""
    import cv2
    import numpy as np

    from synthgen.tools.colorize import colorize_depth, depth_range

    lo, hi = depth_range(cycles.depth)
    panels = [("Cycles RGB", cycles.rgb), ("raster RGB", raster.rgb),
              (f"Cycles depth ({lo:.0f}-{hi:.0f} m, log)", colorize_depth(cycles.depth, lo, hi)),
              ("raster depth", colorize_depth(raster.depth, lo, hi))]
    h, w = cycles.rgb.shape[:2]
    size = (panel_width, round(h * panel_width / w))
    row = []
    for label, image in panels:
        image = cv2.resize(np.ascontiguousarray(image), size, interpolation=cv2.INTER_AREA)
        cv2.putText(image, label, (6, 16), cv2.FONT_HERSHEY_SIMPLEX, 0.42, (0, 0, 0), 3, cv2.LINE_AA)
        cv2.putText(image, label, (6, 16), cv2.FONT_HERSHEY_SIMPLEX, 0.42, (255, 255, 255), 1, cv2.LINE_AA)
        row.append(image)
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(path), np.concatenate(row, axis=1)[..., ::-1], [cv2.IMWRITE_PNG_COMPRESSION, 9])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--frames", type=int, default=3, help="timed frames per backend (after 1 warm-up)")
    parser.add_argument("--resolution", default="640x480", help="WIDTHxHEIGHT")
    parser.add_argument("--samples", type=int, default=16, help="Cycles RGB samples per pixel")
    parser.add_argument("--quality", default="standard",
                        help="Cycles RGB settings the samples go with (--quality of synthgen render)")
    parser.add_argument("--crowd", type=int, default=200)
    parser.add_argument("--raster-only", action="store_true", help="skip Cycles (no bpy needed)")
    parser.add_argument("--raster-frames", type=int, default=None,
                        help="timed frames for the raster backend (default: max(--frames, 30))")
    parser.add_argument("--figure", default=None, metavar="PNG",
                        help="also write Cycles RGB | raster RGB | Cycles depth | raster depth of one frame")
    args = parser.parse_args(argv)
    width, height = (int(x) for x in args.resolution.lower().split("x"))
    raster_frames = args.raster_frames or max(args.frames, 30)

    from synthgen.backends import RenderSettings, get_backend

    n_geom = 4
    t0 = time.perf_counter()
    scene, environment, geometry = festival_scene(width, height, args.crowd, n_geom)
    t_geom = (time.perf_counter() - t0)
    tris = sum(len(g.faces) for g in geometry[0]) + sum(len(p.mesh.faces) for p in environment.parts)
    print(f"scene: festival_entrance, {args.crowd} people, {width}x{height}, {tris:,} triangles, "
          f"{os.cpu_count()} CPUs, PYOPENGL_PLATFORM={os.environ.get('PYOPENGL_PLATFORM', '(auto)')}  "
          f"[scene + {n_geom} frames of geometry: {t_geom:.1f} s]")

    settings = RenderSettings(width, height, args.samples, quality=args.quality)
    results: dict[str, float] = {}

    raster_cls = get_backend("raster")
    for name, rgb in (("raster GT", False), ("raster RGB+GT", True)):
        backend = raster_cls(settings, rgb=rgb)
        t0 = time.perf_counter()
        backend.build(scene, environment, geometry[0])
        t_build = time.perf_counter() - t0
        results[name], _ = _time(backend.render, raster_frames, geometry, name)
        backend.close()
        print(f"{name:26s} {results[name]:8.4f} s/frame  ({1.0 / results[name]:6.1f} fps; "
              f"{CPU[name]:.4f} CPU s/frame; build {t_build:.2f} s)")
    # where the raster GT time goes: the per-frame person upload alone
    backend = raster_cls(settings, rgb=False)
    backend.build(scene, environment, geometry[0])

    def upload(people):
        for person in people:
            offset, n = backend._slots[person.id]
            backend._positions[offset:offset + n] = person.vertices
        backend._people.update_positions(backend._positions)
        from OpenGL import GL
        GL.glFinish()

    t_upload, _ = _time(upload, raster_frames, geometry)
    backend.close()
    print(f"{'  of which person upload':26s} {t_upload:8.4f} s/frame  "
          f"({sum(len(g.vertices) for g in geometry[0]):,} vertices)")

    if not args.raster_only:
        import bpy

        cycles_cls = get_backend("cycles")
        backend = cycles_cls(settings)
        backend.build(scene, environment, geometry[0])
        s = bpy.context.scene

        from synthgen.backends.cycles import _quiet

        def cycles_gt(people):
            backend.pose(people)
            with _quiet():
                backend._render_ground_truth(s)

        results["Cycles RGB"], _ = _time(backend.render_rgb, args.frames, geometry, "Cycles RGB")
        print(f"{'Cycles RGB':26s} {results['Cycles RGB']:8.3f} s/frame  ({args.samples} spp; "
              f"{CPU['Cycles RGB']:.2f} CPU s)")
        results["Cycles GT"], _ = _time(cycles_gt, args.frames, geometry, "Cycles GT")
        print(f"{'Cycles GT':26s} {results['Cycles GT']:8.3f} s/frame  (1 spp, EXR; {CPU['Cycles GT']:.2f} CPU s)")
        last = {}

        def cycles_full(people):
            last["cycles"], last["people"] = backend.render(people), people

        results["Cycles RGB+GT"], _ = _time(cycles_full, args.frames, geometry, "Cycles RGB+GT")
        print(f"{'Cycles RGB+GT':26s} {results['Cycles RGB+GT']:8.3f} s/frame  (--backend cycles; "
              f"{CPU['Cycles RGB+GT']:.2f} CPU s)")
        backend.close()

        hybrid = get_backend("cycles+raster")(settings)
        hybrid.build(scene, environment, geometry[0])
        results["Cycles RGB + raster GT"], _ = _time(hybrid.render, args.frames, geometry, "Cycles RGB + raster GT")
        hybrid.close()
        print(f"{'Cycles RGB + raster GT':26s} {results['Cycles RGB + raster GT']:8.3f} s/frame  "
              f"(--backend cycles+raster; {CPU['Cycles RGB + raster GT']:.2f} CPU s)")

        r = results
        print("\nratios")
        print(f"  Cycles RGB / raster GT              {r['Cycles RGB'] / r['raster GT']:8.1f}x")
        print(f"  Cycles GT / raster GT               {r['Cycles GT'] / r['raster GT']:8.1f}x")
        print(f"  Cycles RGB+GT / Cycles RGB          {r['Cycles RGB+GT'] / r['Cycles RGB']:8.3f}")
        print(f"  Cycles RGB+raster GT / Cycles RGB   {r['Cycles RGB + raster GT'] / r['Cycles RGB']:8.3f}")
        print(f"  cycles -> cycles+raster speed-up    {r['Cycles RGB+GT'] / r['Cycles RGB + raster GT']:8.3f}x wall, "
              f"{CPU['Cycles RGB+GT'] / CPU['Cycles RGB + raster GT']:.3f}x CPU")
        if args.figure:
            raster = raster_cls(settings)
            raster.build(scene, environment, geometry[0])
            last["raster"] = raster.render(last["people"])
            raster.close()
            write_figure(args.figure, last["cycles"], last["raster"])
            print(f"figure: {args.figure}")
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"\nraster GT: {1.0 / results['raster GT']:.1f} frames per second "
          f"(load average {load:.1f} on {os.cpu_count()} CPUs)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
