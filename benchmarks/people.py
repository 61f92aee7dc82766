"""--people anny against --people primitive, in the same run: per-frame render cost, crowd build time, peak RSS.

    .venv/bin/python benchmarks/people.py [--crowd 200] [--big 1000] [--resolution 256x256] [--samples 16]

Prints one line per measurement and the anny/primitive ratios.  Targets (issue 12):
per-frame cost at 200 people <= 1.5x, building a 1000-person scene <= 30 s, peak RSS <= 4 GB.
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import tempfile
import time

BUILD = """
import json, resource, sys, time
from synthgen.scene.model import people_geometry
from synthgen.scene.presets import load_preset
from synthgen.scene.sampling import sample_scene
t = time.perf_counter()
scene = sample_scene(load_preset("festival_entrance"), seed=5, crowd={n}, hours=(12, 12), width=640, height=480,
                     people="{people}")
geometry = people_geometry(scene, 0)
build = time.perf_counter() - t
t = time.perf_counter()
people_geometry(scene, 0)
pose = time.perf_counter() - t
print(json.dumps({{"build_s": build, "pose_s": pose, "rss_gb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20,
                  "vertices": sum(len(g.vertices) for g in geometry)}}))
"""


def render(people: str, crowd: int, resolution: str, samples: int, frames: int) -> float:
    """Seconds per frame of a ``frames``-frame sequence (scene build included once)."""
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [sys.executable, "-m", "synthgen", "render", "--people", people, "--crowd", str(crowd),
               "--sequences", "1", "--frames", str(frames), "--resolution", resolution, "--samples", str(samples),
               "--seed", "3", "--out", f"{tmp}/ds", "--quiet"]
        t = time.perf_counter()
        out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
        wall = time.perf_counter() - t
    match = re.search(r"\(([\d.]+) s/frame", out)
    return wall / frames if match is None else float(match.group(1))


def build(people: str, n: int) -> dict:
    code = BUILD.format(n=n, people=people)
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--crowd", type=int, default=200)
    ap.add_argument("--big", type=int, default=1000)
    ap.add_argument("--resolution", default="256x256")
    ap.add_argument("--samples", type=int, default=16)
    ap.add_argument("--frames", type=int, default=3)
    args = ap.parse_args()
    frame = {p: render(p, args.crowd, args.resolution, args.samples, args.frames) for p in ("primitive", "anny")}
    print(f"per frame, {args.crowd} people {args.resolution} {args.samples} spp: primitive {frame['primitive']:.2f} s, "
          f"anny {frame['anny']:.2f} s, ratio {frame['anny'] / frame['primitive']:.2f}x (target <= 1.5x)")
    big = {p: build(p, args.big) for p in ("primitive", "anny")}
    for p, b in big.items():
        print(f"{p}: {args.big}-person scene built in {b['build_s']:.1f} s, re-posed in {b['pose_s']:.2f} s, "
              f"peak RSS {b['rss_gb']:.2f} GB, {b['vertices']} vertices")
    print(f"ratios anny/primitive: build {big['anny']['build_s'] / big['primitive']['build_s']:.2f}x, "
          f"peak RSS {big['anny']['rss_gb'] / big['primitive']['rss_gb']:.2f}x "
          f"(targets: build <= 30 s, RSS <= 4 GB)")


if __name__ == "__main__":
    main()
