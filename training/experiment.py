"""``synthgen experiment transfer``: synthetic pre-training -> real fine-tuning, compared over seeds.

Arms (each run for every seed; the seed is the same for pre-training and
fine-tuning, and the same across arms; letters are stable):

a  real only: the generator trained from scratch on the real training images
b  synthgen pre-training (``--synthetic``, one dataset or a mix; no ROI gate), then real fine-tuning
c  as b with the ROI attention gate (``use_roi_mask``) in pre-training and fine-tuning
d  as b with the temporal generator (``temporal_frames`` = k previous frames) in
   pre-training; on real data (no sequences) the frames are repeated, so
   fine-tuning and evaluation are single-frame
e  indoor-preset synthgen pre-training (``--synthetic-indoor``), then real fine-tuning
f  data ablation: primitive (box) people (``--synthetic-ablation primitive=PATH``), as b
g  data ablation: anny people (``--synthetic-ablation anny=PATH``), as b
h  data ablation: clean pinhole camera (``--synthetic-ablation clean=PATH``), as b
i  data ablation: cctv camera effects (``--synthetic-ablation cctv=PATH``), as b

An arm whose data is not given is skipped with a note.  Every arm gets the same
fine-tuning budget (steps, batch, learning rate, schedule); the pre-trained arms
also share one pre-training budget.  All arms are evaluated on the same
held-out real images (NYU conventions: depth cap 10 m, min 1e-3 m, the gate fed
all ones as for a photo, optional Eigen crop, metrics per image at native
resolution), each in three alignments: ``none`` (metric), ``median`` (per-image
median scaling) and ``lsq`` (per-image least-squares scale and shift in
disparity, the MiDaS protocol; :func:`training.metrics.align_prediction`).  The
pre-trained generators are also evaluated zero-shot (before fine-tuning), every
model on each ``--zero-shot`` set (e.g. outdoor_lidar) and on the held-out
synthgen crowd set ``--people-test`` (people-level errors, :mod:`training.people`).

Statistics: per arm, mean ± sample s.d. over seeds (the seed spread) and a 95 %
percentile bootstrap interval over test images (per-image metrics averaged over
seeds, :data:`N_BOOTSTRAP` resamples, fixed rng); each arm against (a) on the same
images: the paired bootstrap of the per-image difference (averaged over the
seeds both have); a difference is *beyond the interval* when the paired 95 %
interval excludes 0.

Resume (``--resume``): the same ``--out`` is reused; a run (arm, seed) is
finished when ``finetune/done.json`` (written atomically after training), its
checkpoint and ``eval.json`` exist.  Finished runs are not retrained; a phase
without ``done.json`` (interrupted) is deleted and redone from scratch, never
half-used.  Evaluations are files of their own (``eval.json``,
``zeroshot.json``, ``evals/*.json``) stamped with what they evaluated; one that
is missing or was made with other settings (or ``--reevaluate``) is recomputed
from the saved checkpoints, so evaluation changes never need retraining.
``results.md`` / ``results.json`` aggregate whatever is finished, after every run.

Output (``--out RUN``)::

    RUN/experiment.json     the training settings (checked on --resume)
    RUN/results.md          tables (mean ± s.d. over seeds [95 % CI]), paired comparisons, people table, notes
    RUN/results.json        everything aggregated: settings, per-seed metrics, intervals, timings
    RUN/curves.png          training curves (ROI L1) per arm: pre-training and fine-tuning
    RUN/samples.png         the first held-out real images: RGB | GT | each arm's prediction (first seed)
    RUN/arms/X/seedN/       pretrain/, finetune/ (run folders + done.json), eval.json, zeroshot.json, evals/
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import shlex
import shutil
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from synthgen.errors import UsageError

ARMS: dict[str, dict[str, Any]] = {
    "a": {"label": "real only (from scratch)", "pretrain": None, "use_roi_mask": False, "temporal_frames": 0},
    "b": {"label": "synthgen -> real", "pretrain": "outdoor", "use_roi_mask": False, "temporal_frames": 0},
    "c": {"label": "synthgen -> real, ROI gate", "pretrain": "outdoor", "use_roi_mask": True,
          "temporal_frames": 0},
    "d": {"label": "synthgen, temporal G -> real", "pretrain": "outdoor", "use_roi_mask": False,
          "temporal_frames": None},  # None: the budget's temporal_frames
    "e": {"label": "indoor synth -> real", "pretrain": "indoor", "use_roi_mask": False, "temporal_frames": 0},
    "f": {"label": "primitive people synth -> real", "pretrain": "primitive", "use_roi_mask": False,
          "temporal_frames": 0},
    "g": {"label": "anny people synth -> real", "pretrain": "anny", "use_roi_mask": False, "temporal_frames": 0},
    "h": {"label": "clean camera synth -> real", "pretrain": "clean", "use_roi_mask": False,
          "temporal_frames": 0},
    "i": {"label": "cctv camera synth -> real", "pretrain": "cctv", "use_roi_mask": False, "temporal_frames": 0},
}
#: ``--synthetic-ablation NAME=PATH`` names (the pretrain keys of arms f-i).
ABLATIONS = ("primitive", "anny", "clean", "cctv")

#: Budgets.  ``model``: shared config fields; ``pretrain`` / ``finetune``: per-phase fields.
#: Do not change a budget after runs were made with it: ``--resume`` refuses a changed one.
BUDGETS: dict[str, dict[str, Any]] = {
    # seconds: for tests only (meaningless numbers)
    "tiny": {"model": {"size": 32, "ngf": 4, "ndf": 4, "n_layers_d": 2, "dropout": 0.0, "lr_g": 2e-3,
                       "device": "cpu"},
             "temporal_frames": 1,
             "pretrain": {"batch_size": 2, "samples_per_epoch": 4, "n_epochs": 1, "n_epochs_decay": 0},
             "finetune": {"batch_size": 2, "samples_per_epoch": 4, "n_epochs": 1, "n_epochs_decay": 0,
                          "freeze_encoder_epochs": 0}},
    # < 90 min on the 2-core development CPU (128 px, ngf = ndf = 32) for 5 arms x 2 seeds on nyu2_mini:
    # 200 pre-training steps (batch 4) + 160 fine-tuning steps (batch 2) per arm and seed
    "small": {"model": {"size": 128, "ngf": 32, "ndf": 32, "n_layers_d": 3, "dropout": 0.0, "lr_g": 1e-3,
                        "device": "cpu"},
              "temporal_frames": 2,
              "pretrain": {"batch_size": 4, "samples_per_epoch": 200, "n_epochs": 3, "n_epochs_decay": 1},
              "finetune": {"batch_size": 2, "samples_per_epoch": 80, "n_epochs": 3, "n_epochs_decay": 1,
                           "freeze_encoder_epochs": 1}},
    # <= 15 min per arm and seed on the 2-core CPU (threads 2) with NYU train (795) / test (654):
    # the cpu128 model; one 795-image epoch at batch 4 (199 steps) measured 60 s.  Fine-tuning
    # 6 epochs (1194 steps, ~6 min), pre-training 3 x 1000 samples (750 steps, ~4 min), the
    # evaluations (NYU test 654 x 3 alignments ~50 s per model, outdoor_lidar ~2 s, people test)
    # ~2-3 min for a pre-trained arm: ~12-13 min; real only ~7 min.
    "medium": {"model": {"size": 128, "ngf": 32, "ndf": 32, "n_layers_d": 3, "dropout": 0.0, "lr_g": 1e-3,
                         "device": "cpu"},
               "temporal_frames": 2,
               "pretrain": {"batch_size": 4, "samples_per_epoch": 1000, "n_epochs": 2, "n_epochs_decay": 1},
               "finetune": {"batch_size": 4, "samples_per_epoch": 0, "n_epochs": 4, "n_epochs_decay": 2,
                            "freeze_encoder_epochs": 1}},
    # a GPU: pix2pix at 256 px, ngf = ndf = 64, batch 1, lr 2e-4, dropout 0.5
    "full": {"model": {"size": 256, "ngf": 64, "ndf": 64, "n_layers_d": 3, "dropout": 0.5, "lr_g": 2e-4,
                       "device": "auto"},
             "temporal_frames": 2,
             "pretrain": {"batch_size": 1, "samples_per_epoch": 2000, "n_epochs": 10, "n_epochs_decay": 10},
             "finetune": {"batch_size": 1, "samples_per_epoch": 1000, "n_epochs": 10, "n_epochs_decay": 10,
                          "freeze_encoder_epochs": 2}},
}

#: Encoding max_depth (metres) of the pre-training runs.  Outdoor: pixels beyond 20 m are out of
#: the loss (median synthgen outdoor depth is ~9 m, 74 % of pixels are nearer than 20 m);
#: indoor: 10 m like NYU.  Fine-tuning uses the real data's default (10 m for NYU);
#: --remap-output affine carries 20 m -> 10 m over exactly.
PRETRAIN_MAX_DEPTH = {"outdoor": 20.0, "indoor": 10.0, "primitive": 20.0, "anny": 20.0, "clean": 20.0,
                      "cctv": 20.0}
REAL_MAX_DEPTH = 10.0
TABLE_METRICS = ("abs_rel", "rmse", "rmse_log", "log10", "sq_rel", "silog", "delta1", "delta2", "delta3")
KEY_METRICS = ("abs_rel", "rmse", "delta1")
#: Metrics that get bootstrap intervals and paired comparisons (the tables show KEY_METRICS).
CI_METRICS = ("abs_rel", "rmse", "rmse_log", "silog", "delta1")
ALIGNS = ("none", "median", "lsq")
PEOPLE_ALIGNS = ("none", "median")
N_BOOTSTRAP = 2000
BOOTSTRAP_SEED = 0
#: Bumped when the evaluation code changes what an eval JSON holds: older files are recomputed.
EVAL_VERSION = 2
N_SAMPLE_IMAGES = 4


@dataclass
class Plan:
    """A validated experiment: everything checked before anything is written."""

    out: Path
    budget: str
    seeds: list[int]
    arms: list[str]
    skipped: dict[str, str]
    synthetic: Path | None
    synthetic_indoor: Path | None
    real: Path
    real_kind: str
    real_train: Any
    real_test: Any
    synth_sources: dict[str, Any]
    eigen_crop: bool = False
    device: str | None = None
    command: str = ""
    settings: dict[str, Any] = field(default_factory=dict)
    synth_paths: dict[str, list[str]] = field(default_factory=dict)
    real_test_path: Path | None = None
    real_max_depth: float = REAL_MAX_DEPTH
    zero_shot: dict[str, Any] = field(default_factory=dict)
    zero_shot_paths: dict[str, str] = field(default_factory=dict)
    people_test: Any = None
    people_test_path: Path | None = None
    people_limit: int | None = None
    resume: bool = False
    reevaluate: bool = False
    n_bootstrap: int = N_BOOTSTRAP


# ----------------------------------------------------------------------------- validation

def _parse_ablations(items: list[str] | None) -> dict[str, str]:
    out: dict[str, str] = {}
    for item in items or []:
        name, sep, path = item.partition("=")
        if not sep or name not in ABLATIONS or not path:
            raise UsageError(f"--synthetic-ablation {item!r}: expected NAME=PATH with NAME one of "
                             f"{', '.join(ABLATIONS)}")
        if name in out:
            raise UsageError(f"--synthetic-ablation {name}: given twice")
        out[name] = path
    return out


def _zero_shot_name(path: str, taken: dict[str, Any]) -> str:
    base = "".join(c if c.isalnum() or c in "-_" else "_" for c in Path(path).name) or "data"
    name, k = base, 1
    while name in taken:
        k += 1
        name = f"{base}{k}"
    return name


def training_settings(plan: Plan) -> dict[str, Any]:
    """What the training runs depend on (``experiment.json``; must match on ``--resume``)."""
    return {"budget": plan.budget, "budget_settings": BUDGETS[plan.budget], "real": str(plan.real.resolve()),
            "real_kind": plan.real_kind, "real_train_n": len(plan.real_train), "real_max_depth": plan.real_max_depth,
            "synthetic": plan.synth_paths, "pretrain_max_depth": PRETRAIN_MAX_DEPTH}


def plan_from_args(args: argparse.Namespace) -> Plan:
    """Check the arguments and open every data source; :class:`UsageError` on bad input."""
    from .data import MixSource, SynthgenSource
    from .realdata import check_no_overlap, detect_kind, open_source

    if args.budget not in BUDGETS:
        raise UsageError(f"--budget {args.budget!r}: must be one of {', '.join(BUDGETS)}")
    if args.seeds < 1:
        raise UsageError(f"--seeds {args.seeds}: must be >= 1 (>= 3 for a spread)")
    arms = list(dict.fromkeys(args.arms))
    bad = [a for a in arms if a not in ARMS]
    if bad or not arms:
        raise UsageError(f"--arms {args.arms!r}: letters from {''.join(ARMS)}")
    if args.threads is not None and args.threads < 1:
        raise UsageError(f"--threads {args.threads}: must be >= 1")
    people_limit = getattr(args, "people_limit", None)
    if people_limit is not None and people_limit < 1:
        raise UsageError(f"--people-limit {people_limit}: must be >= 1")
    n_boot = getattr(args, "bootstrap", N_BOOTSTRAP)
    if n_boot < 100:
        raise UsageError(f"--bootstrap {n_boot}: must be >= 100")
    resume = bool(getattr(args, "resume", False))
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {out}: exists and is not a folder")
    if not resume and out.exists() and any(out.iterdir()):
        raise UsageError(f"--out {out}: already exists and is not an empty folder (choose a new one, or "
                         f"--resume to continue it)")
    if resume and out.exists() and any(out.iterdir()) and not (out / "experiment.json").is_file():
        raise UsageError(f"--resume: {out} holds no experiment.json (not an experiment folder)")
    synthetic = list(args.synthetic or []) if isinstance(args.synthetic, (list, tuple)) else [args.synthetic]
    ablations = _parse_ablations(getattr(args, "synthetic_ablation", None))
    zero_shot_args = list(getattr(args, "zero_shot", None) or [])
    checks = [("--synthetic", p) for p in synthetic] + [("--synthetic-indoor", args.synthetic_indoor),
                                                        ("--real", args.real), ("--real-test", args.real_test),
                                                        ("--people-test", getattr(args, "people_test", None))]
    checks += [(f"--synthetic-ablation {k}", v) for k, v in ablations.items()]
    checks += [("--zero-shot", p) for p in zero_shot_args]
    for flag, p in checks:
        if p is not None and not Path(p).exists():
            raise UsageError(f"{flag} {p}: no such file or directory")
    synth: dict[str, Any] = {}
    synth_paths: dict[str, list[str]] = {}
    if synthetic:
        outdoor = [SynthgenSource(p) for p in synthetic]
        synth["outdoor"] = outdoor[0] if len(outdoor) == 1 else MixSource(outdoor)
        synth_paths["outdoor"] = [str(Path(p).resolve()) for p in synthetic]
    skipped: dict[str, str] = {}
    if args.synthetic_indoor is not None:
        synth["indoor"] = SynthgenSource(args.synthetic_indoor)
        synth_paths["indoor"] = [str(Path(args.synthetic_indoor).resolve())]
    for name, path in ablations.items():
        synth[name] = SynthgenSource(path)
        synth_paths[name] = [str(Path(path).resolve())]
    for arm in list(arms):
        key = ARMS[arm]["pretrain"]
        if key is not None and key not in synth:
            arms.remove(arm)
            skipped[arm] = ("no --synthetic given" if key == "outdoor" else
                            "no --synthetic-indoor given" if key == "indoor" else
                            f"no --synthetic-ablation {key}=PATH given")
    if not arms:
        raise UsageError(f"--arms {args.arms!r}: no arm has its data ({'; '.join(skipped.values())})")
    kind = args.real_kind if args.real_kind != "auto" else detect_kind(args.real)
    if kind == "synthgen":
        raise UsageError(f"--real {args.real}: is a synthgen dataset; real RGB-D data is expected")
    split_kinds = ("nyu-mini", "nyu-mat", "nyu-labeled", "lidar")
    if kind in split_kinds:
        train_src = open_source(args.real, kind, "train")
    else:
        train_src = open_source(args.real, kind, depth_format=args.depth_format)
    if args.real_test is not None:
        tkind = detect_kind(args.real_test)
        if tkind == "synthgen":
            raise UsageError(f"--real-test {args.real_test}: is a synthgen dataset; real RGB-D data is expected")
        test_src = (open_source(args.real_test, tkind, "test") if tkind in split_kinds and tkind != "nyu-mini"
                    else open_source(args.real_test, tkind, "all") if tkind == "nyu-mini"
                    else open_source(args.real_test, tkind, depth_format=args.depth_format))
    elif kind in split_kinds:
        test_src = open_source(args.real, kind, "test")
    else:
        raise UsageError("--real-test is needed for a pairs folder (the held-out real images)")
    check_no_overlap(train_src, test_src)
    zero_shot: dict[str, Any] = {}
    zero_shot_paths: dict[str, str] = {}
    for p in zero_shot_args:
        zkind = detect_kind(p)
        if zkind == "synthgen":
            raise UsageError(f"--zero-shot {p}: is a synthgen dataset (use --people-test for synthgen data)")
        name = _zero_shot_name(p, zero_shot)
        zero_shot[name] = open_source(p, zkind, "all" if zkind in split_kinds else None,
                                      depth_format=args.depth_format)
        zero_shot_paths[name] = str(Path(p).resolve())
        check_no_overlap(train_src, zero_shot[name], "fine-tuning")
    people_test = None
    if getattr(args, "people_test", None) is not None:
        people_test = SynthgenSource(args.people_test)
        pt = Path(args.people_test).resolve()
        for key, paths in synth_paths.items():
            if str(pt) in paths:
                raise UsageError(f"--people-test {args.people_test}: is also a pre-training dataset ({key}); "
                                 f"it must be held out")
    argv = getattr(args, "argv", None) or sys.argv
    plan = Plan(out=out, budget=args.budget, seeds=list(range(args.seeds)), arms=arms, skipped=skipped,
                synthetic=Path(synthetic[0]) if synthetic else None, synthetic_indoor=None if args.synthetic_indoor is None else
                Path(args.synthetic_indoor), real=Path(args.real), real_kind=kind, real_train=train_src,
                real_test=test_src, synth_sources=synth, eigen_crop=bool(args.eigen_crop), device=args.device,
                command=" ".join(shlex.quote(a) for a in argv), synth_paths=synth_paths,
                real_test_path=None if args.real_test is None else Path(args.real_test),
                real_max_depth=float(getattr(train_src, "default_max_depth", REAL_MAX_DEPTH)),
                zero_shot=zero_shot, zero_shot_paths=zero_shot_paths, people_test=people_test,
                people_test_path=None if people_test is None else Path(args.people_test),
                people_limit=people_limit, resume=resume, reevaluate=bool(getattr(args, "reevaluate", False)),
                n_bootstrap=int(n_boot))
    if resume and (out / "experiment.json").is_file():
        _check_resume(plan)
    return plan


def _check_resume(plan: Plan) -> None:
    """:class:`UsageError` when the training settings differ from the folder's ``experiment.json``."""
    try:
        saved = json.loads((plan.out / "experiment.json").read_text())["training"]
    except (OSError, ValueError, KeyError) as exc:
        raise UsageError(f"--resume: {plan.out / 'experiment.json'} is not readable ({exc})") from None
    now = json.loads(json.dumps(training_settings(plan)))
    for key in ("budget", "budget_settings", "real", "real_kind", "real_train_n", "real_max_depth",
                "pretrain_max_depth"):
        if saved.get(key) != now.get(key):
            raise UsageError(f"--resume: {key} differs from the finished runs in {plan.out} "
                             f"({saved.get(key)!r} there, {now.get(key)!r} now)")
    for key, paths in now["synthetic"].items():
        if key in saved.get("synthetic", {}) and saved["synthetic"][key] != paths:
            raise UsageError(f"--resume: the {key} pre-training data differs from the finished runs "
                             f"({', '.join(saved['synthetic'][key])} there)")


