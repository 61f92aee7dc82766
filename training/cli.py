"""Command-line functions: ``add_*_args(parser)`` fill a given argparse parser, ``run_*(args)`` run it.

The ``synthgen`` CLI dispatches to these lazily; ``python -m training
train|evaluate|predict ...`` uses :func:`main`.  Building the parsers needs no
torch; the ``run_*`` functions import it.  Bad input raises
:class:`training.errors.UsageError` (exit status 2) before anything is written;
:func:`main` prints it as ``error: <message>``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any, Callable, Sequence

from .errors import UsageError


# ----------------------------------------------------------------------------- train

def add_train_args(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Arguments of ``train``."""
    parser.add_argument("--data", required=True, help="synthgen dataset folder")
    parser.add_argument("--out", required=True, help="run folder (checkpoints, losses.csv/png, samples)")
    parser.add_argument("--config", default=None,
                        help="TOML config file or bundled name (default, tiny); default: training/configs/default.toml")
    parser.add_argument("--resume", action="store_true",
                        help="continue RUN/checkpoints/latest.pt exactly (same step, optimizer and RNG states)")
    parser.add_argument("--epochs", type=int, default=None, help="override n_epochs (epochs at the initial LR)")
    parser.add_argument("--epochs-decay", type=int, default=None,
                        help="override n_epochs_decay (epochs of linear LR decay to 0)")
    parser.add_argument("--size", type=int, default=None, help="override size (training resolution, power of 2)")
    parser.add_argument("--seed", type=int, default=None, help="override seed")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="override any config field (repeatable), e.g. --set use_roi_mask=false")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    return parser


def _train_config(args: argparse.Namespace) -> Any:
    from .config import load_config, parse_override

    overrides: dict[str, Any] = dict(parse_override(s) for s in args.set)
    for arg, key in (("epochs", "n_epochs"), ("epochs_decay", "n_epochs_decay"), ("size", "size"), ("seed", "seed")):
        if getattr(args, arg) is not None:
            overrides[key] = getattr(args, arg)
    if args.resume and args.config is None:
        from .train import latest_checkpoint, peek_config

        ckpt = latest_checkpoint(args.out)
        if not ckpt.is_file():
            raise UsageError(f"--resume: {ckpt} does not exist (nothing to resume)")
        return peek_config(ckpt).replace(**overrides)
    return load_config(args.config, **overrides)


def run_train(args: argparse.Namespace) -> int:
    """Run ``train``; returns the exit status (0)."""
    if not Path(args.data).is_dir():  # fail fast, before the config or torch are even loaded
        raise UsageError(f"data {args.data}: no such directory")
    cfg = _train_config(args)
    from .train import train

    result = train(cfg, args.data, args.out, resume=args.resume, progress=not args.no_progress)
    print(f"trained {result.epochs} epochs ({result.steps} steps); checkpoint: {result.checkpoint}")
    return 0


# ----------------------------------------------------------------------------- evaluate

