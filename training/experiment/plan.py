"""The transfer experiment's plan: arms, budgets, metric lists and the validated :class:`Plan`.

Everything here is checked before anything is written (see :mod:`training.experiment.run`).
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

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
    "j": {"label": "old recipe: linear 20 m, L1+GAN", "pretrain": "outdoor", "use_roi_mask": False,
          "temporal_frames": 0, "recipe": "old"},
    "k": {"label": "new recipe: log 250 m, +silog+grad, camera", "pretrain": "outdoor", "use_roi_mask": False,
          "temporal_frames": 0, "recipe": "new", "camera": True},
    "l": {"label": "new recipe without the camera", "pretrain": "outdoor", "use_roi_mask": False,
          "temporal_frames": 0, "recipe": "new"},
}
#: Recipes of the pre-trained arms (an arm's ``recipe``, default ``"default"``): the pre-training depth
#: encoding and, per phase, the generator's loss terms (config ``losses``).  ``old``: the thesis'
#: pix2pix as the experiment ran it before issue 23 (linear to 20 m, L1 + GAN).  ``default``: the
#: experiment's default since then, log depth over 0.3-250 m (CCTV people are at 5-60 m, the ROI
#: reaches 200 m), L1 + GAN.  ``new``: that encoding with the geometric losses added in both phases.
#: An arm's ``camera`` (default False) makes both phases camera-aware (:mod:`training.camera`).
#: Fine-tuning always uses the real data's linear encoding (10 m for NYU), reached with
#: ``--remap-output auto`` (an exact output map for log -> linear).
RECIPES: dict[str, dict[str, Any]] = {
    "old": {"encoding": {"depth_encoding": "linear", "max_depth": 20.0},
            "pretrain_losses": "l1+gan", "finetune_losses": "l1+gan"},
    "default": {"encoding": {"depth_encoding": "log", "min_depth": 0.3, "max_depth": 250.0},
                "pretrain_losses": "l1+gan", "finetune_losses": "l1+gan"},
    "new": {"encoding": {"depth_encoding": "log", "min_depth": 0.3, "max_depth": 250.0},
            "pretrain_losses": "l1+gan+silog+grad", "finetune_losses": "l1+gan+silog+grad"},
}
#: One change at a time: arm -> (the arms it is compared with, the first one finished is used; the
#: change).  Compared like the arms against (a): paired, on the same images.  (b) stands in for (g)
#: anny people and (i) the cctv camera when those are not run: right when ``--synthetic`` is the
#: same render as the ablation's, with anny people and the cctv camera (synthgen's defaults).
CONTRASTS: dict[str, tuple[Any, ...]] = {
    "c": (("b",), "the ROI gate"),
    "d": (("b",), "the temporal generator"),
    "e": (("b",), "indoor-preset data instead of the mix"),
    "f": (("g", "b"), "primitive instead of anny people"),
    "h": (("i", "b"), "the clean pinhole instead of the cctv camera"),
    "j": (("b",), "the old encoding (linear 20 m) instead of log 0.3-250 m"),
    "l": (("b",), "the silog + gradient-matching losses"),
    "k": (("l",), "the canonical camera"),
    # not one change: the recipes compared whole (a key other than an arm names the arm third)
    "k-j": (("j",), "the new recipe against the old one, on the same data", "k"),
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
    # <= 60 min of pre-training per arm and seed on the 2-core CPU, for the >= 10,000-view set of issue 22:
    # the cpu128 model (as medium), 3 x 3600 samples (2700 steps at batch 4, about one pass over 10,000
    # views).  benchmarks/pretrain_budget.py measured 0.46-1.20 s per step (arm k, 640 x 480 frames, data
    # loading 6-8 %) on the shared 2-core CPU: 21-54 min (docs/training.md, "Budgets").  Fine-tuning as medium
    "large": {"model": {"size": 128, "ngf": 32, "ndf": 32, "n_layers_d": 3, "dropout": 0.0, "lr_g": 1e-3,
                        "device": "cpu"},
              "temporal_frames": 2,
              "pretrain": {"batch_size": 4, "samples_per_epoch": 3600, "n_epochs": 2, "n_epochs_decay": 1},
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

#: The pre-training encoding of each recipe and data key (:data:`RECIPES`; the indoor preset
#: shares it, so (e) against (b) changes the data only).  Fine-tuning uses the real data's
#: default (linear, 10 m for NYU).
PRETRAIN_ENCODING = {name: r["encoding"] for name, r in RECIPES.items()}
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
EVAL_VERSION = 3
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
    #: ``--people-v1``: ``{name: PeopleFile}`` and their resolved paths (:mod:`training.experiment.people_v1`).
    people_v1: dict[str, Any] = field(default_factory=dict)
    people_v1_paths: dict[str, str] = field(default_factory=dict)
    resume: bool = False
    reevaluate: bool = False
    #: ``--no-train`` (with ``--resume``): train nothing; evaluate and aggregate the runs trained earlier.
    no_train: bool = False
    n_bootstrap: int = N_BOOTSTRAP
    #: ``--views N``: ``{"n": N, "groups": {data key: builds (or sequences) used}}``; None: every view.
    views: dict[str, Any] | None = None
    #: ``--hold-out-preset NAME``: ``{"preset": NAME, "removed": {data key: frames left out}}``; None: none.
    hold_out: dict[str, Any] | None = None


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
            "synthetic": plan.synth_paths, "pretrain_encoding": PRETRAIN_ENCODING, "recipes": RECIPES,
            "views": None if plan.views is None else plan.views["n"],
            "hold_out_preset": None if plan.hold_out is None else plan.hold_out["preset"]}


def _seeds(args: argparse.Namespace) -> list[int]:
    """``--seeds N --first-seed K``: the seeds ``K .. K+N-1``; :class:`UsageError` on bad values."""
    if args.seeds < 1:
        raise UsageError(f"--seeds {args.seeds}: must be >= 1 (>= 3 for a spread)")
    first = getattr(args, "first_seed", 0)
    if first < 0:
        raise UsageError(f"--first-seed {first}: must be >= 0")
    return list(range(first, first + args.seeds))


def plan_from_args(args: argparse.Namespace) -> Plan:
    """Check the arguments and open every data source; :class:`UsageError` on bad input."""
    from ..data.overlap import check_no_overlap
    from ..data.registry import detect_kind, has_split, open_source
    from ..data.synthgen import MixSource, SynthgenSource

    if args.budget not in BUDGETS:
        raise UsageError(f"--budget {args.budget!r}: must be one of {', '.join(BUDGETS)}")
    seeds = _seeds(args)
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
    no_train = bool(getattr(args, "no_train", False))
    out = Path(args.out)
    if no_train and not (resume and (out / "experiment.json").is_file()):
        raise UsageError(f"--no-train: needs --resume and an experiment folder as --out ({out})")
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
    # the people test first: given the --synthetic dataset itself, pre-training keeps its train builds,
    # and --views then subsamples those
    people_test = _people_test(getattr(args, "people_test", None), synth, synth_paths)
    hold_out = _hold_out(synth, getattr(args, "hold_out_preset", None))
    views = _subsample(synth, getattr(args, "views", None))
    kind = args.real_kind if args.real_kind != "auto" else detect_kind(args.real)
    if kind == "synthgen":
        raise UsageError(f"--real {args.real}: is a synthgen dataset; real RGB-D data is expected")
    if has_split(kind):
        train_src = open_source(args.real, kind, "train")
    else:
        train_src = open_source(args.real, kind, depth_format=args.depth_format)
    if args.real_test is not None:
        tkind = detect_kind(args.real_test)
        if tkind == "synthgen":
            raise UsageError(f"--real-test {args.real_test}: is a synthgen dataset; real RGB-D data is expected")
        test_src = (open_source(args.real_test, tkind, "test") if has_split(tkind) and tkind != "nyu-mini"
                    else open_source(args.real_test, tkind, "all") if tkind == "nyu-mini"
                    else open_source(args.real_test, tkind, depth_format=args.depth_format))
    elif has_split(kind):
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
        zero_shot[name] = open_source(p, zkind, "all" if has_split(zkind) else None,
                                      depth_format=args.depth_format)
        zero_shot_paths[name] = str(Path(p).resolve())
        check_no_overlap(train_src, zero_shot[name], "fine-tuning")
    people_v1, people_v1_paths = open_people_v1(list(getattr(args, "people_v1", None) or []))
    argv = getattr(args, "argv", None) or sys.argv
    plan = Plan(out=out, budget=args.budget, seeds=seeds, arms=arms, skipped=skipped,
                synthetic=Path(synthetic[0]) if synthetic else None, synthetic_indoor=None if args.synthetic_indoor is None else
                Path(args.synthetic_indoor), real=Path(args.real), real_kind=kind, real_train=train_src,
                real_test=test_src, synth_sources=synth, eigen_crop=bool(args.eigen_crop), device=args.device,
                command=" ".join(shlex.quote(a) for a in argv), synth_paths=synth_paths,
                real_test_path=None if args.real_test is None else Path(args.real_test),
                real_max_depth=float(getattr(train_src, "default_max_depth", REAL_MAX_DEPTH)),
                zero_shot=zero_shot, zero_shot_paths=zero_shot_paths, people_test=people_test,
                people_test_path=None if people_test is None else Path(args.people_test),
                people_limit=people_limit, people_v1=people_v1, people_v1_paths=people_v1_paths, resume=resume,
                reevaluate=bool(getattr(args, "reevaluate", False)), no_train=no_train,
                n_bootstrap=int(n_boot), views=views, hold_out=hold_out)
    if resume and (out / "experiment.json").is_file():
        _check_resume(plan)
    return plan


def _people_test(path: str | None, synth: dict[str, Any], synth_paths: dict[str, list[str]]) -> Any:
    """The ``--people-test`` source (None without it).  The one ``--synthetic`` dataset given again
    is split by scene build: its test builds here, its train builds (replacing it in ``synth``) for
    pre-training; a split by view would leak the scene.  A dataset inside a pre-training mix is refused."""
    from ..data.synthgen import SynthgenSource

    if path is None:
        return None
    shared = [key for key, paths in synth_paths.items() if str(Path(path).resolve()) in paths]
    if not shared:
        return SynthgenSource(path)
    if len(synth_paths[shared[0]]) > 1:
        raise UsageError(f"--people-test {path}: is also part of the pre-training mix ({shared[0]}); "
                         f"it must be held out")
    synth[shared[0]] = SynthgenSource(path, "train")
    return SynthgenSource(path, "test")


def open_people_v1(paths: list[str]) -> tuple[dict[str, Any], dict[str, str]]:
    """``({name: PeopleFile}, {name: resolved path})`` of ``--people-v1`` paths; :class:`UsageError` when bad."""
    from synthgen.dataset.people_v1 import is_people_file, load_people

    files: dict[str, Any] = {}
    where: dict[str, str] = {}
    for p in paths:
        if not Path(p).exists():
            raise UsageError(f"--people-v1 {p}: no such file or directory")
        if not is_people_file(p):
            raise UsageError(f"--people-v1 {p}: not a people-v1 file (or a folder with a people-v1 people.json)")
        people = load_people(p)
        base = Path(p).resolve()
        name = _zero_shot_name(str(base.parent if base.is_file() else base), files)
        files[name], where[name] = people, str(Path(people.path).resolve())
    return files, where


def _hold_out(synth: dict[str, Any], preset: str | None) -> dict[str, Any] | None:
    """``--hold-out-preset NAME``: the builds of that preset left out of every pre-training source, in place.

    So a held-out crowd of that preset (``--people-test``) shows a site the model never saw.
    A source without the preset is kept whole; :class:`UsageError` when no source has it, or
    when it is all a source holds.
    """
    from ..data.subset import without_preset

    if preset is None:
        return None
    removed: dict[str, int] = {}
    seen: set[str] = set()
    for key in list(synth):
        source = synth[key]
        presets = [source.preset(i) for i in range(len(source))]
        seen.update(p for p in presets if p is not None)
        n = presets.count(preset)
        if n == 0:
            continue
        if n == len(presets):
            raise UsageError(f"--hold-out-preset {preset}: every frame of the {key} pre-training set is "
                             f"{preset}; nothing would be left to pre-train on")
        synth[key] = without_preset(source, preset)
        removed[key] = n
    if not removed:
        raise UsageError(f"--hold-out-preset {preset}: no pre-training frame uses it "
                         f"(presets there: {', '.join(sorted(seen)) or 'none recorded'})")
    return {"preset": preset, "removed": removed}


def _subsample(synth: dict[str, Any], n_views: int | None) -> dict[str, Any] | None:
    """``--views N``: every pre-training source cut to N views by whole builds, in place (seeded)."""
    from ..data.subset import subsample_views

    if n_views is None:
        return None
    groups: dict[str, int] = {}
    for key in list(synth):
        synth[key] = subsample_views(synth[key], n_views)
        groups[key] = synth[key].n_groups
    return {"n": int(n_views), "groups": groups}


def _check_resume(plan: Plan) -> None:
    """:class:`UsageError` when the training settings differ from the folder's ``experiment.json``."""
    try:
        saved = json.loads((plan.out / "experiment.json").read_text())["training"]
    except (OSError, ValueError, KeyError) as exc:
        raise UsageError(f"--resume: {plan.out / 'experiment.json'} is not readable ({exc})") from None
    now = json.loads(json.dumps(training_settings(plan)))
    for key in ("budget", "budget_settings", "real", "real_kind", "real_train_n", "real_max_depth",
                "pretrain_encoding", "recipes", "views", "hold_out_preset"):
        if saved.get(key) != now.get(key):
            raise UsageError(f"--resume: {key} differs from the finished runs in {plan.out} "
                             f"({saved.get(key)!r} there, {now.get(key)!r} now)")
    for key, paths in now["synthetic"].items():
        if key in saved.get("synthetic", {}) and saved["synthetic"][key] != paths:
            raise UsageError(f"--resume: the {key} pre-training data differs from the finished runs "
                             f"({', '.join(saved['synthetic'][key])} there)")


def _fmt_s(seconds: float) -> str:
    return f"{seconds:.0f} s" if seconds < 120 else f"{seconds / 60:.1f} min"
