"""RGB quality against render time: each ``--quality``, and N spp with and without denoising.

For every image size, on the render benchmarks' scene (``festival_entrance``,
200 people, dataset seed 0 sequence 1, see :func:`common.festival_scene`):

* a reference RGB of frame 0 at ``--reference-spp`` samples (the ``final``
  settings with that many samples and adaptive sampling at 0.001), cached in
  ``--cache`` because it takes minutes;
* for each ``--quality`` and for each of ``--spp`` with and without denoising
  (the ``standard`` settings with the samples replaced): seconds per RGB frame
  (median of ``--frames`` timed renders after a warm-up, each moving the people,
  so the per-frame scene update is included; CPU seconds beside it), and the
  PSNR / SSIM of the warm-up render of frame 0 against the reference.

Ground truth is not timed here: it is one unfiltered sample whatever the quality
(``benchmarks/sequence_throughput.py`` times whole frames).

    .venv/bin/python benchmarks/render_quality.py --sizes 256x256 --reference-spp 1024
    .venv/bin/python benchmarks/render_quality.py --sizes 640x480 --reference-spp 256 --spp 1,4,16 --frames 1
    .venv/bin/python benchmarks/render_quality.py --plot docs/images/render_quality.png --json out/rq.json
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from common import festival_scene, psnr, ssim, time_calls  # noqa: E402


def reference(settings_cls, backend_cls, scene, environment, geometry, width: int, height: int, spp: int,
              cache: Path):
    """Frame 0's RGB at ``spp`` samples with the ``final`` settings (cached as .npy)."""
    from synthgen.backends.quality import QUALITIES

    path = cache / f"reference_{width}x{height}_{spp}spp_{len(geometry[0])}people.npy"
    if path.exists():
        return np.load(path), float("nan")
    quality = replace(QUALITIES["final"], samples=spp, adaptive_threshold=0.001)
    backend = backend_cls(settings_cls(width, height, quality=quality))
    backend.build(scene, environment, geometry[0])
    t0 = time.perf_counter()
    rgb = backend.render_rgb(geometry[0])
    seconds = time.perf_counter() - t0
    backend.close()
    cache.mkdir(parents=True, exist_ok=True)
    np.save(path, rgb)
    return rgb, seconds


def measure(settings_cls, backend_cls, scene, environment, geometry, width: int, height: int, quality,
            frames: int, ref) -> dict:
    """Time ``quality``'s RGB render and compare its frame-0 image with ``ref``."""
    backend = backend_cls(settings_cls(width, height, quality=quality))
    backend.build(scene, environment, geometry[0])
    first = {}

    def render(people):
        image = backend.render_rgb(people)
        first.setdefault("rgb", image)   # the warm-up call renders frame 0

    cpu: dict[str, float] = {}
    seconds, _ = time_calls(render, frames, geometry, cpu, "rgb")
    backend.close()
    return {"s_per_frame": seconds, "cpu_s_per_frame": cpu["rgb"], "psnr_db": psnr(first["rgb"], ref),
            "ssim": ssim(first["rgb"], ref)}


