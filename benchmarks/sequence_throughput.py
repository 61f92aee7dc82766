"""Sequence rendering throughput: synthgen's pipeline against a naive bpy loop, in one run.

synthgen builds a sequence's Blender scene once and then only rewrites the
people's vertex positions per frame; RGB is path traced with adaptive sampling
and low bounce counts, and ground truth is one unfiltered sample.  The naive
baseline is what a user would write with bpy: every frame, reset Blender,
rebuild every object with ``from_pydata`` and a Python loop for the vertex
colours, render RGB at the same sample count with Cycles' default settings
(12 bounces, adaptive sampling at 0.01, OpenImageDenoise, 1.5 px filter), then
render the Depth and Object Index passes at that sample count too.  A second
baseline ("vectorised") builds meshes the way synthgen does, so the ratio
between the two separates the cost of mesh creation from the rest.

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
from synthgen.scene.presets import load_preset  # noqa: E402
from synthgen.scene.model import person_geometry  # noqa: E402
from synthgen.scene.sampling import sample_scene  # noqa: E402


def synthgen_sequence(scene, settings, frames: int, out: Path) -> list[float]:
    from synthgen.render.job import write_frame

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


def naive_build(scene, people, settings) -> None:
    """Build the scene the way bpy tutorials do: ``from_pydata`` with Python lists and a Python
    loop over face corners for the vertex colours.  Materials, world and lights are synthgen's,
    so that both renders show the same thing."""
    import bpy

    from synthgen.backends.cycles import CyclesBackend, _quiet

    helper = CyclesBackend(settings)
    with _quiet():
        bpy.ops.wm.read_factory_settings(use_empty=True)
        s = bpy.context.scene
        s.render.engine = "CYCLES"
    s.cycles.device = "CPU"
    s.render.resolution_x, s.render.resolution_y = settings.width, settings.height
    s.view_settings.view_transform = "AgX"
    layer = s.view_layers[0]
    layer.use_pass_z = True
    layer.use_pass_object_index = True
    materials = {name: helper._material(name, scene.period) for name in
                 ("matte", "glossy", "metal", "fabric", "skin", "foliage", "emissive", "ground")}

    def add(name, vertices, faces, colors, face_materials, material_names, index):
        mesh = bpy.data.meshes.new(name)
        mesh.from_pydata(vertices.tolist(), [], faces.tolist())
        layer_colors = mesh.color_attributes.new("Col", "BYTE_COLOR", "CORNER")
        for poly in mesh.polygons:
            for loop_index in poly.loop_indices:
                c = colors[mesh.loops[loop_index].vertex_index]
                layer_colors.data[loop_index].color_srgb = (c[0] / 255, c[1] / 255, c[2] / 255, 1.0)
        for m in material_names:
            mesh.materials.append(materials[m])
        for poly, m in zip(mesh.polygons, face_materials):
            poly.material_index = int(m)
        obj = bpy.data.objects.new(name, mesh)
        obj.pass_index = index
        s.collection.objects.link(obj)

    k = 1
    for part in scene.geometry().parts:
        mesh = part.mesh
        add(f"static{k}", np.asarray(mesh.vertices), np.asarray(mesh.faces), np.asarray(mesh.visual.vertex_colors),
            np.zeros(len(mesh.faces), dtype=int), [part.material], k)
        k += 1
    for person in people:
        add(f"person{person.id}", person.vertices, person.faces, person.colors, person.face_materials,
            person.materials, k)
        k += 1
    helper._camera(s, scene.camera)
    helper._world(s, scene)
    for i, light in enumerate(scene.geometry().lights):
        if not (light.night_only and scene.sun_elevation > 2.0):
            helper._light(s, i, light)


def vectorised_build(scene, people, settings) -> None:
    """synthgen's own build (``foreach_set`` from numpy), then Cycles' defaults again for every
    setting synthgen tunes: this baseline differs from synthgen only in rebuilding per frame
    and in the render settings, not in how meshes are made."""
    import bpy

    from synthgen.backends.cycles import CyclesBackend

    CyclesBackend(settings).build(scene, scene.geometry(), people)
    c = bpy.context.scene.cycles
    bpy.context.scene.render.use_persistent_data = False
    c.max_bounces, c.diffuse_bounces, c.glossy_bounces = 12, 4, 4
    c.transmission_bounces, c.volume_bounces, c.transparent_max_bounces = 12, 0, 8
    c.sample_clamp_indirect = 10.0


def naive_sequence(scene, settings, frames: int, out: Path, build=naive_build) -> list[float]:
    """Every frame: rebuild everything with ``build``, render RGB at N samples with Cycles'
    defaults (adaptive sampling at 0.01, OpenImageDenoise, 1.5 px Blackman-Harris filter),
    then render the passes (Depth, Object Index) at the same N samples."""
    import bpy
    import OpenEXR

    from synthgen.backends.cycles import _quiet

    times = []
    for f in range(frames):
        start = time.perf_counter()
        people = [person_geometry(p, s) for p, s in zip(scene.people, scene.frames[f])]
        build(scene, people, settings)
        s = bpy.context.scene
        s.cycles.samples = settings.samples
        s.cycles.use_adaptive_sampling, s.cycles.adaptive_threshold = True, 0.01
        s.cycles.use_denoising, s.cycles.denoiser = True, "OPENIMAGEDENOISE"
        s.cycles.pixel_filter_type, s.cycles.filter_width = "BLACKMAN_HARRIS", 1.5
        s.render.image_settings.file_format = "PNG"
        s.render.filepath = str(out / f"naive_{f:06d}.png")
        with _quiet():
            bpy.ops.render.render(write_still=True)
            s.render.image_settings.media_type = "MULTI_LAYER_IMAGE"
            s.render.image_settings.color_depth = "32"
            s.render.filepath = str(out / f"naive_{f:06d}.exr")
            bpy.ops.render.render(write_still=True)
            with OpenEXR.File(s.render.filepath) as exr:
                _ = {n: c.pixels for part in exr.parts for n, c in part.channels.items()}
        times.append(time.perf_counter() - start)
    return times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--crowd", type=int, default=200)
    parser.add_argument("--resolution", default="256x256")
    parser.add_argument("--frames", type=int, default=8)
    parser.add_argument("--samples", type=int, default=16)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--baseline", choices=("naive", "vectorised", "both", "none"), default="both",
                        help="naive: from_pydata + Python loops; vectorised: synthgen's mesh build, "
                             "rebuilt every frame with Cycles' default settings")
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
        after_build = np.median(ours[1:] if len(ours) > 1 else ours)
        baselines = {"naive": naive_build, "vectorised": vectorised_build}
        for name in {"both": list(baselines), "none": []}.get(args.baseline, [args.baseline]):
            times = naive_sequence(scene, settings, args.frames, Path(tmp), baselines[name])
            print(f"{name:10s}: {np.median(times):.2f} s/frame median; mean {np.mean(times):.2f} s/frame  "
                  f"-> speed-up {np.mean(times) / np.mean(ours):.2f}x (mean over the sequence), "
                  f"{np.median(times) / after_build:.2f}x per frame after the build")


if __name__ == "__main__":
    main()
