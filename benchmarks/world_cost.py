"""Frame cost of today's tree against a baseline revision, in one run (issue #13's cost criterion).

"Render cost at 256x256 and 16 spp stays within 1.5x of today's frame cost at the same crowd.
Measure it in the same run."  The baseline is a git revision (default ``575017c``, the commit
before the world work), extracted read-only with ``git archive REV | tar -x`` into a temporary
folder; "current" is the working tree this script lives in, uncommitted changes included.

Each run is a fresh subprocess of this venv's Python with ``PYTHONPATH`` pointing at one tree
(its ``synthgen``, its presets and its ``benchmarks/``), which renders the same sequence
through that tree's own ``benchmarks/sequence_throughput.synthgen_sequence`` (the real
per-sequence loop: render RGB and labels, annotate, write every pass, append to the manifest)
and reports that tree's ``after_build`` figure: seconds per frame from the return of frame 0's
render (after the build and Cycles' first full scene sync) to the last frame in the manifest,
over the frames after frame 0.  Process CPU seconds (all threads) over the same span are
reported beside it: on a shared machine they move less with the load than wall time.

Runs alternate baseline / current (A B A B ...) for ``--repeats`` pairs; the script prints
every run, the medians, the ratio of the medians (current / baseline) and the median of the
pair-by-pair ratios.  ``--baseline-tree`` / ``--current-tree`` compare two source folders instead
(e.g. a copy of the tree before and after a change); every run checks that ``synthgen``, the
preset and the timing loop came from its own tree.

    .venv/bin/python benchmarks/world_cost.py                         # festival_entrance, 200 people, 256x256, 16 spp
    .venv/bin/python benchmarks/world_cost.py --baseline-rev HEAD~2 --repeats 3 --frames 6
    .venv/bin/python benchmarks/world_cost.py --scene plaza --crowd 100 --json out/benchmarks/world_cost.json
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent

#: Runs in the subprocess, with PYTHONPATH = TREE:TREE/benchmarks and the working folder a
#: fresh temporary one (so nothing of this repository is imported unless TREE is it).
WORKER = r"""
import json, os, sys, time
from pathlib import Path

args = json.loads(sys.argv[1])
tree = Path(args["tree"]).resolve()
import sequence_throughput as st                       # TREE/benchmarks: that tree's timing loop
import synthgen
from synthgen.backends import RenderSettings
from synthgen.scene.catalog import preset_path
from synthgen.scene.presets import load_preset
from synthgen.scene.sampling import sample_scene

for name, path in (("synthgen", synthgen.__file__), ("preset", preset_path(args["scene"])),
                   ("sequence_throughput", st.__file__)):
    if tree not in Path(path).resolve().parents:
        raise SystemExit(f"world_cost worker: {name} came from {path}, not from {tree}")
width, height = args["width"], args["height"]
scene = sample_scene(load_preset(args["scene"]), seed=args["seed"], crowd=args["crowd"],
                     hours=(args["hour"], args["hour"]), width=width, height=height,
                     frames=args["frames"], fps=10.0)
settings = RenderSettings(width, height, args["samples"], quality=args["quality"])
cpu = {}
real_get_backend = st.get_backend

def get_backend(name):
    cls = real_get_backend(name)

    def make(s):
        backend = cls(s)
        render, close = backend.render, backend.close

        def timed_render(people):
            result = render(people)
            cpu.setdefault("first_render", time.process_time())
            return result

        def timed_close():
            cpu.setdefault("close", time.process_time())
            return close()

        backend.render, backend.close = timed_render, timed_close
        return backend
    return make

