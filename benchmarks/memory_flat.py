"""Resident memory over a long render: is it flat?

Renders ``--sequences`` x ``--frames`` frames through the real pipeline
(``render_dataset``: scene rebuilt per sequence, people animated within one)
and prints the process's resident set size after frame 20 and after the last
frame, and their ratio.  Blender datablocks, images and caches must not
accumulate (the target: the last frame within 10% of frame 20).

    .venv/bin/python benchmarks/memory_flat.py --sequences 10 --frames 20
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from common import rss_mb  # noqa: E402

from synthgen.render.config import RenderConfig  # noqa: E402
from synthgen.render.pipeline import render_dataset  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sequences", type=int, default=10)
    parser.add_argument("--frames", type=int, default=20)
    parser.add_argument("--crowd", type=int, default=60)
    parser.add_argument("--resolution", default="96x72")
    parser.add_argument("--samples", type=int, default=1)
    args = parser.parse_args()
    width, height = (int(x) for x in args.resolution.split("x"))
    samples: list[tuple[int, float]] = []
    start = time.perf_counter()

    def on_frame(seq: int, frame: int) -> None:
        samples.append((len(samples) + 1, rss_mb()))

    with tempfile.TemporaryDirectory() as tmp:
        config = RenderConfig(crowd=args.crowd, hours="day", sequences=args.sequences, frames=args.frames,
                              resolution=(width, height), samples=args.samples, seed=5, out=f"{tmp}/ds")
        render_dataset(config, progress=False, on_frame=on_frame)
    total = len(samples)
    at20 = dict(samples).get(20, float("nan"))
    last = samples[-1][1]
    print(f"{total} frames ({args.sequences} sequences x {args.frames}, {args.crowd} people, {width}x{height}) "
          f"in {time.perf_counter() - start:.0f} s")
    for n, mb in samples:
        if n in (1, 10, 20, 50, 100, 150, 200) or n == total:
            print(f"  after frame {n:4d}: RSS {mb:7.1f} MB")
    print(f"RSS after frame {total} / after frame 20 = {last / at20:.3f} (target <= 1.10)")


if __name__ == "__main__":
    main()
