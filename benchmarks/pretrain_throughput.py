"""Pre-training throughput: views per hour for ``--views 1`` against ``--views 8``, in one run.

Renders the same scene builds (``--builds`` of the outdoor mix, dataset seed ``--seed``) through
the real pipeline (:func:`synthgen.render.pipeline.render_dataset`, one worker) once with one
camera per build and once with eight, at each ``--setting`` (default: 160x120 ``draft`` and
256x256 ``standard``), with ``--crowd`` (200) anny people, and prints per view:

* ``build``: sampling the scene (crowd, motion, bodies' phenotypes), drawing the extra views'
  cameras, posing the people, and building it in Blender (meshes, materials, world);
* ``render``: Cycles (RGB and ground truth), camera moves included;
* ``write``: annotation, the camera model, PNG/EXR writes and the manifest (the rest);

and the views per hour and the ratio of ``--views 8`` to ``--views 1``.  Issue 22's target:
<= 0.72 s per view at 160x120 draft with ``--views 8`` (10,000 views in 2 hours on 2 cores).

    nice -n 10 .venv/bin/python benchmarks/pretrain_throughput.py --builds 2
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

OUTDOOR_MIX = "festival_entrance:1,park:1,plaza:1,station_square:1,street:1"
SETTINGS = ("160x120:draft", "256x256:standard")


class Timers:
    """Exclusive wall seconds per step (a step timed inside another is not counted twice)."""

    def __init__(self) -> None:
        self.seconds: dict[str, float] = defaultdict(float)
        self._stack: list[list] = []

    def wrap(self, name: str, fn):
        def timed(*args, **kwargs):
            frame = [name, time.perf_counter(), 0.0]   # name, start, time of nested steps
            self._stack.append(frame)
            try:
                return fn(*args, **kwargs)
            finally:
                self._stack.pop()
                spent = time.perf_counter() - frame[1]
                self.seconds[name] += spent - frame[2]
                if self._stack:
                    self._stack[-1][2] += spent
        return timed


def instrument(timers: Timers):
    """Time the pipeline's steps (returns a function that undoes it)."""
    from synthgen.render import job as job_module
    from synthgen.render import local

    saved = [(job_module.RenderJob, "scene", job_module.RenderJob.scene),
             (job_module.RenderJob, "views", job_module.RenderJob.views),
             (job_module, "people_geometry", job_module.people_geometry),
             (local, "make_backend", local.make_backend)]
    job_module.RenderJob.scene = timers.wrap("sample", job_module.RenderJob.scene)
    job_module.RenderJob.views = timers.wrap("views", job_module.RenderJob.views)
    job_module.people_geometry = timers.wrap("pose", job_module.people_geometry)
    make = local.make_backend

    def make_backend(config, *args, **kwargs):
        backend = make(config, *args, **kwargs)
        for name, step in (("build", "blender build"), ("set_camera", "render"), ("render", "render")):
            if hasattr(backend, name):
                setattr(backend, name, timers.wrap(step, getattr(backend, name)))
        return backend

    local.make_backend = make_backend

    def undo() -> None:
        for owner, name, value in saved:
            setattr(owner, name, value)
    return undo


def run(width: int, height: int, quality: str, views: int, args) -> dict:
    from synthgen.render.config import RenderConfig
    from synthgen.render.pipeline import render_dataset

    timers = Timers()
    undo = instrument(timers)
    try:
        with tempfile.TemporaryDirectory(prefix="synthgen-pretrain-") as tmp:
            config = RenderConfig(scene=args.scene, crowd=args.crowd, sequences=args.builds, views=views,
                                  frames=1, resolution=(width, height), quality=quality, seed=args.seed,
                                  people=args.people, camera=args.camera, hours=args.hours,
                                  out=str(Path(tmp) / "ds"))
            start = time.perf_counter()
            summary = render_dataset(config, progress=False)
            wall = time.perf_counter() - start
    finally:
        undo()
    s = timers.seconds
    n = summary.rendered
    build = s["sample"] + s["views"] + s["pose"] + s["blender build"]
    render = s["render"]
    return {"views": n, "wall": wall, "build": build, "render": render, "write": wall - build - render,
            "steps": dict(s)}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--builds", type=int, default=2, help="scene builds per run (default 2)")
    p.add_argument("--crowd", type=int, default=200)
    p.add_argument("--people", default="anny")
    p.add_argument("--scene", default=OUTDOOR_MIX)
    p.add_argument("--camera", default="cctv")
    p.add_argument("--hours", default="6-22")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--setting", action="append", default=None,
                   help="WIDTHxHEIGHT:QUALITY, repeatable (default: 160x120:draft and 256x256:standard)")
    p.add_argument("--views", type=int, nargs=2, default=(1, 8), metavar=("FEW", "MANY"))
    args = p.parse_args()
    if args.people == "anny":
        # one-off per process (import, model load): not a per-build cost, so outside the timings
        from synthgen.scene.presets import load_preset
        from synthgen.scene.sampling import sample_scene

        start = time.perf_counter()
        sample_scene(load_preset("plaza"), seed=0, crowd=2, hours=(12.0, 12.0), width=64, height=48, people="anny")
        print(f"anny warm-up (once per process, not timed below): {time.perf_counter() - start:.1f} s")
    print(f"{args.builds} builds of {args.scene}, {args.crowd} {args.people} people, --camera {args.camera}, "
          f"--hours {args.hours}, seed {args.seed}, one worker")
    print(f"{'setting':<20} {'views':>5} {'rendered':>8} {'s/view':>7} {'views/h':>8}  "
          f"{'build':>6} {'render':>6} {'write':>6}  (s/view)   steps (s, whole run)")
    for setting in args.setting or SETTINGS:
        size, quality = setting.split(":")
        width, height = (int(v) for v in size.lower().split("x"))
        per_view = {}
        for views in args.views:
            r = run(width, height, quality, views, args)
            n = max(r["views"], 1)
            per_view[views] = r["wall"] / n
            steps = ", ".join(f"{k} {v:.1f}" for k, v in sorted(r["steps"].items()))
            print(f"{setting:<20} {views:>5} {r['views']:>8} {r['wall'] / n:>7.2f} {3600 * n / r['wall']:>8.0f}  "
                  f"{r['build'] / n:>6.2f} {r['render'] / n:>6.2f} {r['write'] / n:>6.2f}             {steps}",
                  flush=True)
        few, many = args.views
        print(f"{setting:<20} --views {many} is {per_view[few] / per_view[many]:.2f}x the views/hour of "
              f"--views {few}", flush=True)


if __name__ == "__main__":
    main()
