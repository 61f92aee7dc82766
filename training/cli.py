"""Command-line functions: ``add_*_args(parser)`` fill a given argparse parser, ``run_*(args)`` run it.

The ``synthgen`` CLI dispatches to these lazily; ``python -m training
train|evaluate|predict|experiment ...`` uses :func:`main`.  Building the parsers needs no
torch; the ``run_*`` functions import it.  Bad input raises
:class:`synthgen.errors.UsageError` (a corrupt or foreign file
:class:`synthgen.errors.DataError`) before anything is written; the ``run_*``
functions never catch it or exit themselves: the dispatcher (``synthgen.cli.main``,
or :func:`main` here) prints ``<prog> <command>: error: <message>`` on one line and
returns :attr:`~synthgen.errors.SynthgenError.exit_code` (2).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any, Sequence

from synthgen.errors import DataError, SynthgenError, UsageError

from .camera import DEFAULT_HFOV_DEG
from .data.checks import DEPTH_FORMATS, SPLITS
from .data.registry import DATA_KINDS, default_split, detect_kind, open_source

# ----------------------------------------------------------------------------- train


def _add_data_args(parser: argparse.ArgumentParser, purpose: str) -> None:
    parser.add_argument("--data-kind", choices=DATA_KINDS, default="auto",
                        help="synthgen folder, NYU labeled .mat, nyu_v2_labeled folder (nyu-labeled), "
                             "outdoor_lidar folder (lidar), folder of RGB/depth pairs, or nyu2_mini "
                             "(default: auto-detect by path)")
    parser.add_argument("--split", choices=SPLITS, default=None,
                        help=f"nyu-mat / nyu-labeled: official 795/654 split; nyu-mini: ids 0-5 train / 6-9 test; "
                             f"lidar: DDAD scene 01 train / scene 02 + KITTI test "
                             f"(default: {purpose} for nyu-mat, nyu-labeled, nyu-mini; all otherwise)")
    parser.add_argument("--splits", default=None, metavar="SPLITS_MAT",
                        help="nyu-mat: splits.mat (default: next to the .mat)")
    parser.add_argument("--rgb-pattern", default=None,
                        help="pairs: RGB path pattern with {id}, e.g. 'image_{id}.png' or 'rgb/{id}.png' "
                             "(default: auto-detect)")
    parser.add_argument("--depth-pattern", default=None, help="pairs: depth path pattern, e.g. 'depth_{id}.png'")
    parser.add_argument("--depth-format", choices=DEPTH_FORMATS, default="mm",
                        help="pairs: uint16 millimetres (mm), /5000 (tum), /256 (kitti), or float EXR/NPY metres; "
                             "0 = invalid (default mm)")


def _data_kwargs(args: argparse.Namespace, purpose: str) -> dict[str, Any]:
    """``data_kind``, ``split`` and ``data_options`` for :func:`training.data.registry.open_source`."""
    kind = args.data_kind if args.data_kind != "auto" else detect_kind(args.data)
    split = args.split if args.split is not None else default_split(kind, purpose)
    options = {"rgb_pattern": args.rgb_pattern, "depth_pattern": args.depth_pattern,
               "depth_format": args.depth_format, "splits_path": args.splits}
    return {"data_kind": kind, "split": split, "data_options": options}


def _check_data_path(data: str) -> None:
    if not Path(data).exists():  # fail fast, before the config or torch are even loaded
        raise UsageError(f"data {data}: no such directory")


def add_train_args(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Arguments of ``train``."""
    parser.add_argument("--data", required=True,
                        help="dataset: synthgen folder, NYU labeled .mat, RGB/depth pair folder, nyu2_mini")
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
    _add_data_args(parser, "train")
    ft = parser.add_argument_group("fine-tuning")
    ft.add_argument("--init-from", default=None, metavar="CKPT",
                    help="start G from this pre-trained checkpoint (new optimizers, step 0); without --config "
                         "its config is the base, with max_depth reset to the new data's default")
    ft.add_argument("--init-discriminator", action="store_true",
                    help="also load D from --init-from (default: D is re-initialised)")
    ft.add_argument("--freeze-encoder-epochs", type=int, default=None, metavar="K",
                    help="keep the generator encoder fixed for the first K epochs")
    ft.add_argument("--remap-output", choices=("auto", "affine", "map", "keep"), default="auto",
                    help="depth encoding change: an exact affine map after tanh (affine: same kind, e.g. linear "
                         "20 m -> 10 m), an exact non-linear map (map: any -> any, e.g. log 250 m -> linear "
                         "10 m), auto (affine where it exists, else map; default), or keep the weights as they "
                         "are and let fine-tuning adapt (see docs/training.md)")
    return parser