st.get_backend = get_backend
out = Path(args["out"])
times = st.synthgen_sequence(scene, settings, args["frames"], out)
print("WORLD_COST " + json.dumps({
    "wall_s_per_frame": st.after_build(times),
    "cpu_s_per_frame": (cpu["close"] - cpu["first_render"]) / (len(times) - 2),
    "build_and_first_render_s": times[0],
    "frames": args["frames"],
    "synthgen": synthgen.__file__,
    "preset": str(preset_path(args["scene"])),
    "load_average": os.getloadavg()[0],
}))
"""


def extract(rev: str, dest: Path) -> Path:
    """``git archive REV | tar -x -C dest`` (read-only on the repository); returns ``dest``.

    The presets of the extracted tree are made importable as ``synthgen.scenes`` through a
    symlink ``synthgen/scenes -> ../scenes`` inside ``dest`` (an editable install maps that
    package onto the repository's own ``scenes/``, which must not leak into the baseline).
    """
    dest.mkdir(parents=True, exist_ok=True)
    archive = subprocess.Popen(["git", "-C", str(REPO), "archive", rev], stdout=subprocess.PIPE)
    subprocess.run(["tar", "-x", "-C", str(dest)], stdin=archive.stdout, check=True)
    archive.stdout.close()
    if archive.wait() != 0:
        raise SystemExit(f"world_cost: git archive {rev} failed")
    link = dest / "synthgen" / "scenes"
    if (dest / "scenes").is_dir() and not link.exists():
        link.symlink_to(Path("..") / "scenes")
    return dest


def run_once(tree: Path, params: dict, tmp: Path, label: str, timeout: float) -> dict:
    """One subprocess render of the sequence with ``tree``; the worker's figures."""
    work = Path(tempfile.mkdtemp(prefix=f"{label}-", dir=tmp))
    env = {**os.environ, "PYTHONPATH": f"{tree}{os.pathsep}{tree / 'benchmarks'}"}
    env.pop("PYTHONSTARTUP", None)
    args = {**params, "tree": str(tree), "out": str(work / "out")}
    proc = subprocess.run([sys.executable, "-c", WORKER, json.dumps(args)], cwd=work, env=env,
                          capture_output=True, text=True, timeout=timeout)
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("WORLD_COST ")]
    if proc.returncode != 0 or not lines:
        tail = "\n".join((proc.stdout + proc.stderr).strip().splitlines()[-15:])
        raise SystemExit(f"world_cost: the {label} run failed (exit {proc.returncode}):\n{tail}")
    return json.loads(lines[-1][len("WORLD_COST "):])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--baseline-rev", default="575017c",
                        help="git revision of the baseline tree (default: 575017c, before the world work)")
    parser.add_argument("--baseline-tree", default=None,
                        help="a source folder (synthgen/, benchmarks/, and its presets importable as "
                             "synthgen.scenes, e.g. a symlink synthgen/scenes -> ../scenes) to use as the "
                             "baseline instead of --baseline-rev")
    parser.add_argument("--current-tree", default=None,
                        help="a source folder to use as 'current' instead of this working tree")
    parser.add_argument("--scene", default="festival_entrance", help="preset name (in both trees)")
    parser.add_argument("--crowd", type=int, default=200)
    parser.add_argument("--resolution", default="256x256")
    parser.add_argument("--samples", type=int, default=16, help="Cycles RGB samples per pixel")
    parser.add_argument("--quality", default="standard", help="--quality whose other RGB settings apply")
    parser.add_argument("--frames", type=int, default=4, help="frames of the sequence (>= 3)")
    parser.add_argument("--seed", type=int, default=1, help="scene seed (the same in both trees)")
    parser.add_argument("--hour", type=float, default=13.0, help="local hour of the sequence")
    parser.add_argument("--repeats", type=int, default=2, help="baseline/current pairs, alternating")
    parser.add_argument("--timeout", type=float, default=900.0, help="seconds per run")
    parser.add_argument("--json", default=None, help="also write every run and the summary here")
    args = parser.parse_args(argv)
    if args.frames < 3:
        parser.error("--frames must be >= 3 (the figure needs two frames after frame 0)")
    if args.repeats < 1:
        parser.error("--repeats must be >= 1")
    width, height = (int(v) for v in args.resolution.lower().split("x"))
    params = {"scene": args.scene, "crowd": args.crowd, "width": width, "height": height,
              "samples": args.samples, "quality": args.quality, "frames": args.frames, "seed": args.seed,
              "hour": args.hour}
    head = subprocess.run(["git", "-C", str(REPO), "rev-parse", "--short", "HEAD"], capture_output=True,
                          text=True).stdout.strip()
    dirty = bool(subprocess.run(["git", "-C", str(REPO), "status", "--porcelain", "--untracked-files=no"],
                                capture_output=True, text=True).stdout.strip())
    base = args.baseline_tree or args.baseline_rev
    here = args.current_tree or f"working tree at {head}{' + uncommitted changes' if dirty else ''}"
    print(f"{args.scene}, {args.crowd} people, {width}x{height}, {args.samples} spp (--quality {args.quality}), "
          f"{args.frames} frames, seed {args.seed}, {args.hour:g} h; Cycles on the CPU, {os.cpu_count()} CPUs; "
          f"baseline {base}, current = {here}; "
          f"load average {os.getloadavg()[0]:.1f}")
    runs: list[dict] = []
    with tempfile.TemporaryDirectory(prefix="world_cost-") as tmp_name:
        tmp = Path(tmp_name)
        trees = {"baseline": Path(args.baseline_tree).resolve() if args.baseline_tree
                 else extract(args.baseline_rev, tmp / "baseline"),
                 "current": Path(args.current_tree).resolve() if args.current_tree
                 else REPO}   # the editable install maps the working tree's presets
        for r in range(args.repeats):
            for label in ("baseline", "current"):
                res = run_once(trees[label], params, tmp, label, args.timeout)
                res.update(label=label, repeat=r + 1)
                runs.append(res)
                print(f"run {r + 1} {label:8s}: {res['wall_s_per_frame']:.3f} s/frame wall, "
                      f"{res['cpu_s_per_frame']:.3f} s/frame CPU after the build "
                      f"(build + first render {res['build_and_first_render_s']:.2f} s, load {res['load_average']:.1f})",
                      flush=True)
    med = {label: {k: statistics.median(r[k] for r in runs if r["label"] == label)
                   for k in ("wall_s_per_frame", "cpu_s_per_frame")} for label in ("baseline", "current")}
    pairs = [(a, b) for a, b in zip(runs[0::2], runs[1::2])]
    pair_ratio = {k: statistics.median(b[k] / a[k] for a, b in pairs) for k in ("wall_s_per_frame", "cpu_s_per_frame")}
    ratio = {k: med["current"][k] / med["baseline"][k] for k in ("wall_s_per_frame", "cpu_s_per_frame")}
    print(f"median of {args.repeats}:")
    for label in ("baseline", "current"):
        print(f"  {label:8s}: {med[label]['wall_s_per_frame']:.3f} s/frame wall, "
              f"{med[label]['cpu_s_per_frame']:.3f} s/frame CPU")
    print(f"current/baseline: {ratio['wall_s_per_frame']:.3f}x wall, {ratio['cpu_s_per_frame']:.3f}x CPU "
          f"(median of pair ratios: {pair_ratio['wall_s_per_frame']:.3f}x wall, "
          f"{pair_ratio['cpu_s_per_frame']:.3f}x CPU)" + ("" if args.baseline_tree or args.current_tree
                                                         else "; issue #13's limit: 1.5x"))
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps({"params": params, "baseline": base, "current": here, "head": head,
                                               "dirty": dirty, "runs": runs, "median": med, "ratio": ratio,
                                               "pair_ratio": pair_ratio}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