def plot(rows: list[dict], path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sizes = sorted({r["size"] for r in rows}, key=lambda s: int(s.split("x")[0]))
    fig, axes = plt.subplots(1, len(sizes), figsize=(5.2 * len(sizes), 4.0), squeeze=False)
    for ax, size in zip(axes[0], sizes):
        for denoise, style in ((True, "o-"), (False, "s--")):
            pts = sorted((r["s_per_frame"], r["psnr_db"], r["spp"]) for r in rows
                         if r["size"] == size and r["kind"] == "spp" and r["denoise"] == denoise)
            if pts:
                ax.plot([p[0] for p in pts], [p[1] for p in pts], style,
                        label="N spp + OIDN" if denoise else "N spp, no denoising")
                for x, y, n in pts:
                    ax.annotate(f"{n}", (x, y), textcoords="offset points", xytext=(4, -10), fontsize=7)
        for r in rows:
            if r["size"] == size and r["kind"] == "quality":
                ax.plot(r["s_per_frame"], r["psnr_db"], "*", markersize=13, label=f"--quality {r['name']}")
        ax.axhline(30.0, color="grey", lw=0.6, ls=":")
        ax.set_xscale("log")
        ax.set_xlabel("seconds per RGB frame (2 CPU cores)")
        ax.set_ylabel("PSNR against the reference, dB")
        ref = next(r["reference_spp"] for r in rows if r["size"] == size)
        ax.set_title(f"{size}, 200 people, against {ref} spp")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sizes", default="256x256,640x480", help="comma-separated WIDTHxHEIGHT")
    parser.add_argument("--reference-spp", type=int, default=1024)
    parser.add_argument("--spp", default="1,4,16,64", help="comma-separated samples per pixel")
    parser.add_argument("--qualities", default="draft,standard,final")
    parser.add_argument("--frames", type=int, default=2, help="timed renders per setting (after one warm-up)")
    parser.add_argument("--crowd", type=int, default=200)
    parser.add_argument("--cache", default="out/benchmarks", help="folder for the cached references")
    parser.add_argument("--plot", default=None, metavar="PNG")
    parser.add_argument("--json", default=None, metavar="FILE", help="also write the rows as JSON")
    parser.add_argument("--merge", nargs="*", default=[], metavar="JSON",
                        help="rows of earlier runs (--json files) to add to the plot; --sizes '' renders nothing")
    args = parser.parse_args(argv)

    from synthgen.backends import RenderSettings, get_backend
    from synthgen.backends.quality import QUALITIES

    backend_cls = get_backend("cycles")
    rows: list[dict] = []
    print(f"{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.1f}; reference {args.reference_spp} spp")
    print("| size | setting | s/frame (RGB) | CPU s | PSNR dB | SSIM |")
    print("|---|---|---|---|---|---|")
    for size in (s for s in args.sizes.split(",") if s):
        width, height = (int(x) for x in size.lower().split("x"))
        scene, environment, geometry = festival_scene(width, height, args.crowd, frames=3)
        ref, t_ref = reference(RenderSettings, backend_cls, scene, environment, geometry, width, height,
                               args.reference_spp, Path(args.cache))
        if t_ref == t_ref:
            print(f"| {size} | reference, {args.reference_spp} spp | {t_ref:.1f} (one render) | | | |")
        settings = [("quality", name, get_quality_row(QUALITIES, name)) for name in args.qualities.split(",") if name]
        for spp in (int(n) for n in args.spp.split(",") if n):
            for denoise in (True, False):
                settings.append(("spp", f"{spp} spp" + (" + OIDN" if denoise else ""),
                                 replace(QUALITIES["standard"], samples=spp, denoise=denoise)))
        for kind, name, quality in settings:
            r = measure(RenderSettings, backend_cls, scene, environment, geometry, width, height, quality,
                        1 if quality.samples >= 128 else args.frames, ref)
            r.update(size=size, kind=kind, name=name, spp=quality.samples, denoise=quality.denoise,
                     reference_spp=args.reference_spp, load=os.getloadavg()[0])
            rows.append(r)
            label = f"--quality {name} ({quality.samples} spp)" if kind == "quality" else name
            print(f"| {size} | {label} | {r['s_per_frame']:.2f} | {r['cpu_s_per_frame']:.2f} | "
                  f"{r['psnr_db']:.2f} | {r['ssim']:.4f} |", flush=True)
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(rows, indent=1))
    if args.plot:
        merged = [r for path in args.merge for r in json.loads(Path(path).read_text())]
        plot(merged + rows, args.plot)
        print(f"plot: {args.plot}")
    print(f"load average at the end: {os.getloadavg()[0]:.1f}")
    return 0


def get_quality_row(qualities: dict, name: str):
    """The settings of ``--quality name`` (unknown names stop the benchmark with a clear message)."""
    if name not in qualities:
        raise SystemExit(f"--qualities: unknown quality {name!r} (known: {', '.join(qualities)})")
    return qualities[name]


if __name__ == "__main__":
    raise SystemExit(main())
