"""Helpers shared by the benchmark scripts."""

from __future__ import annotations

import shutil
import time
from pathlib import Path


def add_render_args(parser, *, sequences: int, frames: int) -> None:
    """The render flags the render-timing benchmarks share (backend, size, samples, crowd, hours, seed)."""
    parser.add_argument("--backend", default="cycles")
    parser.add_argument("--resolution", default="320x240")
    parser.add_argument("--samples", type=int, default=16)
    parser.add_argument("--crowd", type=int, default=100)
    parser.add_argument("--hours", default="day")
    parser.add_argument("--sequences", type=int, default=sequences)
    parser.add_argument("--frames", type=int, default=frames)
    parser.add_argument("--seed", type=int, default=0)


def rss_mb() -> float:
    """This process's resident set size in MiB (Linux /proc)."""
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return float("nan")


def festival_scene(width: int, height: int, crowd: int = 200, frames: int = 4, seed: int | None = None,
                   hours: tuple[float, float] = (11.0, 13.0)):
    """The scene the render benchmarks time: ``festival_entrance``, dataset seed 0, sequence 1
    (a camera that sees most of the crowd) unless ``seed`` (a scene seed) is given.

    Returns
    -------
    scene : synthgen.scene.model.Scene
    environment : synthgen.scene.model.Environment
        ``scene.geometry()``.
    geometry : list of list of PersonGeometry
        The posed people of frames ``0 .. frames - 1``.
    """
    from synthgen.scene.model import person_geometry
    from synthgen.scene.presets import load_preset
    from synthgen.scene.sampling import sample_scene, sequence_seed

    scene = sample_scene(load_preset("festival_entrance"), seed=sequence_seed(0, 1) if seed is None else seed,
                         crowd=crowd, hours=hours, width=width, height=height, frames=frames, fps=10.0)
    geometry = [[person_geometry(p, s) for p, s in zip(scene.people, scene.frames[f])] for f in range(frames)]
    return scene, scene.geometry(), geometry


def time_calls(fn, frames: int, geometry: list, cpu: dict | None = None, name: str | None = None):
    """Median wall seconds per call of ``fn(geometry[k])`` over ``frames`` calls after one warm-up.

    Every timed call gets the next frame's people (so each one moves them).  The median
    process CPU seconds (all threads) per call goes to ``cpu[name]``: on a machine shared with
    other jobs, wall time depends on the load, CPU time much less.

    Returns
    -------
    median : float
    times : list of float
        Every timed call, seconds.
    """
    import statistics
    import time

    fn(geometry[0])
    times, cpu_times = [], []
    for f in range(frames):
        t0, c0 = time.perf_counter(), time.process_time()
        fn(geometry[(f + 1) % len(geometry)])
        times.append(time.perf_counter() - t0)
        cpu_times.append(time.process_time() - c0)
    if cpu is not None and name:
        cpu[name] = statistics.median(cpu_times)
    return statistics.median(times), times


def psnr(image, reference) -> float:
    """Peak signal-to-noise ratio of two uint8 images, dB (inf when identical)."""
    import numpy as np

    mse = float(np.mean((np.asarray(image, dtype=np.float64) - np.asarray(reference, dtype=np.float64)) ** 2))
    return float("inf") if mse == 0 else 10.0 * float(np.log10(255.0 ** 2 / mse))


def ssim(image, reference) -> float:
    """Mean structural similarity of two uint8 RGB images (Gaussian window, sigma 1.5, on luma)."""
    import cv2
    import numpy as np

    def luma(x):
        x = np.asarray(x, dtype=np.float64)
        return x[..., 0] * 0.299 + x[..., 1] * 0.587 + x[..., 2] * 0.114 if x.ndim == 3 else x

    a, b = luma(image), luma(reference)
    c1, c2 = (0.01 * 255) ** 2, (0.03 * 255) ** 2

    def blur(x):
        return cv2.GaussianBlur(x, (11, 11), 1.5)

    mu_a, mu_b = blur(a), blur(b)
    var_a, var_b = blur(a * a) - mu_a ** 2, blur(b * b) - mu_b ** 2
    cov = blur(a * b) - mu_a * mu_b
    s = ((2 * mu_a * mu_b + c1) * (2 * cov + c2)) / ((mu_a ** 2 + mu_b ** 2 + c1) * (var_a + var_b + c2))
    return float(s.mean())


def timed_render(out: Path, args, **config) -> tuple[float, float, int]:
    """(wall seconds, CPU seconds, frames) of one ``render_dataset`` into a fresh ``out``.

    ``args`` carries the shared flags (crowd, hours, sequences, frames, resolution, samples,
    seed, backend); ``config`` the RenderConfig fields a benchmark compares (camera, passes...).
    """
    from synthgen.render.config import RenderConfig, parse_resolution
    from synthgen.render.pipeline import render_dataset

    shutil.rmtree(out, ignore_errors=True)
    config = RenderConfig(crowd=args.crowd, hours=args.hours, sequences=args.sequences, frames=args.frames,
                          resolution=parse_resolution(args.resolution), samples=args.samples, seed=args.seed,
                          backend=args.backend, out=str(out), **config)
    t0, c0 = time.perf_counter(), time.process_time()
    summary = render_dataset(config, progress=False)
    return time.perf_counter() - t0, time.process_time() - c0, summary.rendered