# ----------------------------------------------------------------------------- configs

def arm_configs(budget: str, arm: str, seed: int, device: str | None = None,
                real_max_depth: float = REAL_MAX_DEPTH) -> tuple[Any, Any]:
    """``(pretrain_config or None, finetune_config)`` of one arm and seed."""
    from .config import load_config

    b = BUDGETS[budget]
    spec = ARMS[arm]
    k = b["temporal_frames"] if spec["temporal_frames"] is None else spec["temporal_frames"]
    common = dict(b["model"], use_roi_mask=spec["use_roi_mask"], temporal_frames=k, seed=seed, save_epoch_freq=0,
                  log_every=1, n_grid_samples=2, checkpoint_every=0)
    if device is not None:
        common["device"] = device
    pre = None
    if spec["pretrain"] is not None:
        pre = load_config("default", **common, **b["pretrain"], max_depth=PRETRAIN_MAX_DEPTH[spec["pretrain"]])
    ft = dict(b["finetune"])
    if spec["pretrain"] is None:
        ft["freeze_encoder_epochs"] = 0  # nothing to protect in a random encoder
    fine = load_config("default", **common, **ft, max_depth=real_max_depth)
    return pre, fine


def budget_summary(budget: str, n_real_train: int, synth_sizes: dict[str, int]) -> dict[str, Any]:
    """Steps and images per phase (for the report)."""
    b = BUDGETS[budget]
    out = {"model": b["model"], "temporal_frames (arm d)": b["temporal_frames"]}
    for phase in ("pretrain", "finetune"):
        p = b[phase]
        n = p["samples_per_epoch"] or (n_real_train if phase == "finetune" else max(synth_sizes.values(), default=0))
        epochs = p["n_epochs"] + p["n_epochs_decay"]
        out[phase] = dict(p, epochs=epochs, steps=epochs * -(-n // p["batch_size"]), images_seen=epochs * n)
    return out


# ----------------------------------------------------------------------------- running

def _fmt_s(seconds: float) -> str:
    return f"{seconds:.0f} s" if seconds < 120 else f"{seconds / 60:.1f} min"


def _eval(ckpt: Path, source: Any, eigen_crop: bool, device: str | None, max_depth: float = REAL_MAX_DEPTH,
          mask: str = "ones", people: bool = False, limit: int | None = None) -> dict[str, Any]:
    from .inference import Predictor, evaluate

    pred = Predictor(ckpt, device=device)
    return evaluate(pred, source, mask, eigen_crop=eigen_crop, min_depth=1e-3, max_depth=max_depth,
                    progress=False, align=list(ALIGNS), people=people,
                    people_align=list(PEOPLE_ALIGNS) if people else None, limit=limit)


def _predictions(ckpt: Path, source: Any, device: str | None, size: tuple[int, int],
                 n: int | None = None) -> list[np.ndarray]:
    import cv2

    from .inference import Predictor

    pred = Predictor(ckpt, device=device)
    out = []
    for i in range(len(source) if n is None else min(n, len(source))):
        s = source.load(i)
        d = pred.predict(s.rgb, None)
        out.append(cv2.resize(d, size, interpolation=cv2.INTER_LINEAR))
    return out


def _phase_done(run_dir: Path) -> dict[str, Any] | None:
    """``done.json`` of a finished training phase (None when it is missing or its checkpoint is)."""
    from .checkpoints import latest_checkpoint

    done = run_dir / "done.json"
    if not done.is_file() or not latest_checkpoint(run_dir).is_file():
        return None
    try:
        return json.loads(done.read_text())
    except (OSError, ValueError):
        return None


def run_finished(base: Path) -> bool:
    """A run (arm, seed) is finished: fine-tuning ``done.json`` + checkpoint, and ``eval.json``."""
    return _phase_done(base / "finetune") is not None and (base / "eval.json").is_file()


def _train_phase(cfg: Any, data: Any, source: Any, run_dir: Path, **kwargs: Any) -> dict[str, Any]:
    """Train one phase from scratch (an unfinished folder is deleted first); ``done.json`` last, atomically."""
    from synthgen.dataset.format import write_json

    from .train import train

    if run_dir.exists():
        shutil.rmtree(run_dir)
    t0 = time.time()
    r = train(cfg, data, run_dir, source=source, progress=False, **kwargs)
    done = {"seconds": time.time() - t0, "steps": r.steps, "epochs": r.epochs, "config": cfg.to_dict()}
    write_json(run_dir / "done.json", done)
    return done


def _eval_tasks(plan: Plan, arm: str, base: Path) -> list[dict[str, Any]]:
    """Every evaluation of one run: file, checkpoint phase, data, settings."""
    pre = ARMS[arm]["pretrain"] is not None
    real_test = str(plan.real_test_path or plan.real)
    tasks = [{"name": "eval", "file": base / "eval.json", "phase": "finetune", "source": plan.real_test,
              "data": real_test, "mask": "ones", "max_depth": plan.real_max_depth, "people": False}]
    if pre:
        tasks.append({"name": "zeroshot", "file": base / "zeroshot.json", "phase": "pretrain",
                      "source": plan.real_test, "data": real_test, "mask": "ones",
                      "max_depth": plan.real_max_depth, "people": False})
    for name, src in plan.zero_shot.items():
        cap = float(getattr(src, "default_max_depth", REAL_MAX_DEPTH))
        for phase in (("finetune", "pretrain") if pre else ("finetune",)):
            tasks.append({"name": f"{'pre_' if phase == 'pretrain' else ''}zs_{name}",
                          "file": base / "evals" / f"{'pre_' if phase == 'pretrain' else ''}zs_{name}.json",
                          "phase": phase, "source": src, "data": plan.zero_shot_paths[name], "mask": "ones",
                          "max_depth": cap, "people": False})
    if plan.people_test is not None:
        cap = float(plan.people_test.default_max_depth)
        for phase in (("finetune", "pretrain") if pre else ("finetune",)):
            tasks.append({"name": f"{'pre_' if phase == 'pretrain' else ''}people",
                          "file": base / "evals" / f"{'pre_' if phase == 'pretrain' else ''}people.json",
                          "phase": phase, "source": plan.people_test, "data": str(plan.people_test_path.resolve()),
                          "mask": "roi", "max_depth": cap, "people": True, "limit": plan.people_limit})
    return tasks


def _signature(task: dict[str, Any], plan: Plan) -> dict[str, Any]:
    return {"version": EVAL_VERSION, "phase": task["phase"], "data": str(Path(task["data"]).resolve()),
            "n_images": len(task["source"]), "mask": task["mask"], "max_depth": task["max_depth"],
            "eigen_crop": plan.eigen_crop, "align": list(ALIGNS), "people": task["people"],
            "people_align": list(PEOPLE_ALIGNS) if task["people"] else None, "limit": task.get("limit")}


def _run_evals(plan: Plan, arm: str, base: Path, log: Any) -> dict[str, dict[str, Any]]:
    """Load or (re)compute every evaluation of a run from its saved checkpoints."""
    from synthgen.dataset.format import write_json

    from .checkpoints import latest_checkpoint
    from .metrics import json_safe

    out: dict[str, dict[str, Any]] = {}
    for task in _eval_tasks(plan, arm, base):
        sig = _signature(task, plan)
        f = task["file"]
        if f.is_file() and not plan.reevaluate:
            try:
                old = json.loads(f.read_text())
            except (OSError, ValueError):
                old = None
            if old is not None and old.get("signature") == json.loads(json.dumps(sig)):
                out[task["name"]] = old
                continue
        t0 = time.time()
        ev = _eval(latest_checkpoint(base / task["phase"]), task["source"], plan.eigen_crop, plan.device,
                   task["max_depth"], task["mask"], task["people"], task.get("limit"))
        ev["signature"], ev["elapsed_s"] = sig, time.time() - t0
        f.parent.mkdir(parents=True, exist_ok=True)
        write_json(f, json_safe(ev))
        out[task["name"]] = json.loads(json.dumps(json_safe(ev)))
        m = ev["metrics"]
        extra = ""
        if task["people"]:
            p = ev["people"]
            g = p["ground_error_m"]["median"]
            extra = f", {p['count']} people, ground error median {g:.2f} m" if g is not None else ", no people"
        log(f"    {task['name']}: abs_rel {m['abs_rel']:.3f}, rmse {m['rmse']:.3f} m, delta1 {m['delta1']:.3f} "
            f"(metric; lsq abs_rel {ev['by_align']['lsq']['metrics']['abs_rel']:.3f}){extra} "
            f"[{_fmt_s(ev['elapsed_s'])}]")
    return out


def _check_finished_configs(plan: Plan) -> None:
    """``--resume``: a finished phase's config must be what this budget makes now (else refuse)."""
    for seed in plan.seeds:
        for arm in plan.arms:
            base = plan.out / "arms" / arm / f"seed{seed}"
            pre_cfg, ft_cfg = arm_configs(plan.budget, arm, seed, plan.device, plan.real_max_depth)
            for phase, cfg in (("pretrain", pre_cfg), ("finetune", ft_cfg)):
                done = _phase_done(base / phase) if cfg is not None else None
                if done is None:
                    continue
                ignore = {"device", "num_workers", "output_scale", "output_shift"}
                saved = {k: v for k, v in done.get("config", {}).items() if k not in ignore}
                now = {k: v for k, v in json.loads(json.dumps(cfg.to_dict())).items() if k not in ignore}
                if saved != now:
                    diff = sorted(k for k in set(saved) | set(now) if saved.get(k) != now.get(k))
                    raise UsageError(f"--resume: {base / phase} was trained with another config "
                                     f"({', '.join(diff)} differ)")


def run_transfer(plan: Plan, log: Any = print) -> dict[str, Any]:
    """Train (or, with ``--resume``, skip finished runs) and evaluate every arm and seed; write the results."""
    from synthgen.dataset.format import write_json

    from .metrics import json_safe

    t_start = time.time()
    if plan.resume:
        _check_finished_configs(plan)
    plan.out.mkdir(parents=True, exist_ok=True)
    exp_file = plan.out / "experiment.json"
    settings = training_settings(plan)
    if exp_file.is_file():  # resume: keep earlier data keys (e.g. an ablation dataset not given this time)
        saved = json.loads(exp_file.read_text())["training"]
        settings["synthetic"] = {**saved.get("synthetic", {}), **settings["synthetic"]}
    write_json(exp_file, json_safe({"training": settings, "command": plan.command}))
    summary = budget_summary(plan.budget, len(plan.real_train),
                             {k: len(v) for k, v in plan.synth_sources.items()})
    log(f"experiment transfer: budget {plan.budget}, arms {''.join(plan.arms)}, seeds {plan.seeds}, "
        f"real {plan.real_kind} {len(plan.real_train)} train / {len(plan.real_test)} test"
        f"{', resuming ' + str(plan.out) if plan.resume else ''}")
    for arm, why in plan.skipped.items():
        log(f"  arm {arm} ({ARMS[arm]['label']}): skipped - {why}")
    log(f"  pre-training {summary['pretrain']['steps']} steps, fine-tuning {summary['finetune']['steps']} steps "
        f"per arm and seed")
    n_total = len(plan.arms) * len(plan.seeds)
    done_n, trained_s, trained_n = 0, 0.0, 0
    for seed in plan.seeds:
        for arm in plan.arms:
            spec = ARMS[arm]
            base = plan.out / "arms" / arm / f"seed{seed}"
            tag = f"[{done_n + 1}/{n_total}] arm {arm} seed {seed}"
            pre_cfg, ft_cfg = arm_configs(plan.budget, arm, seed, plan.device, plan.real_max_depth)
            t0 = time.time()
            trained = False
            pre_missing = pre_cfg is not None and _phase_done(base / "pretrain") is None
            if _phase_done(base / "finetune") is not None and not pre_missing:
                log(f"{tag}: {'finished' if run_finished(base) else 'trained'} earlier, training skipped")
            else:
                if pre_missing:
                    if base.exists():
                        shutil.rmtree(base)  # everything after an unfinished pre-training depends on it
                    src = plan.synth_sources[spec["pretrain"]]
                    log(f"{tag}: pre-training on {spec['pretrain']} synthgen ({len(src)} frames)...")
                    d = _train_phase(pre_cfg, src.root, src, base / "pretrain")
                    log(f"    pre-trained in {_fmt_s(d['seconds'])} ({d['steps']} steps)")
                elif pre_cfg is not None:
                    log(f"{tag}: pre-training finished earlier, reused")
                if (base / "eval.json").exists():
                    (base / "eval.json").unlink()
                init = None if pre_cfg is None else base / "pretrain" / "checkpoints" / "latest.pt"
                log(f"{tag}: fine-tuning on real ({len(plan.real_train)} images)"
                    f"{' from the pre-trained generator' if init else ' from scratch'}...")
                d = _train_phase(ft_cfg, plan.real, plan.real_train, base / "finetune", init_from=init,
                                 remap_output="affine")
                log(f"    fine-tuned in {_fmt_s(d['seconds'])} ({d['steps']} steps)")
                trained = True
            _run_evals(plan, arm, base, log)
            done_n += 1
            if trained:
                trained_s += time.time() - t0
                trained_n += 1
            left = n_total - done_n
            eta = f", ~{_fmt_s(trained_s / trained_n * left)} left" if trained_n and left else ""
            log(f"    [{done_n}/{n_total} done, {_fmt_s(time.time() - t_start)} elapsed{eta}]")
            write_results(plan, summary, t_start, plots=False)
    results = write_results(plan, summary, t_start, plots=True)
    log(f"wrote {plan.out / 'results.md'}, results.json, curves.png, samples.png "
        f"({_fmt_s(time.time() - t_start)} in all)")
    log(results_table(results))
    return results


def collect_runs(plan: Plan) -> dict[str, dict[str, Any]]:
    """``{arm: {seed: record}}`` of the finished runs on disk (for the plan's arms and seeds)."""
    runs: dict[str, dict[str, Any]] = {}
    for arm in plan.arms:
        for seed in plan.seeds:
            base = plan.out / "arms" / arm / f"seed{seed}"
            if not run_finished(base):
                continue
            rec: dict[str, Any] = {"seed": seed, "evals": {}}
            pre, ft = _phase_done(base / "pretrain"), _phase_done(base / "finetune")
            rec["pretrain_s"] = pre["seconds"] if pre else 0.0
            rec["pretrain_steps"] = pre["steps"] if pre else 0
            rec["finetune_s"], rec["finetune_steps"] = ft["seconds"], ft["steps"]
            eval_s = 0.0
            for task in _eval_tasks(plan, arm, base):
                if task["file"].is_file():
                    try:
                        ev = json.loads(task["file"].read_text())
                    except (OSError, ValueError):
                        continue
                    if ev.get("signature") != json.loads(json.dumps(_signature(task, plan))):
                        continue  # stale: recomputed on the next --resume
                    rec["evals"][task["name"]] = ev
                    eval_s += float(ev.get("elapsed_s") or 0.0)
            if "eval" not in rec["evals"]:
                continue
            rec["eval_s"] = eval_s
            rec["total_s"] = rec["pretrain_s"] + rec["finetune_s"] + eval_s
            rec["metrics"] = rec["evals"]["eval"]["metrics"]
            if "zeroshot" in rec["evals"]:
                rec["zeroshot"] = rec["evals"]["zeroshot"]["metrics"]
            runs.setdefault(arm, {})[str(seed)] = rec
    return runs


def write_results(plan: Plan, summary: dict[str, Any], t_start: float, plots: bool) -> dict[str, Any]:
    """Aggregate the finished runs into ``results.json`` / ``results.md`` (and the plots)."""
    from synthgen.dataset.format import write_json, write_text

    from .metrics import json_safe

    runs = collect_runs(plan)
    results = aggregate(plan, runs, summary)
    results["wall_time_s"] = time.time() - t_start
    write_json(plan.out / "results.json", json_safe(results))
    if plots and runs:
        write_plots(plan, runs)
    write_text(plan.out / "results.md", results_markdown(results))
    return json.loads(json.dumps(json_safe(results)))


# ----------------------------------------------------------------------------- aggregation

def _mean_sd(values: list[float]) -> tuple[float, float]:
    v = np.asarray([x for x in values if x is not None and np.isfinite(x)], dtype=np.float64)
    if v.size == 0:
        return float("nan"), float("nan")
    return float(v.mean()), float(v.std(ddof=1)) if v.size > 1 else 0.0


def _per_image_means(by_seed: dict[str, Any], name: str, align: str, metric: str,
                     seeds: list[str]) -> dict[str, float]:
    """``{image key: metric averaged over seeds}`` for the images every given seed evaluated."""
    tables = []
    for s in seeds:
        ev = by_seed[s]["evals"].get(name)
        if ev is None:
            return {}
        per = ev["by_align"][align]["per_image"]
        tables.append({k: v[metric] for k, v in per.items() if v is not None and v.get(metric) is not None})
    if not tables:
        return {}
    keys = set(tables[0]).intersection(*tables[1:])
    return {k: float(np.mean([t[k] for t in tables])) for k in sorted(keys)}


def _eval_names(runs: dict[str, dict[str, Any]]) -> list[str]:
    names: list[str] = []
    for by_seed in runs.values():
        for rec in by_seed.values():
            for n in rec["evals"]:
                if n not in names:
                    names.append(n)
    order = {"eval": 0, "zeroshot": 1}
    return sorted(names, key=lambda n: (order.get(n, 2), n.startswith("pre_"), n))


def aggregate(plan: Plan, runs: dict[str, dict[str, Any]], summary: dict[str, Any]) -> dict[str, Any]:
    """Per arm and evaluation: mean / s.d. over seeds, bootstrap CIs over images; paired comparisons to (a)."""
    from .metrics import bootstrap_ci

    nb = plan.n_bootstrap
    arms: dict[str, Any] = {}
    names = _eval_names(runs)
    for arm in plan.arms:
        by_seed = runs.get(arm)
        if not by_seed:
            continue
        seeds = [str(s) for s in plan.seeds if str(s) in by_seed]
        recs = [by_seed[s] for s in seeds]
        entry: dict[str, Any] = {"label": ARMS[arm]["label"], "n_seeds": len(seeds), "seeds": [int(s) for s in seeds],
                                 "mean": {}, "sd": {}, "per_seed": {s: by_seed[s]["metrics"] for s in seeds},
                                 "time_s": {k: float(np.mean([r.get(k, 0.0) for r in recs]))
                                            for k in ("pretrain_s", "finetune_s", "eval_s", "total_s")},
                                 "evals": {}, "people": {}}
        for name in names:
            have = [s for s in seeds if name in by_seed[s]["evals"]]
            if not have:
                continue
            ev_entry: dict[str, Any] = {"n_seeds": len(have), "seeds": [int(s) for s in have]}
            for align in ALIGNS:
                a_entry: dict[str, Any] = {"mean": {}, "sd": {}, "ci95": {}, "per_seed": {}}
                for s in have:
                    a_entry["per_seed"][s] = by_seed[s]["evals"][name]["by_align"][align]["metrics"]
                for k in TABLE_METRICS:
                    a_entry["mean"][k], a_entry["sd"][k] = _mean_sd([a_entry["per_seed"][s][k] for s in have])
                for k in CI_METRICS:
                    per_img = _per_image_means(by_seed, name, align, k, have)
                    _, lo, hi = bootstrap_ci(np.asarray(list(per_img.values())), nb, seed=BOOTSTRAP_SEED)
                    a_entry["ci95"][k] = [lo, hi]
                a_entry["n_images"] = len(_per_image_means(by_seed, name, align, "abs_rel", have))
                ev_entry[align] = a_entry
            entry["evals"][name] = ev_entry
            if "people_by_align" in by_seed[have[0]]["evals"][name]:
                entry["people"][name] = _people_aggregate([by_seed[s]["evals"][name] for s in have])
        ev = entry["evals"]["eval"]["none"]
        entry["mean"], entry["sd"], entry["ci95"] = ev["mean"], ev["sd"], ev["ci95"]
        if "zeroshot" in entry["evals"]:
            zs = entry["evals"]["zeroshot"]["none"]
            entry["zeroshot_mean"], entry["zeroshot_sd"] = zs["mean"], zs["sd"]
        arms[arm] = entry
    paired: dict[str, Any] = {}
    comparisons: dict[str, Any] = {}
    if "a" in arms:
        ref_seeds = runs["a"]
        for name in [n for n in names if not n.startswith("pre_") and n != "zeroshot"
                     and "people_by_align" not in _first_eval(runs, n)]:
            paired[name] = {}
            for align in ALIGNS:
                paired[name][align] = {}
                for arm, e in arms.items():
                    if arm == "a":
                        continue
                    common = [s for s in e["seeds"] if s in arms["a"]["seeds"]]
                    common = [str(s) for s in common if name in runs[arm][str(s)]["evals"]
                              and name in ref_seeds[str(s)]["evals"]]
                    if not common:
                        continue
                    cmp: dict[str, Any] = {"n_seeds": len(common)}
                    for k in CI_METRICS:
                        x = _per_image_means(runs[arm], name, align, k, common)
                        r = _per_image_means(ref_seeds, name, align, k, common)
                        keys = sorted(set(x) & set(r))
                        d = np.asarray([x[q] - r[q] for q in keys])
                        diff, lo, hi = bootstrap_ci(d, nb, seed=BOOTSTRAP_SEED)
                        better = diff > 0 if k.startswith("delta") else diff < 0
                        beyond = bool(np.isfinite(lo) and (lo > 0 or hi < 0))
                        ex, ea = arms[arm]["evals"][name][align], arms["a"]["evals"][name][align]
                        spread = ex["sd"][k] + ea["sd"][k]
                        cmp[k] = {"diff": diff, "ci95": [lo, hi], "n_images": len(keys),
                                  "verdict": ("better" if better else "worse") if beyond else "within CI",
                                  "spread": spread,
                                  "beyond_seed_spread": bool(len(common) >= 2 and abs(diff) > spread)}
                    paired[name][align][arm] = cmp
        for arm, c in paired.get("eval", {}).get("none", {}).items():
            comparisons[arm] = {k: c[k] for k in KEY_METRICS}
    d = {"synthetic": plan.synth_paths, "real": str(plan.real), "real_kind": plan.real_kind,
         "real_test_path": str(plan.real_test_path or plan.real),
         "real_train": _keys_or_count(plan.real_train), "real_test": _keys_or_count(plan.real_test),
         "synthetic_frames": {k: len(v) for k, v in plan.synth_sources.items()},
         "zero_shot": {k: {"path": plan.zero_shot_paths[k], "n_images": len(v),
                           "max_depth": float(getattr(v, "default_max_depth", REAL_MAX_DEPTH))}
                       for k, v in plan.zero_shot.items()},
         "people_test": None if plan.people_test is None else {"path": str(plan.people_test_path),
                                                                "frames": len(plan.people_test),
                                                                "limit": plan.people_limit,
                                                                **_held_out(plan)}}
    return {"experiment": "transfer", "budget": plan.budget, "budget_settings": summary, "seeds": plan.seeds,
            "arms_run": plan.arms, "arms_finished": {a: e["seeds"] for a, e in arms.items()},
            "skipped": plan.skipped, "command": plan.command, "data": d,
            "evaluation": {"mask": "ones", "min_depth": 1e-3, "max_depth": plan.real_max_depth,
                           "eigen_crop": plan.eigen_crop, "resolution": "native (prediction resized back)",
                           "aligns": list(ALIGNS), "bootstrap": {"resamples": plan.n_bootstrap,
                                                                 "seed": BOOTSTRAP_SEED, "level": 0.95},
                           "eval_version": EVAL_VERSION},
            "pretrain_max_depth": PRETRAIN_MAX_DEPTH, "arms": arms, "comparisons_vs_a": comparisons,
            "paired_vs_a": paired}


def _render_configs(source: Any) -> list[dict[str, Any]]:
    """The render configs (``dataset.json["config"]``) of a synthgen source or mix."""
    subs = getattr(source, "sources", None) or [source]
    out = []
    for s in subs:
        ds = getattr(s, "dataset", None)
        out.append(dict(getattr(ds, "header", {}).get("config", {}) or {}) if ds is not None else {})
    return out


def _held_out(plan: Plan) -> dict[str, Any]:
    """Preset and seed of the people test set, and whether they differ from every pre-training dataset's."""
    test = _render_configs(plan.people_test)[0]
    pre = [c for src in plan.synth_sources.values() for c in _render_configs(src)]
    presets = sorted({str(c.get("scene")) for c in pre})
    seeds = sorted({c.get("seed") for c in pre if c.get("seed") is not None})
    return {"preset": test.get("scene"), "seed": test.get("seed"), "pretrain_presets": presets,
            "pretrain_seeds": seeds, "preset_held_out": str(test.get("scene")) not in presets,
            "seed_held_out": test.get("seed") not in seeds}


def _first_eval(runs: dict[str, dict[str, Any]], name: str) -> dict[str, Any]:
    for by_seed in runs.values():
        for rec in by_seed.values():
            if name in rec["evals"]:
                return rec["evals"][name]
    return {}


def _keys_or_count(source: Any) -> Any:
    if len(source) > 20:
        return len(source)
    return [source.load(i).key for i in range(len(source))]


def _people_aggregate(evs: list[dict[str, Any]]) -> dict[str, Any]:
    """People-level summaries over seeds: mean ± s.d. of each seed's median / p90."""
    from .people import ERROR_KEYS

    out: dict[str, Any] = {}
    for align in evs[0]["people_by_align"]:
        sums = [e["people_by_align"][align] for e in evs]

        def agg(groups: list[dict[str, Any]]) -> dict[str, Any]:
            g: dict[str, Any] = {"count": int(np.mean([x["count"] for x in groups]))}
            for k in ERROR_KEYS:
                for stat in ("median", "p90"):
                    g[f"{k}_{stat}"] = _mean_sd([x[k][stat] for x in groups])
            return g

        entry = agg(sums)
        entry["by_distance"] = {b: agg([x["by_distance"][b] for x in sums]) for b in sums[0]["by_distance"]}
        entry["by_visibility"] = {b: agg([x["by_visibility"][b] for x in sums])
                                  for b in sums[0]["by_visibility"] if all(b in x["by_visibility"] for x in sums)}
        out[align] = entry
    return out


def _cell(mean: float | None, sd: float | None, n: int, metric: str, ci: list | None = None) -> str:
    digits = 3 if metric != "silog" else 2
    if mean is None or not np.isfinite(mean):
        return "n/a"
    s = f"{mean:.{digits}f} ± {sd:.{digits}f}" if n > 1 else f"{mean:.{digits}f}"
    if ci is not None and ci[0] is not None and np.isfinite(ci[0]):
        s += f" [{ci[0]:.{digits}f}, {ci[1]:.{digits}f}]"
    return s


def results_table(results: dict[str, Any], zeroshot: bool = False, name: str | None = None, align: str = "none",
                  metrics: tuple[str, ...] = TABLE_METRICS, ci: bool = False) -> str:
    """Markdown table: one row per arm, mean ± s.d. over seeds (``ci``: and the 95 % bootstrap CI)."""
    name = name or ("zeroshot" if zeroshot else "eval")
    heads = [f"{k} {'↑' if k.startswith('delta') else '↓'}" for k in metrics]
    lines = ["| arm | " + " | ".join(heads) + " |", "|---|" + "---|" * len(heads)]
    for arm, e in results["arms"].items():
        ev = e.get("evals", {}).get(name)
        if ev is None:
            continue
        a = ev[align]
        cells = [_cell(a["mean"][k], a["sd"][k], ev["n_seeds"], k, a["ci95"].get(k) if ci else None) for k in metrics]
        lines.append(f"| ({arm}) {e['label']} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


ALIGN_TEXT = {"none": "metric (no alignment)", "median": "per-image median scaling",
              "lsq": "per-image least-squares scale and shift in disparity (MiDaS protocol)"}


def _eval_title(name: str, results: dict[str, Any]) -> str:
    d = results["data"]
    if name == "eval":
        return f"Fine-tuned on real, tested on the held-out real images ({d['real_kind']})"
    if name == "zeroshot":
        return "Pre-trained only, zero-shot on the held-out real images (before fine-tuning)"
    pre = name.startswith("pre_")
    base = name[4:] if pre else name
    if base.startswith("zs_"):
        return (f"Zero-shot on {base[3:]} ({'pre-trained generators, before fine-tuning' if pre else 'the fine-tuned models'})")
    return name


def _paired_table(results: dict[str, Any], name: str, align: str) -> list[str]:
    comp = results.get("paired_vs_a", {}).get(name, {}).get(align, {})
    if not comp:
        return []
    lines = ["| arm | " + " | ".join(f"Δ{k}" for k in KEY_METRICS) + " |", "|---|" + "---|" * len(KEY_METRICS)]
    for arm, c in comp.items():
        cells = []
        for k in KEY_METRICS:
            x = c[k]
            lo, hi = x["ci95"]
            ci = f" [{lo:+.3f}, {hi:+.3f}]" if lo is not None and np.isfinite(lo) else ""
            cells.append(f"{x['diff']:+.3f}{ci} **{x['verdict']}**" if x["verdict"] != "within CI"
                         else f"{x['diff']:+.3f}{ci} within CI")
        lines.append(f"| ({arm}) vs (a), {c['n_seeds']} seeds | " + " | ".join(cells) + " |")
    return lines


def _beyond_sentences(results: dict[str, Any]) -> list[str]:
    out = []
    for name, by_align in results.get("paired_vs_a", {}).items():
        for align, comp in by_align.items():
            for arm, c in comp.items():
                for k in KEY_METRICS:
                    if c[k]["verdict"] != "within CI":
                        out.append(f"({arm}) {c[k]['verdict']} than (a) in {k} on {name} ({align}): "
                                   f"{c[k]['diff']:+.3f}, 95 % CI [{c[k]['ci95'][0]:+.3f}, {c[k]['ci95'][1]:+.3f}]"
                                   f"{'; also beyond the seed spread' if c[k]['beyond_seed_spread'] else ''}")
    return out


def people_markdown(results: dict[str, Any]) -> list[str]:
    rows = []
    for arm, e in results["arms"].items():
        for name, by_align in e.get("people", {}).items():
            for align, p in by_align.items():
                rows.append((arm, e, name, align, p))
    if not rows:
        return []
    pt = results["data"].get("people_test") or {}
    held = (f"preset `{pt.get('preset')}` ({'not ' if pt.get('preset_held_out') else '**also**'} used in "
            f"pre-training: {', '.join(pt.get('pretrain_presets') or []) or '-'}), seed {pt.get('seed')} "
            f"({'differs from' if pt.get('seed_held_out') else '**equals one of**'} the pre-training seeds)")
    lines = ["## People-level errors on the held-out synthgen crowd test set", "",
             f"Data: `{pt.get('path')}` ({pt.get('frames')} frames{', first ' + str(pt['limit']) if pt.get('limit') else ''}; "
             f"{held}); "
             "gate fed the ROI. Per visible person: the median depth error over its instance pixels, and the "
             "ground-plane position error: the mask's pixels back-projected with the predicted depth (undistorted "
             "with the lens `dist` when present), projected to z = 0, per-axis median, distance to the true "
             "`position` (*foot*: only the lowest 10 % of the mask's rows). *Oracle*: the same estimator with the "
             "true depth (its floor). Cells: mean ± s.d. over seeds of each seed's median (p90).", "",
             "| arm | model | align | people | ground m median | ground m p90 | foot m median | depth abs m median "
             "| depth rel median | oracle ground m |", "|---|---|---|---|---|---|---|---|---|---|"]
    for arm, e, name, align, p in rows:
        c = lambda k: _cell(*p[k], e["n_seeds"], "x")  # noqa: E731
        lines.append(f"| ({arm}) | {'pre-trained' if name.startswith('pre_') else 'fine-tuned'} | {align} | "
                     f"{p['count']} | {c('ground_error_m_median')} | {c('ground_error_m_p90')} | "
                     f"{c('foot_error_m_median')} | {c('depth_abs_m_median')} | {c('depth_rel_median')} | "
                     f"{c('oracle_ground_error_m_median')} |")
    lines += ["", "Ground-plane error (median, metres) by true distance, metric depth:", ""]
    bins = list(rows[0][4]["by_distance"])
    lines += ["| arm | model | " + " | ".join(bins) + " |", "|---|---|" + "---|" * len(bins)]
    for arm, e, name, align, p in rows:
        if align != "none":
            continue
        cells = [f"{_cell(*p['by_distance'][b]['ground_error_m_median'], e['n_seeds'], 'x')} "
                 f"(n={p['by_distance'][b]['count']})" for b in bins]
        lines.append(f"| ({arm}) | {'pre-trained' if name.startswith('pre_') else 'fine-tuned'} | "
                     + " | ".join(cells) + " |")
    vbins = list(rows[0][4]["by_visibility"])
    if vbins:
        lines += ["", "Ground-plane error (median, metres) by visible fraction, metric depth:", "",
                  "| arm | model | " + " | ".join(vbins) + " |", "|---|---|" + "---|" * len(vbins)]
        for arm, e, name, align, p in rows:
            if align != "none":
                continue
            cells = [f"{_cell(*p['by_visibility'][b]['ground_error_m_median'], e['n_seeds'], 'x')} "
                     f"(n={p['by_visibility'][b]['count']})" if b in p["by_visibility"] else "n/a" for b in vbins]
            lines.append(f"| ({arm}) | {'pre-trained' if name.startswith('pre_') else 'fine-tuned'} | "
                         + " | ".join(cells) + " |")
    return lines + [""]


def results_markdown(results: dict[str, Any]) -> str:
    """The ``results.md`` report."""
    b = results["budget_settings"]
    ev = results["evaluation"]
    d = results["data"]
    n_seeds = len(results["seeds"])
    boot = ev["bootstrap"]
    lines = [f"# Transfer experiment ({results['budget']} budget)", "",
             f"Command: `{results['command']}`", "",
             f"Wall time of the last invocation: {_fmt_s(results.get('wall_time_s', float('nan')))}.", "",
             f"Seeds: {', '.join(map(str, results['seeds']))} (the same seed for pre-training and fine-tuning, "
             f"and across arms). Finished runs: "
             + ", ".join(f"({a}) {len(s)}/{n_seeds}" for a, s in results["arms_finished"].items()) + ".", "",
             f"Held-out real images ({d['real_kind']}, `{d['real_test_path']}`): {d['real_test']}; fine-tuning "
             f"images: {d['real_train']}.",
             f"Metrics per image at native resolution, then averaged; gate input all ones (`--mask ones`), depth "
             f"cap {ev['max_depth']:g} m, min {ev['min_depth']:g} m, Eigen crop {'on' if ev['eigen_crop'] else 'off'}.",
             "",
             f"Cells: mean ± sample s.d. over seeds (the seed spread) [95 % bootstrap interval over the test "
             f"images: per-image metrics averaged over the seeds, {boot['resamples']} resamples, rng seed "
             f"{boot['seed']}]. Alignments: " + "; ".join(f"`{a}` = {ALIGN_TEXT[a]}" for a in ev["aligns"]) +
             ". `lsq` fits s, t minimising sum((s/pred + t - 1/gt)^2) over the valid pixels, then evaluates "
             "1 / max(s/pred + t, 1/cap) in depth.", ""]
    names: list[str] = []
    for e in results["arms"].values():
        for n in e.get("evals", {}):
            if n not in names and not n.endswith("people"):
                names.append(n)
    order = {"eval": 0, "zeroshot": 1}
    names.sort(key=lambda n: (order.get(n, 2), n.startswith("pre_"), n))
    for name in names:
        lines += [f"## {_eval_title(name, results)}", ""]
        for align in ev["aligns"]:
            lines += [f"{ALIGN_TEXT[align][0].upper() + ALIGN_TEXT[align][1:]}:", "",
                      results_table(results, name=name, align=align, metrics=KEY_METRICS, ci=True), ""]
        lines += ["All metrics, metric depth (mean ± s.d. over seeds):", "",
                  results_table(results, name=name, align="none"), ""]
    paired = results.get("paired_vs_a") or {}
    if paired:
        lines += ["## Paired differences to arm (a) (same images)", "",
                  "Δ = mean over images of (arm − (a)), per-image metrics averaged over the seeds both have, "
                  "[95 % paired bootstrap interval]. **better** / **worse**: the interval excludes 0 (beyond the "
                  "interval); *within CI*: it does not.", ""]
        for name in paired:
            for align in paired[name]:
                t = _paired_table(results, name, align)
                if t:
                    lines += [f"{_eval_title(name, results)}, {ALIGN_TEXT[align]}:", ""] + t + [""]
        beyond = _beyond_sentences(results)
        lines += ["Differences beyond the 95 % intervals:", ""]
        lines += [f"* {s}" for s in beyond] if beyond else ["* none"]
        lines.append("")
    lines += people_markdown(results)
    if results["skipped"]:
        lines += ["## Skipped", ""] + [f"* ({a}) {ARMS[a]['label']}: {why}" for a, why in results["skipped"].items()]
        lines.append("")
    lines += ["## Budget", "",
              f"* model: {json.dumps(b['model'])}; temporal arm (d): k = {b['temporal_frames (arm d)']} previous frames",
              f"* pre-training: {b['pretrain']['steps']} steps (batch {b['pretrain']['batch_size']}, "
              f"{b['pretrain']['epochs']} epochs of {b['pretrain']['samples_per_epoch'] or 'all'} samples), encoding "
              f"max depth {results['pretrain_max_depth']}",
              f"* fine-tuning: {b['finetune']['steps']} steps (batch {b['finetune']['batch_size']}, "
              f"{b['finetune']['epochs']} epochs of {b['finetune']['samples_per_epoch'] or 'all'} samples), max depth "
              f"{ev['max_depth']:g} m, encoder frozen for the first {b['finetune']['freeze_encoder_epochs']} "
              f"epoch(s) in the pre-trained arms, new optimizers, discriminator re-initialised, "
              f"output remap `affine`",
              "", "Mean wall time per arm and seed:", "",
              "| arm | pre-training | fine-tuning | evaluation | total |", "|---|---|---|---|---|"]
    for arm, e in results["arms"].items():
        t = e["time_s"]
        lines.append(f"| ({arm}) | {_fmt_s(t['pretrain_s']) if t['pretrain_s'] else '-'} | "
                     f"{_fmt_s(t['finetune_s'])} | {_fmt_s(t['eval_s'])} | {_fmt_s(t['total_s'])} |")
    lines += ["", "![curves](curves.png)", "", "![samples](samples.png)", ""]
    return "\n".join(lines)


# ----------------------------------------------------------------------------- plots

def _read_l1(csv_path: Path) -> tuple[np.ndarray, np.ndarray]:
    if not csv_path.is_file():
        return np.zeros(0), np.zeros(0)
    with open(csv_path, newline="") as f:
        rows = list(csv.DictReader(f))
    return np.array([float(r["step"]) for r in rows]), np.array([float(r["G_L1"]) for r in rows])


def _smooth(y: np.ndarray, n: int = 9) -> np.ndarray:
    if y.size < n:
        return y
    k = np.ones(n) / n
    return np.convolve(np.pad(y, (n // 2, n - 1 - n // 2), mode="edge"), k, mode="valid")


def write_plots(plan: Plan, runs: dict[str, dict[str, Any]]) -> None:
    """``curves.png`` (ROI L1 per arm, mean over seeds) and ``samples.png`` (first finished seed's predictions
    on the first :data:`N_SAMPLE_IMAGES` held-out images)."""
    from synthgen.dataset.format import write_png

    from .viz import colourize_depth, make_grid, save_figure

    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(1, 2, figsize=(11, 4))
        for arm in [a for a in plan.arms if a in runs]:
            for ax, phase in zip(axes, ("pretrain", "finetune")):
                curves = [_read_l1(plan.out / "arms" / arm / f"seed{s}" / phase / "losses.csv") for s in runs[arm]]
                curves = [c for c in curves if c[0].size]
                if not curves:
                    continue
                n = min(c[0].size for c in curves)
                y = np.mean([c[1][:n] for c in curves], axis=0)
                ax.plot(curves[0][0][:n], _smooth(y), label=f"({arm}) {ARMS[arm]['label']}", linewidth=1.2)
        axes[0].set_title("pre-training on synthgen: ROI L1 x lambda (mean over seeds)")
        axes[1].set_title("fine-tuning on real: L1 x lambda (mean over seeds)")
        for ax in axes:
            ax.set_xlabel("step")
            ax.grid(alpha=0.3)
            if ax.lines:
                ax.legend(fontsize=7)
        fig.tight_layout()
        save_figure(fig, plan.out / "curves.png", dpi=80)
    except ImportError:  # pragma: no cover - matplotlib is a training extra
        pass
    # samples: rows = held-out images, columns = RGB | GT | each arm (first seed)
    import cv2

    w, h = 160, 120
    arms = [a for a in plan.arms if a in runs]
    preds = {}
    for arm in arms:
        seed = min(runs[arm], key=int)
        preds[arm] = _predictions(plan.out / "arms" / arm / f"seed{seed}" / "finetune" / "checkpoints" / "latest.pt",
                                  plan.real_test, plan.device, (w, h), N_SAMPLE_IMAGES)
    rows = []
    for i in range(min(N_SAMPLE_IMAGES, len(plan.real_test))):
        s = plan.real_test.load(i)
        rgb = cv2.resize(s.rgb, (w, h), interpolation=cv2.INTER_AREA)
        gt = cv2.resize(np.where(s.valid, s.depth, np.nan).astype(np.float32), (w, h),
                        interpolation=cv2.INTER_NEAREST_EXACT)
        rows.append([rgb, colourize_depth(gt, REAL_MAX_DEPTH, np.isfinite(gt))] +
                    [colourize_depth(preds[a][i], REAL_MAX_DEPTH) for a in arms])
    labels = ["RGB", "GT"] + [f"({a})" for a in arms]
    for j, lab in enumerate(labels):
        tile = rows[0][j] = rows[0][j].copy()
        cv2.putText(tile, lab, (4, 14), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 0), 3, cv2.LINE_AA)
        cv2.putText(tile, lab, (4, 14), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (255, 255, 255), 1, cv2.LINE_AA)
    write_png(plan.out / "samples.png", make_grid(rows, min_tile=120))


# ----------------------------------------------------------------------------- CLI

def run_transfer_cli(args: argparse.Namespace) -> int:
    """``experiment transfer``: validate (nothing written on bad input), then run."""
    plan = plan_from_args(args)
    if args.threads is not None:
        import torch

        torch.set_num_threads(args.threads)
    run_transfer(plan, log=lambda msg: print(msg, flush=True))
    return 0
