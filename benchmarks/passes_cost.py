"""Render cost of ``--passes flow,normal`` against no ``--passes``, measured in one run.

Renders the same dataset (same seed: same scenes, cameras and crowds) with and without the
extra passes, alternating ``--repeat`` times so that a change of machine load hits both alike,
and prints the seconds per frame of each (wall and process CPU, Blender's threads included) and
their ratio.  The issue's budget is <= 1.2x.  Run it niced on a shared machine
(``nice -n 10``): wall time follows the machine's load, CPU time much less.

    nice -n 10 python benchmarks/passes_cost.py                  # 320x240, 16 samples, 1 x 4 frames, Cycles
    nice -n 10 python benchmarks/passes_cost.py --backend raster --frames 10
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from common import add_render_args, timed_render  # noqa: E402



def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_render_args(p, sequences=1, frames=4)
    p.add_argument("--people", default="primitive")
    p.add_argument("--repeat", type=int, default=2, help="pairs, alternating")
    args = p.parse_args()

    kinds = {"plain": (), "flow,normal": ("normal", "flow")}
    tmp = Path(tempfile.mkdtemp(prefix="synthgen-bench-passes-"))
    results: dict[str, list[tuple[float, float, int]]] = {k: [] for k in kinds}
    try:
        for r in range(args.repeat):
            for kind in list(kinds) if r % 2 == 0 else list(kinds)[::-1]:
                results[kind].append(timed_render(tmp / kind.replace(",", "_"), args, people=args.people, passes=kinds[kind]))
                wall, cpu, n = results[kind][-1]
                print(f"run {r + 1} {kind:11s}: {wall / n:.3f} s/frame wall, {cpu / n:.3f} s/frame CPU ({n} frames)")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    per = {k: (statistics.median(w / n for w, _, n in v), statistics.median(c / n for _, c, n in v))
           for k, v in results.items()}
    print(f"{args.backend}, {args.resolution}, {args.samples} samples, crowd {args.crowd} {args.people}, "
          f"{args.hours}, {args.sequences} x {args.frames} frames, median of {args.repeat}:")
    for k, (wall, cpu) in per.items():
        print(f"  {k:11s}: {wall:.3f} s/frame wall, {cpu:.3f} s/frame CPU")
    a, b = per["flow,normal"], per["plain"]
    print(f"flow,normal / plain render cost: {a[0] / b[0]:.3f}x wall, {a[1] / b[1]:.3f}x CPU")


if __name__ == "__main__":
    main()
