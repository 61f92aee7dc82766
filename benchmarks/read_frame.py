"""Benchmark: read rgb + depth + roi of a frame through ``synthgen.open_dataset``.

Renders nothing.  With ``--data DIR`` it times that dataset; otherwise it writes a
640x480 fake dataset with the format writers (``synthgen.testing.write_frame``) into a
temporary folder.  Every read uses a new ``Frame`` object (nothing cached by synthgen;
the files are in the OS page cache after the first pass, so "cold-ish").

    python benchmarks/read_frame.py                    # fake 640x480, 40 frames
    python benchmarks/read_frame.py --data out/demo --passes 3

Prints the median (and p90) wall milliseconds per frame and per pass, and the median
process CPU milliseconds per frame; target <= 15 ms.  On a shared machine the wall
time includes waiting for the CPU: compare the CPU number, or run it when idle.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from synthgen import open_dataset
from synthgen.dataset import Frame
from synthgen.testing import fake_frame_arrays, write_frame, write_header

TARGET_MS = 15.0


def make_fake(root: Path, frames: int, width: int = 640, height: int = 480, people: int = 20) -> Path:
    """A one-sequence fake dataset whose files decode about as slowly as rendered ones: the RGB
    looks like a photo (smooth shading + sensor-like noise), the depth has per-pixel detail."""
    import cv2

    from synthgen.tools.colorize import colorize_semantic

    write_header(root, width, height)
    rng = np.random.default_rng(0)
    for f in range(frames):
        depth, instance, semantic = fake_frame_arrays(width, height, 0, f, people)
        # rendered depth varies at every pixel (surface detail): ZIP then compresses it no better
        # than a real frame's (~1 MB at 640x480) instead of to a few KB
        depth *= 1 + 0.01 * rng.random(depth.shape, dtype=np.float32)
        base = colorize_semantic(semantic).astype(np.float32)
        shade = np.linspace(0.6, 1.1, height, dtype=np.float32)[:, None, None]
        noise = cv2.GaussianBlur(rng.normal(0, 10, (height, width, 3)).astype(np.float32), (0, 0), 0.8)
        rgb = np.clip(base * shade + noise, 0, 255).astype(np.uint8)
        write_frame(root, 0, f, depth, instance, semantic, rgb)
    return root


def time_reads(root: Path, passes: int) -> dict[str, np.ndarray]:
    """Milliseconds per frame (``total``) and per pass, one sample per frame and pass, plus the
    process CPU time per frame (``cpu``: all threads; unlike wall time it barely changes when
    other jobs share the machine)."""
    ds = open_dataset(root)
    keys = [(f.sequence, f.index) for f in ds.frames()]
    out: dict[str, list[float]] = {"rgb": [], "depth": [], "roi": [], "total": [], "cpu": []}
    for _ in range(passes):
        for seq, idx in keys:
            frame = Frame(ds.root, seq, idx)          # new object: nothing cached
            c0 = time.process_time()
            t0 = time.perf_counter()
            frame.rgb
            t1 = time.perf_counter()
            frame.depth
            t2 = time.perf_counter()
            frame.roi
            t3 = time.perf_counter()
            out["cpu"].append(time.process_time() - c0)
            out["rgb"].append(t1 - t0)
            out["depth"].append(t2 - t1)
            out["roi"].append(t3 - t2)
            out["total"].append(t3 - t0)
    return {k: np.asarray(v) * 1000 for k, v in out.items()}


def _load() -> str:
    try:
        import os

        return f"{os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs"
    except OSError:
        return "?"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--data", default=None, help="an existing dataset (default: a fake 640x480 one)")
    p.add_argument("--frames", type=int, default=40, help="frames of the fake dataset")
    p.add_argument("--passes", type=int, default=3, help="times every frame is read (the first warms the cache)")
    args = p.parse_args(argv)

    with tempfile.TemporaryDirectory(prefix="synthgen-bench-") as tmp:
        if args.data:
            root = Path(args.data)
        else:
            t = time.perf_counter()
            root = make_fake(Path(tmp) / "ds", args.frames)
            print(f"wrote a fake 640x480 dataset of {args.frames} frames in {time.perf_counter() - t:.1f} s")
        ds = open_dataset(root)
        f0 = ds.frames()[0]
        h, w = f0.depth.shape
        sizes = {n: f0.path(n).stat().st_size / 1024 for n in ("rgb", "depth", "roi")}
        print(f"{root}: {len(ds)} frames of {w}x{h}; file sizes "
              + ", ".join(f"{n} {s:.0f} KiB" for n, s in sizes.items()))
        ms = time_reads(root, args.passes)
    for name in ("rgb", "depth", "roi"):
        v = ms[name]
        print(f"  {name:<6} median {np.median(v):6.2f} ms   p90 {np.percentile(v, 90):6.2f} ms")
    total = ms["total"]
    med = float(np.median(total))
    verdict = "OK" if med <= TARGET_MS else "SLOWER than"
    print(f"rgb + depth + roi: median {med:.2f} ms/frame wall, p90 {np.percentile(total, 90):.2f} ms, "
          f"median {np.median(ms['cpu']):.2f} ms CPU, over {total.size} reads "
          f"({verdict} the {TARGET_MS:g} ms target; load average {_load()})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
