"""Sequence rendering throughput: synthgen's pipeline at ``--quality`` against its old 16-spp
setting and against a naive bpy loop, in one run.

The main figure: seconds per frame after the build for a sequence rendered
through the real per-sequence loop (:func:`synthgen.render.job.render_sequence`:
render, annotate, write every pass, append to the manifest) at ``--quality``
(default ``standard``), beside the same loop at the RGB settings synthgen had
before ``--quality`` existed (16 spp, adaptive sampling at 0.02, OIDN with the
accurate prefilter, 4 bounces) rendered the way it was then (one frame after the
other, no overlap of the CPU work with the render), and the RGB PSNR/SSIM of the
first ``--psnr-frames`` frames against ``--quality final`` of the same scene.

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

The people are anny bodies, ``synthgen render``'s default (``--people primitive``
for the primitive ones).

    .venv/bin/python benchmarks/sequence_throughput.py --crowd 200 --resolution 256x256 --frames 6 --baseline none
    .venv/bin/python benchmarks/sequence_throughput.py --crowd 200 --resolution 256x256 --frames 8 --samples 16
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

from common import psnr, rss_mb, ssim  # noqa: E402

from synthgen.backends import RenderSettings, get_backend  # noqa: E402
from synthgen.backends.quality import Quality  # noqa: E402
from synthgen.scene.presets import load_preset  # noqa: E402
from synthgen.scene.model import people_geometry  # noqa: E402
from synthgen.scene.sampling import sample_scene  # noqa: E402

#: synthgen's RGB settings before ``--quality``: the baseline the speed-up is measured against.
OLD_16SPP = Quality(samples=16, denoise=True, denoising_input_passes="RGB_ALBEDO_NORMAL",
                    denoising_prefilter="ACCURATE", denoising_quality="HIGH", max_bounces=4,
                    diffuse_bounces=2, glossy_bounces=2, adaptive_threshold=0.02)


def synthgen_sequence(scene, settings, frames: int, out: Path, overlapped: bool = True) -> list[float]:
    """Render ``frames`` frames of ``scene`` into ``out``.

    Returns the times, in seconds from the start (the build), at which frame 0's render
    returned and then at which each frame was complete (written and in the manifest).

    ``overlapped``: through :func:`synthgen.render.job.render_sequence` (CPU work overlapped
    with the render); else the loop synthgen had before, one step after the other.
    """
    from synthgen.render.config import RenderConfig
    from synthgen.render.job import RenderJob, render_sequence, write_frame

    backend = get_backend("cycles")(settings)
    done = []
    rendered = []
    render = backend.render

    def timed_render(people):
        result = render(people)
        rendered.append(time.perf_counter() - start)
        return result

    backend.render = timed_render
    start = time.perf_counter()
    if overlapped:
        config = RenderConfig(resolution=(settings.width, settings.height), frames=frames, fps=scene.fps,
                              sequences=1, out=str(out))
        job = RenderJob(Path(out), config, scene.preset, len(scene.people), (scene.hour, scene.hour), frozenset())
        render_sequence(job, 0, backend, scene, report=lambda s, f, v: done.append(time.perf_counter() - start))
    else:
        geometry = people_geometry(scene, 0)
        backend.build(scene, scene.geometry(), geometry)
        for f in range(frames):
            if f:
                geometry = people_geometry(scene, f)
            result = backend.render(geometry)
            write_frame(out, scene, 0, f, result, 200.0, geometry)
            done.append(time.perf_counter() - start)
    backend.close()
    return [rendered[0]] + done


def after_build(times: list[float]) -> float:
    """Seconds per frame from frame 0's render to the last frame complete, over the frames after
    frame 0: the build and frame 0's render (Cycles' first full scene sync) are excluded, frame
    0's annotation and writes are not."""
    return (times[-1] - times[0]) / (len(times) - 2) if len(times) > 2 else float("nan")


def final_rgb(scene, width: int, height: int, frames: int) -> list:
    """RGB of the first ``frames`` frames at ``--quality final``."""
    backend = get_backend("cycles")(RenderSettings(width, height, quality="final"))
    geometry = people_geometry(scene, 0)
    backend.build(scene, scene.geometry(), geometry)
    out = []
    for f in range(frames):
        out.append(backend.render_rgb(people_geometry(scene, f)))
    backend.close()
    return out