def _train_config(args: argparse.Namespace) -> Any:
    from .config import load_config, parse_override

    overrides: dict[str, Any] = dict(parse_override(s) for s in args.set)
    for arg, key in (("epochs", "n_epochs"), ("epochs_decay", "n_epochs_decay"), ("size", "size"), ("seed", "seed"),
                     ("freeze_encoder_epochs", "freeze_encoder_epochs")):
        if getattr(args, arg, None) is not None:
            overrides[key] = getattr(args, arg)
    if args.resume and args.config is None:
        from .model.checkpoints import latest_checkpoint, peek_config

        ckpt = latest_checkpoint(args.out)
        if not ckpt.is_file():
            raise UsageError(f"--resume: {ckpt} does not exist (nothing to resume)")
        return peek_config(ckpt).replace(**overrides)
    if getattr(args, "init_from", None) is not None and args.config is None:
        from .model.finetune import base_config_from

        if not Path(args.init_from).is_file():
            raise UsageError(f"--init-from {args.init_from}: no such file")
        return base_config_from(args.init_from, **overrides)
    return load_config(args.config, **overrides)


def run_train(args: argparse.Namespace) -> int:
    """Run ``train``; returns the exit status (0)."""
    _check_data_path(args.data)
    if args.init_from is not None and args.resume:
        raise UsageError("--init-from with --resume: a resumed run continues from its own checkpoint")
    if args.init_from is not None and not Path(args.init_from).is_file():
        raise UsageError(f"--init-from {args.init_from}: no such file")
    data = _data_kwargs(args, "train")
    cfg = _train_config(args)
    source = open_source(args.data, data["data_kind"], data["split"], **data["data_options"])
    from .train import train

    result = train(cfg, source, args.out, resume=args.resume, progress=not args.no_progress,
                   init_from=args.init_from, init_discriminator=args.init_discriminator,
                   remap_output=args.remap_output)
    print(f"trained {result.epochs} epochs ({result.steps} steps); checkpoint: {result.checkpoint}")
    return 0


# ----------------------------------------------------------------------------- camera


def _add_camera_args(parser: argparse.ArgumentParser, data: str) -> None:
    g = parser.add_argument_group("camera (camera-aware models; see docs/training.md)")
    g.add_argument("--hfov", type=float, default=None, metavar="DEG",
                   help=f"horizontal field of view of the camera, degrees (centred, square pixels); default: "
                        f"{data}{', else ' if data else ''}{DEFAULT_HFOV_DEG:g} degrees (the default canonical camera)")
    g.add_argument("--K", default=None, metavar="FX,FY,CX,CY",
                   help="intrinsics in the images' pixels: fx,fy,cx,cy, 9 numbers, or a JSON file (3x3)")


def _camera_args(args: argparse.Namespace) -> tuple[Any, float | None]:
    """``(K or None, hfov or None)`` from ``--K`` / ``--hfov``, checked (:class:`UsageError`)."""
    from .camera import hfov_intrinsics, parse_intrinsics

    if args.hfov is not None and args.K is not None:
        raise UsageError("give at most one of --hfov DEG and --K fx,fy,cx,cy")
    if args.hfov is not None:
        hfov_intrinsics(64, 48, args.hfov)  # the range check
    return (parse_intrinsics(args.K) if args.K is not None else None), args.hfov


def _camera_note(predictor: Any, K: Any, hfov: float | None) -> None:
    if not predictor.camera_aware and (K is not None or hfov is not None):
        print("note: the model is not camera-aware; --hfov / --K do not change its prediction")


# ----------------------------------------------------------------------------- evaluate

