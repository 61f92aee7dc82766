"""The ``synthgen`` command line: thin argument parsing over library functions.

Training commands are handed to ``training/`` through :data:`TRAINING_COMMANDS` (imported
only when one runs), so that ``synthgen render`` never imports torch.
"""

from __future__ import annotations

import argparse
import sys
from typing import Callable, Sequence

from synthgen.errors import DataError, Interrupted, SynthgenError, UsageError
from synthgen.dataset.paths import check_output_path
from synthgen.render.cameras import camera_names
from synthgen.render.config import RenderConfig, check_number, parse_resolution
from synthgen.render.passes import parse_passes
from synthgen.core.timeofday import Site


class _Parser(argparse.ArgumentParser):
    """argparse with exit code 2 and a one-line error (its default too, but explicit)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message}\n")


def _add_render(sub) -> None:
    p = sub.add_parser("render", help="render a dataset (Cycles, or the rasterizer)",
                       description="Render procedural crowd scenes into a synthgen dataset folder.")
    d = RenderConfig()
    p.add_argument("--crowd", type=int, default=None, help="people per sequence (default: the preset's, 200)")
    p.add_argument("--hours", default=d.hours,
                   help="day, dawn, dusk, night, an hour (20.5, 20:30) or a range (6-9); sampled per sequence")
    p.add_argument("--scene", default=d.scene,
                   help="preset name in scenes/ or a .toml path; or a mix drawn per sequence: 'mix' (every "
                        "shipped preset) or NAME:W,NAME:W (relative weights)")
    p.add_argument("--weather", default=d.weather,
                   help="clear (default), overcast, fog, rain, or mix (drawn per sequence); changes only the image")
    p.add_argument("--sequences", type=int, default=d.sequences, help="number of sequences")
    p.add_argument("--views", type=int, default=d.views,
                   help="cameras per scene build, each stored as its own sequence (1-256; default 1): the "
                        "scene and crowd are built once per --sequences and seen by --views cameras")
    p.add_argument("--frames", type=int, default=d.frames, help="frames per sequence")
    p.add_argument("--fps", type=float, default=d.fps, help="frame rate of sequences")
    p.add_argument("--resolution", default=f"{d.resolution[0]}x{d.resolution[1]}", help="WIDTHxHEIGHT")
    p.add_argument("--samples", type=int, default=None,
                   help="Cycles samples per pixel for RGB (default: the --quality's)")
    p.add_argument("--quality", default=d.quality,
                   help="Cycles RGB settings: draft, standard (default) or final (samples, denoising, bounces)")
    p.add_argument("--device", default=d.device,
                   help="Cycles compute device: auto (OptiX > CUDA > HIP > oneAPI > CPU), cpu, optix, cuda, "
                        "hip, oneapi")
    p.add_argument("--seed", type=int, default=d.seed, help="dataset seed")
    p.add_argument("--out", default=d.out, help="output folder")
    p.add_argument("--roi-max-depth", type=float, default=d.roi_max_depth, help="ROI threshold in metres")
    p.add_argument("--backend", default=d.backend,
                   help="renderer: cycles (path traced), raster (fast labels, preview RGB)")
    p.add_argument("--ground-truth", choices=("cycles", "raster"), default="cycles",
                   help="with --backend cycles: render the labels with Cycles or with the rasterizer")
    p.add_argument("--latitude", type=float, default=Site.latitude)
    p.add_argument("--longitude", type=float, default=Site.longitude)
    p.add_argument("--date", default=Site.date, help="ISO date for the sun position")
    p.add_argument("--timezone", default=Site.timezone, help="IANA timezone of --hours")
    p.add_argument("--overwrite", action="store_true", help="replace a different dataset in --out")
    p.add_argument("--resume", action="store_true", help="finish an interrupted dataset in --out")
    p.add_argument("--workers", type=int, default=1,
                   help="worker processes, each with its own Blender (output does not depend on it)")
    p.add_argument("--ray", default=None, metavar="ADDRESS",
                   help="render on a Ray cluster: its address, 'auto' or 'local' (pip install -e .[ray])")
    p.add_argument("--camera", default=d.camera,
                   help=f"camera model: {', '.join(camera_names())} (clean: a pinhole; cctv: lens distortion, "
                        "sensor noise, exposure, white balance, compression, drawn per sequence from the "
                        "preset's [camera_effects])")
    p.add_argument("--people", default=d.people,
                   help=f"body model: anny (skinned MakeHuman bodies) or primitive (rigid lofted parts); "
                        f"default: {d.people}")
    p.add_argument("--passes", default="",
                   help="extra passes, comma separated: normal (surface normals), flow (forward/backward optical "
                        "flow with validity masks; sequences of 2+ frames); default none")
    p.add_argument("--quiet", action="store_true", help="no progress bar and no device line")
    p.set_defaults(func=_run_render)


def render_config(args: argparse.Namespace) -> RenderConfig:
    """The :class:`RenderConfig` of parsed ``synthgen render`` arguments (not yet validated)."""
    return RenderConfig(
        crowd=args.crowd, hours=args.hours, scene=args.scene, sequences=args.sequences, views=args.views,
        frames=args.frames,
        fps=args.fps, resolution=parse_resolution(args.resolution), samples=args.samples, seed=args.seed,
        out=args.out, roi_max_depth=args.roi_max_depth,
        backend="cycles+raster" if args.backend == "cycles" and args.ground_truth == "raster" else args.backend,
        site=Site(args.latitude, args.longitude, args.date, args.timezone),
        overwrite=args.overwrite, resume=args.resume, workers=args.workers, ray=args.ray,
        camera=args.camera, people=args.people, quality=args.quality, device=args.device, weather=args.weather,
        passes=parse_passes(args.passes))


def _run_render(args: argparse.Namespace) -> int:
    from synthgen.core import interrupts

    config = render_config(args)
    # from the start: a Ctrl-C during the imports below (some libraries swallow KeyboardInterrupt
    # while they import) stops the render before anything is written
    with interrupts.stopping_on_signals(lambda signum: f"synthgen render: {Interrupted(signum)} "
                                                        f"before anything was written"):
        from synthgen.render.pipeline import render_dataset

        summary = render_dataset(config, progress=not args.quiet)
    print(summary)
    return 0


def _add_verify(sub) -> None:
    p = sub.add_parser("verify", help="check a dataset against the format contract",
                       description="Check every frame of a dataset against docs/format.md; exit 1 on any problem.")
    p.add_argument("dir", metavar="DIR", help="dataset folder")
    p.add_argument("--repair", action="store_true",
                   help="rewrite the manifest without the bad frames (then: synthgen render ... --resume)")
    p.add_argument("--workers", type=int, default=None, help="processes (default: all CPUs)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_run_verify)


def _run_verify(args: argparse.Namespace) -> int:
    from synthgen.dataset.verify import repair, verify_dataset

    if args.workers is not None:
        check_number("--workers", args.workers, 1, 1024, integer=True)
    report = verify_dataset(args.dir, workers=args.workers, progress=not args.quiet)
    print(report.format())
    if args.repair:
        dropped = repair(report)
        if dropped or report.manifest_needs_rewrite or report.relisted:
            listed = f" and with {len(report.relisted)} complete frames it had lost" if report.relisted else ""
            print(f"repaired: rewrote {args.dir}/manifest.jsonl without {len(dropped)} bad frames"
                  + (f" ({', '.join(dropped[:10])}{', ...' if len(dropped) > 10 else ''})" if dropped else "")
                  + listed + "; re-render what is missing with: synthgen render ... --resume")
        else:
            print("repair: nothing to do")
    return 0 if report.ok else 1


def _add_inspect(sub) -> None:
    p = sub.add_parser("inspect", help="pictures and statistics of a dataset",
                       description="Write a contact sheet, a depth histogram, people statistics and the world "
                                   "statistics (sky, ROI and beyond-ROI fractions, depth percentiles, preset and "
                                   "weather mix: world.png, world.json) of a dataset, and print a summary table.")
    p.add_argument("dir", metavar="DIR", help="dataset folder")
    p.add_argument("--out", default=None, help="folder for the pictures (default: DIR/inspect)")
    p.add_argument("--samples", type=int, default=8, help="frames on the contact sheet")
    p.add_argument("--max-frames", type=int, default=None,
                   help="compute the statistics on at most this many frames, evenly spread (default: all)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_run_inspect)


def _run_inspect(args: argparse.Namespace) -> int:
    from synthgen.tools.inspect import inspect_dataset

    check_number("--samples", args.samples, 1, 1000, integer=True)
    if args.max_frames is not None:
        check_number("--max-frames", args.max_frames, 1, 10**9, integer=True)
    check_output_path(args.out if args.out is not None else f"{args.dir}/inspect")
    try:
        result = inspect_dataset(args.dir, out=args.out, samples=args.samples, max_frames=args.max_frames,
                                 progress=not args.quiet)
    except DataError as exc:
        raise DataError(f"{exc} (run: synthgen verify {args.dir})") from None
    print(result.table())
    for path in result.files:
        print(f"wrote {path}")
    return 0


def _add_export(sub) -> None:
    from synthgen.tools.exports import EXPORTERS

    p = sub.add_parser("export", help="convert a dataset to COCO, KITTI depth, WebDataset or MOTChallenge",
                       description="Convert a synthgen dataset to another layout: "
                                   + "; ".join(f"{n}: {e.help}" for n, e in EXPORTERS.items()) + ".")
    p.add_argument("format", metavar="FORMAT", choices=sorted(EXPORTERS), help=", ".join(sorted(EXPORTERS)))
    p.add_argument("dir", metavar="DIR", help="dataset folder")
    p.add_argument("--out", required=True, help="output folder (must be new or empty unless --overwrite)")
    p.add_argument("--images", choices=("copy", "symlink", "hardlink"), default="copy",
                   help="how coco, kitti-depth and mot place the RGB images (default: copy)")
    p.add_argument("--shard-size", type=int, default=1000, help="webdataset: samples per tar shard")
    p.add_argument("--overwrite", action="store_true", help="write into a non-empty --out")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_run_export)


def _run_export(args: argparse.Namespace) -> int:
    from synthgen.tools.exports import export

    check_number("--shard-size", args.shard_size, 1, 10**7, integer=True)
    check_output_path(args.out)
    try:
        result = export(args.format, args.dir, args.out, images=args.images, shard_size=args.shard_size,
                        overwrite=args.overwrite, progress=not args.quiet)
    except DataError as exc:
        raise DataError(f"{exc} (run: synthgen verify {args.dir})") from None
    print(result)
    return 0


def _add_training(sub, name: str, help_text: str) -> None:
    """A subcommand of :data:`TRAINING_COMMANDS`: its arguments are added when it runs."""
    p = sub.add_parser(name, help=help_text, add_help=False)
    p.set_defaults(func=None, training_command=name)


def _add_preview(sub) -> None:
    p = sub.add_parser("preview", help="animated preview of a sequence (RGB beside depth)",
                       description="Write a GIF or MP4 of one sequence: RGB beside colourized depth.")
    p.add_argument("dir", help="dataset folder")
    p.add_argument("--sequence", type=int, default=0)
    p.add_argument("--out", default=None, help="a .gif or .mp4 (default: DIR/preview_SSSS.gif)")
    p.add_argument("--fps", type=float, default=None, help="default: the dataset's frame rate")
    p.add_argument("--max-frames", type=int, default=None)
    p.set_defaults(func=_run_preview)


def _run_preview(args: argparse.Namespace) -> int:
    from synthgen.tools.preview import PREVIEW_FPS, write_preview

    check_number("--sequence", args.sequence, 0, 9999, integer=True)
    if args.fps is not None:
        check_number("--fps", args.fps, *PREVIEW_FPS)
    if args.max_frames is not None:
        check_number("--max-frames", args.max_frames, 1, 10**9, integer=True)
    out = args.out or f"{args.dir}/preview_{args.sequence:04d}.gif"
    check_output_path(out, kind="file")
    try:
        path = write_preview(args.dir, out, args.sequence, args.fps, args.max_frames)
    except DataError as exc:
        raise DataError(f"{exc} (run: synthgen verify {args.dir})") from None
    print(f"wrote {path}")
    return 0


def _add_flow(sub) -> None:
    p = sub.add_parser("flow", help="optical flow between any two frames of a sequence",
                       description="Compute the flow from frame --from to frame --to of a sequence from the stored "
                                   "truth (scene.json, depth, instance) and write it as an EXR with channels u, v "
                                   "(pixels) and valid (1 = seen in the other frame); docs/format.md.")
    p.add_argument("dir", metavar="DIR", help="dataset folder")
    p.add_argument("--sequence", type=int, default=0)
    p.add_argument("--from", dest="start", type=int, required=True, help="frame the flow starts at")
    p.add_argument("--to", dest="end", type=int, required=True, help="frame it goes to")
    p.add_argument("--out", required=True, help="the .exr to write")
    p.set_defaults(func=_run_flow)


def _run_flow(args: argparse.Namespace) -> int:
    import numpy as np

    from synthgen.dataset.format import write_exr
    from synthgen.tools.flow import flow_between

    if not str(args.out).endswith(".exr"):
        raise UsageError(f"--out {args.out}: must end in .exr")
    flow, valid = flow_between(args.dir, args.sequence, args.start, args.end)
    write_exr(args.out, np.dstack([flow, valid.astype(np.float32)]), ("u", "v", "valid"))
    print(f"wrote {args.out} ({int(valid.sum())} valid pixels of {valid.size})")
    return 0


COMMANDS: list[Callable] = [_add_render, _add_verify, _add_inspect, _add_export, _add_preview, _add_flow]
#: The hand-off to ``training/`` (the [train] extra), imported only when one of these runs:
#: command -> (help, ``"module:function"`` that adds its arguments to a parser, ``"module:function"``
#: that runs the parsed arguments and returns the exit status).  tests/unit/test_cli.py checks that
#: every target resolves to that command's functions in ``training.cli.COMMANDS``.
TRAINING_COMMANDS: dict[str, tuple[str, str, str]] = {
    "train": ("train the depth cGAN", "training.cli:add_train_args", "training.cli:run_train"),
    "evaluate": ("evaluate a depth checkpoint", "training.cli:add_evaluate_args", "training.cli:run_evaluate"),
    "predict": ("predict depth for images", "training.cli:add_predict_args", "training.cli:run_predict"),
    "experiment": ("run a reproducible training experiment (transfer)", "training.cli:add_experiment_args",
                   "training.cli:run_experiment"),
}


def entry_point(target: str) -> Callable:
    """The function a ``"module:function"`` target of :data:`TRAINING_COMMANDS` names (imports its module)."""
    import importlib

    module, _, name = target.partition(":")
    return getattr(importlib.import_module(module), name)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="synthgen", description="Synthetic crowd-scene datasets and depth models.")
    from synthgen._version import __version__

    parser.add_argument("--version", action="version", version=f"synthgen {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for add in COMMANDS:
        add(sub)
    for name, (help_text, _, _) in TRAINING_COMMANDS.items():
        _add_training(sub, name, help_text)
    return parser


def _dispatch_training(args: argparse.Namespace, argv: Sequence[str]) -> int:
    name = args.training_command
    help_text, add, run = TRAINING_COMMANDS[name]
    try:
        add_args, runner = entry_point(add), entry_point(run)
    except ImportError as exc:
        raise UsageError(f"'synthgen {name}' needs the training extras ({exc}); "
                         f"install them with: pip install -e .[train]") from None
    parser = _Parser(prog=f"synthgen {name}", description=help_text)
    add_args(parser)
    sub_args = parser.parse_args(list(argv)[list(argv).index(name) + 1:])
    return int(runner(sub_args) or 0)


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    args, unknown = parser.parse_known_args(argv)
    try:
        if getattr(args, "training_command", None):
            return _dispatch_training(args, argv)
        if unknown:
            parser.error(f"unrecognized arguments: {' '.join(unknown)}")
        return int(args.func(args) or 0)
    except Interrupted as exc:   # Ctrl-C or SIGTERM during a render: frames complete, and --resume
        print(f"synthgen {args.command}: {exc}", file=sys.stderr)
        return exc.exit_code
    except SynthgenError as exc:
        print(f"synthgen {args.command}: error: {exc}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:   # Ctrl-C outside a render's own handling: nothing half-written stays
        hint = "; completed frames are in the manifest (use --resume)" if args.command == "render" else ""
        print(f"synthgen {args.command}: interrupted{hint}", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