def add_evaluate_args(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Arguments of ``evaluate``."""
    parser.add_argument("--checkpoint", required=True, help="checkpoint .pt (e.g. RUN/checkpoints/latest.pt)")
    parser.add_argument("--data", required=True, help="synthgen dataset folder")
    parser.add_argument("--out", default=None, help="write the metrics as JSON to this file")
    parser.add_argument("--mask", choices=("roi", "ones"), default="roi",
                        help="gate input: the ROI mask (default) or all ones (as for real photos)")
    parser.add_argument("--eigen-crop", action="store_true", help="evaluate inside the (scaled) NYU Eigen crop")
    parser.add_argument("--median-scaling", action="store_true", help="scale predictions by median(gt)/median(pred)")
    parser.add_argument("--min-depth", type=float, default=1e-3, help="metres (default 1e-3)")
    parser.add_argument("--max-depth", type=float, default=None, help="metres (default: the model's max_depth)")
    parser.add_argument("--limit", type=int, default=None, help="evaluate only the first N frames")
    parser.add_argument("--device", default=None, choices=("cpu", "cuda", "auto"), help="override the device")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    return parser


def run_evaluate(args: argparse.Namespace) -> int:
    """Run ``evaluate``: print a metrics table, optionally save JSON; returns 0."""
    if not Path(args.checkpoint).is_file():
        raise UsageError(f"checkpoint {args.checkpoint}: no such file")
    if not Path(args.data).is_dir():
        raise UsageError(f"data {args.data}: no such directory")
    if args.out is not None and Path(args.out).is_dir():
        raise UsageError(f"--out {args.out}: is a directory (expected a .json file name)")
    from .data import SynthgenSource
    from .inference import Predictor, evaluate, save_json_atomic
    from .metrics import format_table

    source = SynthgenSource(args.data)
    predictor = Predictor(args.checkpoint, device=args.device)
    result = evaluate(predictor, source, args.mask, eigen_crop=args.eigen_crop, median_scaling=args.median_scaling,
                      min_depth=args.min_depth, max_depth=args.max_depth, limit=args.limit,
                      progress=not args.no_progress)
    result["checkpoint"], result["data"] = str(args.checkpoint), str(args.data)
    m = result["metrics"]
    print(f"{m['n_images']} images ({m['n_skipped']} without valid pixels), mask={args.mask}, "
          f"depth cap {result['settings']['max_depth']:g} m")
    print(format_table(m))
    if args.out is not None:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        save_json_atomic(args.out, result)
        print(f"saved {args.out}")
    return 0


# ----------------------------------------------------------------------------- predict

def add_predict_args(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Arguments of ``predict``."""
    parser.add_argument("--checkpoint", required=True, help="checkpoint .pt")
    parser.add_argument("images", nargs="+", help="input images (any size; any format OpenCV reads)")
    parser.add_argument("--out", required=True, help="output folder: NAME.exr (metres, channel Z) + NAME.png")
    parser.add_argument("--device", default=None, choices=("cpu", "cuda", "auto"), help="override the device")
    return parser


def run_predict(args: argparse.Namespace) -> int:
    """Run ``predict``: one EXR (metres) and one colourized PNG per image; returns 0."""
    if not Path(args.checkpoint).is_file():
        raise UsageError(f"checkpoint {args.checkpoint}: no such file")
    from .inference import output_stems, read_image

    images = []
    for p in args.images:  # read everything first: nothing is written if one input is bad
        if not Path(p).is_file():
            raise UsageError(f"image {p}: no such file")
        img = read_image(p)
        if img is None:
            raise UsageError(f"image {p}: not a readable image")
        images.append(img)
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {out}: exists and is not a directory")
    from synthgen.format import write_depth_exr, write_png

    from .inference import Predictor
    from .viz import colourize_depth

    predictor = Predictor(args.checkpoint, device=args.device)
    out.mkdir(parents=True, exist_ok=True)
    for path, stem, img in zip(args.images, output_stems(args.images), images):
        depth = predictor.predict(img)  # no mask for photos: the gate gets all ones
        write_depth_exr(out / f"{stem}.exr", depth)
        write_png(out / f"{stem}.png", colourize_depth(depth, predictor.encoding.max_depth))
        print(f"{path} -> {out / stem}.exr, .png  (depth {depth.min():.2f}..{depth.max():.2f} m)")
    return 0


# ----------------------------------------------------------------------------- main

COMMANDS = {
    "train": (add_train_args, run_train, "train the depth pix2pix model on a synthgen dataset"),
    "evaluate": (add_evaluate_args, run_evaluate, "depth metrics of a checkpoint on a synthgen dataset"),
    "predict": (add_predict_args, run_predict, "predict metric depth (EXR + PNG) for images"),
}


def build_parser(prog: str = "python -m training") -> argparse.ArgumentParser:
    """The ``train | evaluate | predict`` parser."""
    parser = argparse.ArgumentParser(prog=prog, description="Depth cGAN (pix2pix with ROI attention masks).")
    sub = parser.add_subparsers(dest="command", required=True)
    for name, (add, run, help_) in COMMANDS.items():
        p = add(sub.add_parser(name, help=help_, description=help_))
        p.set_defaults(func=run)
    return parser


def run_command(run: Callable[[argparse.Namespace], int], args: argparse.Namespace) -> int:
    """Call ``run(args)``; a :class:`UsageError` is printed as ``error: <message>`` and gives 2.

    For dispatchers such as the ``synthgen`` CLI: ``sys.exit(run_command(run_train, args))``.
    """
    try:
        return int(run(args))
    except UsageError as exc:
        print(f"error: {exc.message}", file=sys.stderr)
        return 2


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit status (2 and ``error: ...`` on stderr for bad input)."""
    args = build_parser().parse_args(argv)
    return run_command(args.func, args)