def add_evaluate_args(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Arguments of ``evaluate``."""
    parser.add_argument("--checkpoint", default=None,
                        help="checkpoint .pt (e.g. RUN/checkpoints/latest.pt); required except for people-v1 "
                             "data with --prediction oracle|constant")
    parser.add_argument("--data", required=True,
                        help="dataset: synthgen folder, NYU labeled .mat, RGB/depth pair folder, nyu2_mini, or a "
                             "people-v1 file (person boxes with metric centres, e.g. street_people/people.json)")
    parser.add_argument("--out", default=None, help="write the metrics as JSON to this file")
    parser.add_argument("--mask", choices=("roi", "ones"), default="roi",
                        help="gate input: the ROI mask (default) or all ones (as for real photos)")
    parser.add_argument("--eigen-crop", action="store_true", help="evaluate inside the (scaled) NYU Eigen crop")
    parser.add_argument("--median-scaling", action="store_true",
                        help="scale predictions by median(gt)/median(pred) (= --align median)")
    parser.add_argument("--align", choices=("none", "median", "lsq", "all"), default=None,
                        help="per-image alignment before the metrics: none (metric), median scaling, lsq "
                             "(scale and shift in disparity, MiDaS protocol), or all three (default none)")
    parser.add_argument("--people", action="store_true",
                        help="synthgen data: also per-person depth and ground-plane position errors "
                             "(JSON 'people' section and a table)")
    parser.add_argument("--min-depth", type=float, default=1e-3, help="metres (default 1e-3)")
    parser.add_argument("--max-depth", type=float, default=None,
                        help="metres (default: the model's max_depth; 80 for outdoor_lidar)")
    parser.add_argument("--limit", type=int, default=None, help="evaluate only the first N frames")
    parser.add_argument("--device", default=None, choices=("cpu", "cuda", "auto"), help="override the device")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    _add_data_args(parser, "test")
    _add_camera_args(parser, "the dataset's own intrinsics (synthgen meta K, outdoor_lidar intrinsics.json, "
                             "NYU's camera)")
    _add_people_eval_args(parser)
    return parser


def _add_people_eval_args(parser: argparse.ArgumentParser) -> None:
    from .eval.people_cli import add_people_args

    add_people_args(parser)


def _run_people_evaluate(args: argparse.Namespace) -> int | None:
    """The people-v1 evaluation when ``--data`` is people-v1 data, else None."""
    from .eval.people_cli import run_people_evaluation, wants_people

    return run_people_evaluation(args) if wants_people(args) else None


def run_evaluate(args: argparse.Namespace) -> int:
    """Run ``evaluate``: print a metrics table, optionally save JSON; returns 0."""
    K, hfov = _camera_args(args)
    from .eval.people_cli import wants_people

    if (K is not None or hfov is not None) and wants_people(args):
        raise UsageError(f"--hfov / --K: {args.data} is people-v1 data, whose frames carry their own K")
    people = _run_people_evaluate(args)
    if people is not None:
        return people
    if args.checkpoint is None:
        raise UsageError("--checkpoint is required")
    if not Path(args.checkpoint).is_file():
        raise UsageError(f"checkpoint {args.checkpoint}: no such file")
    _check_data_path(args.data)
    if args.out is not None and Path(args.out).is_dir():
        raise UsageError(f"--out {args.out}: is a directory (expected a .json file name)")
    data = _data_kwargs(args, "test")
    from synthgen.dataset.format import write_json

    from .eval.inference import Predictor, evaluate
    from .eval.metrics import format_table, json_safe

    if args.median_scaling and args.align not in (None, "median"):
        raise UsageError(f"--median-scaling with --align {args.align}: give one of them")
    align = "median" if args.median_scaling else (args.align or "none")
    if args.people and data["data_kind"] != "synthgen":
        raise UsageError(f"--people: needs a synthgen dataset (instance pass and people metadata); "
                         f"{args.data} is {data['data_kind']}")
    for flag, v in (("--min-depth", args.min_depth), ("--max-depth", args.max_depth)):
        if v is not None and not v > 0:
            raise UsageError(f"{flag} {v}: must be a positive number of metres")
    if args.limit is not None and args.limit < 1:
        raise UsageError(f"--limit {args.limit}: must be >= 1")
    source = open_source(args.data, data["data_kind"], data["split"], **data["data_options"])
    max_depth = args.max_depth
    if max_depth is None and getattr(source, "evaluation_max_depth", None) is not None:
        max_depth = float(source.evaluation_max_depth)  # lidar: 80 m, the KITTI cap, not the model's range
    predictor = Predictor(args.checkpoint, device=args.device)
    _camera_note(predictor, K, hfov)
    result = evaluate(predictor, source, args.mask, eigen_crop=args.eigen_crop, min_depth=args.min_depth,
                      max_depth=max_depth, limit=args.limit, progress=not args.no_progress,
                      align="all" if align == "all" else align, people=args.people,
                      people_align=None, K=K, hfov=hfov)
    result["checkpoint"], result["data"] = str(args.checkpoint), str(args.data)
    result["data_kind"], result["split"] = data["data_kind"], data["split"]
    m = result["metrics"]
    print(f"{m['n_images']} images ({m['n_skipped']} without valid pixels), mask={args.mask}, "
          f"depth cap {result['settings']['max_depth']:g} m")
    for a, r in result["by_align"].items():
        if len(result["by_align"]) > 1 or a != "none":
            print(f"align {a}:")
        print(format_table(r["metrics"]))
    if args.people:
        from .eval.people import people_table

        p = result["people"]
        print(f"people ({p['count']} visible, align {p['align']}; errors in metres, depth rel unitless):")
        print(people_table(p))
    if args.out is not None:
        write_json(args.out, json_safe(result))
        print(f"saved {args.out}")
    return 0


# ----------------------------------------------------------------------------- predict

def add_predict_args(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Arguments of ``predict``."""
    parser.add_argument("--checkpoint", required=True, help="checkpoint .pt")
    parser.add_argument("images", nargs="+", help="input images (any size; any format OpenCV reads)")
    parser.add_argument("--out", required=True, help="output folder: NAME.exr (metres, channel Z) + NAME.png")
    parser.add_argument("--device", default=None, choices=("cpu", "cuda", "auto"), help="override the device")
    _add_camera_args(parser, "")
    return parser


def run_predict(args: argparse.Namespace) -> int:
    """Run ``predict``: one EXR (metres) and one colourized PNG per image; returns 0."""
    if not Path(args.checkpoint).is_file():
        raise UsageError(f"checkpoint {args.checkpoint}: no such file")
    K, hfov = _camera_args(args)
    from .eval.inference import output_stems, read_image

    images = []
    for p in args.images:  # read everything first: nothing is written if one input is bad
        if not Path(p).is_file():
            raise UsageError(f"image {p}: no such file")
        img = read_image(p)
        if img is None:
            raise DataError(f"image {p}: not a readable image")
        images.append(img)
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {out}: exists and is not a directory")
    from synthgen.dataset.format import write_depth_exr, write_png

    from .eval.inference import Predictor
    from .viz import colourize_depth

    from .camera import hfov_intrinsics

    predictor = Predictor(args.checkpoint, device=args.device)
    _camera_note(predictor, K, hfov)
    out.mkdir(parents=True, exist_ok=True)
    for path, stem, img in zip(args.images, output_stems(args.images), images):
        cam = K if hfov is None else hfov_intrinsics(img.shape[1], img.shape[0], hfov)
        depth = predictor.predict(img, K=cam)  # no mask for photos: the gate gets all ones
        write_depth_exr(out / f"{stem}.exr", depth)
        write_png(out / f"{stem}.png", colourize_depth(depth, predictor.encoding.max_depth))
        print(f"{path} -> {out / stem}.exr, .png  (depth {depth.min():.2f}..{depth.max():.2f} m)")
    return 0


# ----------------------------------------------------------------------------- experiment

def add_experiment_args(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Arguments of ``experiment`` (sub-commands: ``transfer``, ``scaling``)."""
    sub = parser.add_subparsers(dest="experiment", required=True)
    p = sub.add_parser("transfer", help="synthetic pre-training -> real fine-tuning, arms x seeds",
                       description="Train the transfer-learning arms with equal fine-tuning budgets and "
                                   "identical seeds, evaluate them on the same held-out real images (and zero-shot "
                                   "sets, and a held-out synthgen crowd set at the people level), write "
                                   "RUN/results.md, results.json, curves.png, samples.png. Resumable.")
    p.add_argument("--synthetic", action="append", default=[],
                   help="synthgen dataset for pre-training (arms b, c, d); repeat for a mix; without it those "
                        "arms are skipped with a note (arm a alone needs none)")
    p.add_argument("--synthetic-indoor", default=None, help="synthgen dataset of the indoor preset (arm e)")
    p.add_argument("--synthetic-ablation", action="append", default=[], metavar="NAME=PATH",
                   help="data-ablation dataset, NAME one of primitive (arm f), anny (g), clean (h), cctv (i); "
                        "repeatable; an arm without its dataset is skipped with a note")
    p.add_argument("--real", required=True,
                   help="real RGB-D training data: nyu_v2_labeled folder (official 795/654 split), NYU .mat, "
                        "outdoor_lidar, nyu2_mini (6 train / 4 test) or a pairs folder (--real-test needed)")
    p.add_argument("--real-kind", choices=DATA_KINDS, default="auto", help="kind of --real (default auto)")
    p.add_argument("--real-test", default=None,
                   help="held-out real data (default: the test split of --real; its 'test' split if it has one). "
                        "Frames shared with the training data (nyu2_mini vs NYU test) are refused")
    p.add_argument("--depth-format", choices=DEPTH_FORMATS, default="mm", help="pairs: depth encoding")
    p.add_argument("--zero-shot", action="append", default=[], metavar="PATH",
                   help="real data evaluated zero-shot by every model (all its frames), e.g. outdoor_lidar; "
                        "repeatable")
    p.add_argument("--people-test", default=None, metavar="SYNTH_TEST",
                   help="held-out synthgen crowd dataset (other seed, a preset not in pre-training): "
                        "people-level table; the --synthetic dataset itself splits by scene build (its test "
                        "builds here, its train builds for pre-training)")
    p.add_argument("--people-limit", type=int, default=None, metavar="N",
                   help="people test: only the first N frames (default: all)")
    p.add_argument("--people-v1", action="append", default=[], metavar="PATH",
                   help="people-v1 file or folder (e.g. ../shared/real-samples/street_people, or a 'synthgen "
                        "export people' of the held-out crowd): every model's people table beside the constant "
                        "and oracle baselines, three alignments; repeatable")
    p.add_argument("--out", required=True, help="experiment folder (must be new or empty, unless --resume)")
    p.add_argument("--resume", action="store_true",
                   help="reuse --out: skip finished arm/seed runs, redo interrupted ones, recompute missing or "
                        "outdated evaluations from the saved checkpoints, aggregate what is finished")
    p.add_argument("--no-train", action="store_true",
                   help="with --resume: train nothing; evaluate the runs trained earlier and aggregate them "
                        "(e.g. after copying in seeds trained apart with --first-seed)")
    p.add_argument("--reevaluate", action="store_true",
                   help="with --resume: recompute every evaluation from the saved checkpoints")
    p.add_argument("--budget", choices=("tiny", "small", "medium", "large", "full"), default="small",
                   help="tiny: seconds (tests); small: nyu2_mini-sized, < 90 min for 5 arms x 2 seeds on a 2-core "
                        "CPU; medium: <= 15 min per arm and seed at 128 px on the 2-core CPU (NYU 795/654); "
                        "large: <= 60 min of pre-training per arm and seed on the 2-core CPU, for a 10,000-view "
                        "set; full: GPU, 256 px")
    p.add_argument("--views", type=int, default=None, metavar="N",
                   help="pre-train on N views of each synthetic set, taken by whole builds (sequences for sets "
                        "without builds) in a seeded order: one point of the data-scaling curve (default: all)")
    p.add_argument("--hold-out-preset", default=None, metavar="NAME",
                   help="leave the builds of this scene preset out of pre-training (before --views), so a "
                        "--people-test crowd of it shows a site never seen")
    p.add_argument("--seeds", type=int, default=3, help="number of seeds (default 3)")
    p.add_argument("--first-seed", type=int, default=0,
                   help="the seeds are FIRST .. FIRST+N-1 (default 0). To train seeds in separate processes "
                        "or machines, give each its own --out and --first-seed, copy their arms/X/seedN "
                        "folders into one experiment and aggregate them there with --resume")
    p.add_argument("--arms", default="abcde",
                   help="subset of arms to run, e.g. 'ab' (default abcde; all: abcdefghijkl; the recipe arms: j old "
                        "recipe, k new recipe, l new recipe without the camera, with b: bjkl)")
    p.add_argument("--bootstrap", type=int, default=2000, help="bootstrap resamples for the 95%% CIs (default 2000)")
    p.add_argument("--eigen-crop", action="store_true", help="evaluate inside the scaled NYU Eigen crop")
    p.add_argument("--threads", type=int, default=None, help="torch threads (default: torch's choice)")
    p.add_argument("--device", choices=("cpu", "cuda", "auto"), default=None,
                   help="override the budget's device (tiny/small/medium: cpu, full: auto)")
    s = sub.add_parser("scaling", help="the data-scaling curve of several transfer runs (one per --views)",
                       description="Collect the results.json of several 'experiment transfer' runs, one per "
                                   "pre-training size (--views N), into OUT/scaling.md (arms by sizes, per "
                                   "evaluation, alignment and metric), scaling.json and scaling.png (each headline "
                                   "metric against the number of views). Nothing is retrained.")
    s.add_argument("runs", nargs="+", metavar="RUN", help="experiment transfer folders (or their results.json)")
    s.add_argument("--out", required=True, help="folder for scaling.md, scaling.json, scaling.png")
    return parser


def run_experiment(args: argparse.Namespace) -> int:
    """Run ``experiment transfer`` or ``experiment scaling``; returns 0."""
    if args.experiment == "scaling":
        from .experiment.scaling import run_scaling_cli

        return run_scaling_cli(args)
    if args.experiment != "transfer":
        raise UsageError(f"unknown experiment {args.experiment!r}")
    import os

    # OpenMP spin-waiting makes torch 5-10x slower on a CPU shared with other jobs (docs/training.md)
    os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
    from .experiment.run import run_transfer_cli

    return run_transfer_cli(args)


# ----------------------------------------------------------------------------- localize

def add_localize_args(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Arguments of ``localize`` (:mod:`training.localize.cli`)."""
    from .localize.cli import add_localize_args as add

    return add(parser)


def run_localize(args: argparse.Namespace) -> int:
    """Run ``localize``: tracks, scene record and top-down map; returns 0."""
    from .localize.cli import run_localize as run

    return run(args)


# ----------------------------------------------------------------------------- main

COMMANDS = {
    "train": (add_train_args, run_train, "train the depth pix2pix model on a synthgen dataset"),
    "evaluate": (add_evaluate_args, run_evaluate, "depth metrics of a checkpoint on a synthgen dataset"),
    "predict": (add_predict_args, run_predict, "predict metric depth (EXR + PNG) for images"),
    "experiment": (add_experiment_args, run_experiment, "run a training experiment (transfer; scaling collects transfer runs)"),
    "localize": (add_localize_args, run_localize,
                 "place people from boxes and depth on the ground plane: tracks, scene record, top-down map"),
}


def build_parser(prog: str = "python -m training") -> argparse.ArgumentParser:
    """The ``train | evaluate | predict | experiment`` parser."""
    parser = argparse.ArgumentParser(prog=prog, description="Depth cGAN (pix2pix with ROI attention masks).")
    sub = parser.add_subparsers(dest="command", required=True)
    for name, (add, run, help_) in COMMANDS.items():
        p = add(sub.add_parser(name, help=help_, description=help_))
        p.set_defaults(func=run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``python -m training``; returns the exit status.

    A :class:`synthgen.errors.SynthgenError` is printed as one line
    ``python -m training <command>: error: <message>`` on stderr (as ``synthgen
    <command>`` prints it) and gives its ``exit_code`` (2 for bad input).
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except SynthgenError as exc:
        print(f"{parser.prog} {args.command}: error: {exc}", file=sys.stderr)
        return exc.exit_code