def profile_frames(scene, settings, frames: int, out: Path) -> dict[str, tuple[float, float]]:
    """Where a frame's time goes, step by step (no overlap): median (wall, CPU) seconds per step
    over frames ``1 .. frames - 1`` (frame 0 follows the build).

    The scene update (Blender's depsgraph, Cycles' mesh sync and BVH rebuild) is the extra time
    of the first render after the people moved: measured as a 1-spp ground-truth render right
    after posing minus the same render again; RGB and ground truth are then timed without it.
    """
    import bpy

    from synthgen.backends.cycles import _quiet
    from synthgen.dataset import format as fmt
    from synthgen.render.annotate import frame_metadata, people_annotations

    backend = get_backend("cycles")(settings)
    steps: dict[str, list[tuple[float, float]]] = {}

    def timed(name, fn):
        t, c = time.perf_counter(), time.process_time()
        value = fn()
        steps.setdefault(name, []).append((time.perf_counter() - t, time.process_time() - c))
        return value

    geometry = people_geometry(scene, 0)
    backend.build(scene, scene.geometry(), geometry)
    s = bpy.context.scene   # the build resets Blender: the scene of this sequence
    for f in range(frames):
        geometry = timed("people's geometry (people_geometry)",
                         lambda: people_geometry(scene, f))
        timed("vertex upload (pose)", lambda: backend.pose(geometry))
        with _quiet():
            timed("update", lambda: backend._render_ground_truth(s))
            depth, instance, semantic = timed("ground-truth render (1 spp, EXR)",
                                              lambda: backend._render_ground_truth(s))
            rgb = timed("RGB render", lambda: backend._render_rgb(s))
        people = timed("annotation", lambda: people_annotations(scene, f, instance, depth, geometry))
        meta = frame_metadata(scene, 0, f, people)
        timed("file writes (6 passes, meta, manifest)", lambda: fmt.write_frame_files(
            out, 0, f, rgb=rgb, depth=depth, instance=instance, semantic=semantic, meta=meta,
            roi_max_depth=200.0))
    backend.close()
    med = {name: (float(np.median([w for w, _ in v[1:]])), float(np.median([c for _, c in v[1:]])))
           for name, v in steps.items()}
    gt = med["ground-truth render (1 spp, EXR)"]
    update = med.pop("update")
    med["scene update + BVH rebuild"] = (max(update[0] - gt[0], 0.0), max(update[1] - gt[1], 0.0))
    return med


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
        people = people_geometry(scene, f)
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
    parser.add_argument("--quality", default="standard", help="synthgen's --quality for the main figure")
    parser.add_argument("--samples", type=int, default=None, help="override the quality's samples")
    parser.add_argument("--device", default="cpu", help="Cycles device of the --quality run (auto, cpu, optix, ...); "
                                                        "the old 16-spp baseline always renders on the CPU")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--people", choices=("anny", "primitive"), default="anny",
                        help="anny bodies (synthgen render's default) or primitive people")
    parser.add_argument("--old", choices=("sequential", "overlapped", "both", "none"), default="sequential",
                        help="the old 16-spp setting in the old one-step-after-the-other loop, in today's "
                             "overlapped loop, both, or not at all")
    parser.add_argument("--psnr-frames", type=int, default=2,
                        help="frames compared against --quality final (0: skip; final costs ~1 min/frame)")
    parser.add_argument("--profile", action="store_true",
                        help="also time each step of a frame, one after the other, at --quality and at the "
                             "old 16-spp setting")
    parser.add_argument("--baseline", choices=("naive", "vectorised", "both", "none"), default="both",
                        help="naive: from_pydata + Python loops; vectorised: synthgen's mesh build, "
                             "rebuilt every frame with Cycles' default settings (both at 16 spp)")
    args = parser.parse_args()
    width, height = (int(x) for x in args.resolution.split("x"))
    from synthgen.backends import resolve_device

    device = resolve_device("cycles", args.device)
    settings = RenderSettings(width, height, args.samples, quality=args.quality, device=device)
    scene = sample_scene(load_preset("festival_entrance"), seed=args.seed, crowd=args.crowd, hours=(13.0, 13.0),
                         width=width, height=height, frames=args.frames, fps=10.0, people=args.people)
    q = settings.rgb_quality()
    print(f"scene: {args.crowd} {args.people} people, {args.frames} frames at {width}x{height}, {os.cpu_count()} CPUs; "
          f"--quality {args.quality}: {q.samples} spp, denoise {q.denoise} ({q.denoising_prefilter} prefilter), "
          f"{q.max_bounces} bounces; device {device.describe()}; load average {os.getloadavg()[0]:.1f}")
    with tempfile.TemporaryDirectory() as tmp:
        ours = synthgen_sequence(scene, settings, args.frames, Path(tmp) / "ours")
        per_frame = after_build(ours)
        print(f"synthgen --quality {args.quality}: build + first render {ours[0]:.2f} s, then {per_frame:.2f} "
              f"s/frame; mean {ours[-1] / args.frames:.2f} s/frame over the sequence; RSS {rss_mb():.0f} MB")
        old_settings = RenderSettings(width, height, quality=OLD_16SPP)
        runs = {"sequential": [False], "overlapped": [True], "both": [False, True], "none": []}[args.old]
        for overlapped in runs:
            old = synthgen_sequence(scene, old_settings, args.frames, Path(tmp) / f"old{int(overlapped)}", overlapped)
            loop = "overlapped loop" if overlapped else "old sequential loop"
            print(f"old 16 spp ({loop}): build + first render {old[0]:.2f} s, then {after_build(old):.2f} "
                  f"s/frame; mean {old[-1] / args.frames:.2f} s/frame -> --quality {args.quality} is "
                  f"{after_build(old) / per_frame:.2f}x faster per frame after the build")
        if args.psnr_frames > 0:
            import cv2

            n = min(args.psnr_frames, args.frames)
            t0 = time.perf_counter()
            finals = final_rgb(scene, width, height, n)
            t_final = (time.perf_counter() - t0) / n
            for name in ["ours"] + [f"old{int(o)}" for o in runs[:1]]:
                rgbs = [cv2.imread(str(Path(tmp) / name / "sequences" / "0000" / "rgb" / f"{f:06d}.png"))[..., ::-1]
                        for f in range(n)]
                label = f"--quality {args.quality}" if name == "ours" else "old 16 spp"
                print(f"{label} against --quality final, frames 0-{n - 1}: PSNR "
                      f"{np.mean([psnr(a, b) for a, b in zip(rgbs, finals)]):.2f} dB, SSIM "
                      f"{np.mean([ssim(a, b) for a, b in zip(rgbs, finals)]):.4f}  (final: {t_final:.1f} s/frame)")
        if args.profile:
            profiles = {f"--quality {args.quality}": profile_frames(scene, settings, args.frames, Path(tmp) / "p1"),
                        "old 16 spp": profile_frames(scene, old_settings, args.frames, Path(tmp) / "p2")}
            names = list(next(iter(profiles.values())))
            print("\n| step (median of frames 1..) | " + " | ".join(f"{k} wall s | CPU s" for k in profiles) + " |")
            print("|---|" + "---|---|" * len(profiles))
            for name in names:
                print(f"| {name} | " + " | ".join(f"{p[name][0]:.3f} | {p[name][1]:.3f}" for p in profiles.values())
                      + " |")
            print("| sum of the steps | " + " | ".join(
                f"{sum(v[0] for v in p.values()):.3f} | {sum(v[1] for v in p.values()):.3f}"
                for p in profiles.values()) + " |")
        baselines = {"naive": naive_build, "vectorised": vectorised_build}
        naive_settings = RenderSettings(width, height, 16)
        for name in {"both": list(baselines), "none": []}.get(args.baseline, [args.baseline]):
            times = naive_sequence(scene, naive_settings, args.frames, Path(tmp), baselines[name])
            print(f"{name:10s}: {np.median(times):.2f} s/frame median; mean {np.mean(times):.2f} s/frame  "
                  f"-> speed-up {np.mean(times) / (ours[-1] / args.frames):.2f}x (mean over the sequence), "
                  f"{np.median(times) / per_frame:.2f}x per frame after the build")
    print(f"load average at the end: {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
