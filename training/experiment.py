"""``synthgen experiment transfer``: synthetic pre-training -> real fine-tuning, compared over seeds.

Arms (each run for every seed; the seed is the same for pre-training and
fine-tuning, and the same across arms):

a  real only: the generator trained from scratch on the real training images
b  outdoor synthgen pre-training (no ROI gate), then real fine-tuning
c  as b with the ROI attention gate (``use_roi_mask``) in pre-training and fine-tuning
d  as b with the temporal generator (``temporal_frames`` = k previous frames) in
   pre-training; on real data (no sequences) the frames are repeated, so
   fine-tuning and evaluation are single-frame
e  indoor-preset synthgen pre-training, then real fine-tuning (skipped with a
   note without ``--synthetic-indoor``)

Every arm gets the same fine-tuning budget (steps, batch, learning rate,
schedule); the pre-trained arms also share one pre-training budget.  All arms
are evaluated on the same held-out real images with the NYU conventions: depth
cap 10 m (min 1e-3 m), the gate fed all ones (``--mask ones``: a photo has no
ROI), optional Eigen crop, metrics at the images' native resolution.  The
pre-trained generators are also evaluated zero-shot (before fine-tuning).

Output (``--out RUN``)::

    RUN/results.md          the table (mean ± s.d. over seeds), settings, notes
    RUN/results.json        everything: settings, per-seed and per-image metrics, timings
    RUN/curves.png          training curves (ROI L1) per arm: pre-training and fine-tuning
    RUN/samples.png         held-out real images: RGB | GT | each arm's prediction (first seed)
    RUN/arms/X/seedN/...    the training runs (pretrain/, finetune/) and eval JSONs
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import shlex
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from synthgen.errors import UsageError

ARMS: dict[str, dict[str, Any]] = {
    "a": {"label": "real only (from scratch)", "pretrain": None, "use_roi_mask": False, "temporal_frames": 0},
    "b": {"label": "outdoor synth -> real", "pretrain": "outdoor", "use_roi_mask": False, "temporal_frames": 0},
    "c": {"label": "outdoor synth -> real, ROI gate", "pretrain": "outdoor", "use_roi_mask": True,
          "temporal_frames": 0},
    "d": {"label": "outdoor synth, temporal G -> real", "pretrain": "outdoor", "use_roi_mask": False,
          "temporal_frames": None},  # None: the budget's temporal_frames
    "e": {"label": "indoor synth -> real", "pretrain": "indoor", "use_roi_mask": False, "temporal_frames": 0},
}

#: Budgets.  ``model``: shared config fields; ``pretrain`` / ``finetune``: per-phase fields.
BUDGETS: dict[str, dict[str, Any]] = {
    # seconds: for tests only (meaningless numbers)
    "tiny": {"model": {"size": 32, "ngf": 4, "ndf": 4, "n_layers_d": 2, "dropout": 0.0, "lr_g": 2e-3,
                       "device": "cpu"},
             "temporal_frames": 1,
             "pretrain": {"batch_size": 2, "samples_per_epoch": 4, "n_epochs": 1, "n_epochs_decay": 0},
             "finetune": {"batch_size": 2, "samples_per_epoch": 4, "n_epochs": 1, "n_epochs_decay": 0,
                          "freeze_encoder_epochs": 0}},
    # < 90 min on the 2-core development CPU (128 px, ngf = ndf = 32): 200 pre-training steps
    # (batch 4) + 160 fine-tuning steps (batch 2) per arm and seed
    "small": {"model": {"size": 128, "ngf": 32, "ndf": 32, "n_layers_d": 3, "dropout": 0.0, "lr_g": 1e-3,
                        "device": "cpu"},
              "temporal_frames": 2,
              "pretrain": {"batch_size": 4, "samples_per_epoch": 200, "n_epochs": 3, "n_epochs_decay": 1},
              "finetune": {"batch_size": 2, "samples_per_epoch": 80, "n_epochs": 3, "n_epochs_decay": 1,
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
#: indoor: 10 m like NYU.  Fine-tuning uses 10 m; --remap-output affine carries 20 m -> 10 m over exactly.
PRETRAIN_MAX_DEPTH = {"outdoor": 20.0, "indoor": 10.0}
REAL_MAX_DEPTH = 10.0
TABLE_METRICS = ("abs_rel", "rmse", "rmse_log", "log10", "sq_rel", "silog", "delta1", "delta2", "delta3")
KEY_METRICS = ("abs_rel", "rmse", "delta1")


@dataclass
class Plan:
    """A validated experiment: everything checked before anything is written."""

    out: Path
    budget: str
    seeds: list[int]
    arms: list[str]
    skipped: dict[str, str]
    synthetic: Path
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


# ----------------------------------------------------------------------------- validation

def plan_from_args(args: argparse.Namespace) -> Plan:
    """Check the arguments and open every data source; :class:`UsageError` on bad input."""
    from .data import SynthgenSource
    from .realdata import detect_kind, open_source

    if args.budget not in BUDGETS:
        raise UsageError(f"--budget {args.budget!r}: must be one of {', '.join(BUDGETS)}")
    if args.seeds < 1:
        raise UsageError(f"--seeds {args.seeds}: must be >= 1 (>= 2 for a spread)")
    arms = list(dict.fromkeys(args.arms))
    bad = [a for a in arms if a not in ARMS]
    if bad or not arms:
        raise UsageError(f"--arms {args.arms!r}: letters from {''.join(ARMS)}")
    out = Path(args.out)
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise UsageError(f"--out {out}: already exists and is not an empty folder (choose a new one)")
    for name in ("synthetic", "synthetic_indoor", "real", "real_test"):
        p = getattr(args, name, None)
        if p is not None and not Path(p).exists():
            raise UsageError(f"--{name.replace('_', '-')} {p}: no such file or directory")
    synth = {"outdoor": SynthgenSource(args.synthetic)}
    skipped: dict[str, str] = {}
    if args.synthetic_indoor is not None:
        synth["indoor"] = SynthgenSource(args.synthetic_indoor)
    elif "e" in arms:
        arms.remove("e")
        skipped["e"] = "no --synthetic-indoor given"
    kind = args.real_kind if args.real_kind != "auto" else detect_kind(args.real)
    if kind == "synthgen":
        raise UsageError(f"--real {args.real}: is a synthgen dataset; real RGB-D data is expected")
    if kind in ("nyu-mini", "nyu-mat"):
        if args.real_test is not None:
            raise UsageError(f"--real-test: {kind} data uses its own fixed split")
        train_src, test_src = open_source(args.real, kind, "train"), open_source(args.real, kind, "test")
    else:
        if args.real_test is None:
            raise UsageError("--real-test is needed for a pairs folder (the held-out real images)")
        train_src = open_source(args.real, kind, depth_format=args.depth_format)
        test_src = open_source(args.real_test, kind, depth_format=args.depth_format)
    if args.threads is not None and args.threads < 1:
        raise UsageError(f"--threads {args.threads}: must be >= 1")
    argv = getattr(args, "argv", None) or sys.argv
    return Plan(out=out, budget=args.budget, seeds=list(range(args.seeds)), arms=arms, skipped=skipped,
                synthetic=Path(args.synthetic), synthetic_indoor=None if args.synthetic_indoor is None else
                Path(args.synthetic_indoor), real=Path(args.real), real_kind=kind, real_train=train_src,
                real_test=test_src, synth_sources=synth, eigen_crop=bool(args.eigen_crop), device=args.device,
                command=" ".join(shlex.quote(a) for a in argv))


# ----------------------------------------------------------------------------- configs

def arm_configs(budget: str, arm: str, seed: int, device: str | None = None) -> tuple[Any, Any]:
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
    fine = load_config("default", **common, **ft, max_depth=REAL_MAX_DEPTH)
    return pre, fine


def budget_summary(budget: str, n_real_train: int, synth_sizes: dict[str, int]) -> dict[str, Any]:
    """Steps and images per phase (for the report)."""
    b = BUDGETS[budget]
    out = {"model": b["model"], "temporal_frames (arm d)": b["temporal_frames"]}
    for phase in ("pretrain", "finetune"):
        p = b[phase]
        n = p["samples_per_epoch"] or (n_real_train if phase == "finetune" else max(synth_sizes.values()))
        epochs = p["n_epochs"] + p["n_epochs_decay"]
        out[phase] = dict(p, epochs=epochs, steps=epochs * -(-n // p["batch_size"]), images_seen=epochs * n)
    return out


# ----------------------------------------------------------------------------- running

def _fmt_s(seconds: float) -> str:
    return f"{seconds:.0f} s" if seconds < 120 else f"{seconds / 60:.1f} min"


def _eval(ckpt: Path, source: Any, eigen_crop: bool, device: str | None) -> dict[str, Any]:
    from .inference import Predictor, evaluate

    pred = Predictor(ckpt, device=device)
    return evaluate(pred, source, "ones", eigen_crop=eigen_crop, min_depth=1e-3, max_depth=REAL_MAX_DEPTH,
                    progress=False)


def _predictions(ckpt: Path, source: Any, device: str | None, size: tuple[int, int]) -> list[np.ndarray]:
    import cv2

    from .inference import Predictor

    pred = Predictor(ckpt, device=device)
    out = []
    for i in range(len(source)):
        s = source.load(i)
        d = pred.predict(s.rgb, None)
        out.append(cv2.resize(d, size, interpolation=cv2.INTER_LINEAR))
    return out


def run_transfer(plan: Plan, log: Any = print) -> dict[str, Any]:
    """Train and evaluate every arm and seed; write the results.  Returns ``results.json``'s content."""
    from synthgen.dataset.format import write_json, write_text

    from .metrics import json_safe
    from .train import train

    t_start = time.time()
    plan.out.mkdir(parents=True, exist_ok=True)
    summary = budget_summary(plan.budget, len(plan.real_train),
                             {k: len(v) for k, v in plan.synth_sources.items()})
    log(f"experiment transfer: budget {plan.budget}, arms {''.join(plan.arms)}, seeds {plan.seeds}, "
        f"real {plan.real_kind} {len(plan.real_train)} train / {len(plan.real_test)} test")
    for arm, why in plan.skipped.items():
        log(f"  arm {arm} ({ARMS[arm]['label']}): skipped - {why}")
    log(f"  pre-training {summary['pretrain']['steps']} steps, fine-tuning {summary['finetune']['steps']} steps "
        f"per arm and seed")
    runs: dict[str, dict[str, Any]] = {a: {} for a in plan.arms}
    n_total = len(plan.arms) * len(plan.seeds)
    done = 0
    for seed in plan.seeds:
        for arm in plan.arms:
            spec = ARMS[arm]
            base = plan.out / "arms" / arm / f"seed{seed}"
            pre_cfg, ft_cfg = arm_configs(plan.budget, arm, seed, plan.device)
            rec: dict[str, Any] = {"seed": seed}
            t0 = time.time()
            init = None
            if pre_cfg is not None:
                src = plan.synth_sources[spec["pretrain"]]
                log(f"[{done + 1}/{n_total}] arm {arm} seed {seed}: pre-training on {spec['pretrain']} "
                    f"synthgen ({len(src)} frames)...")
                r = train(pre_cfg, src.root, base / "pretrain", source=src, progress=False)
                init = r.checkpoint
                rec["pretrain_s"] = time.time() - t0
                rec["pretrain_steps"] = r.steps
                zs = _eval(init, plan.real_test, plan.eigen_crop, plan.device)
                write_json(base / "zeroshot.json", json_safe(zs))
                rec["zeroshot"] = zs["metrics"]
                log(f"    pre-trained in {_fmt_s(rec['pretrain_s'])} ({r.steps} steps); zero-shot on real test: "
                    f"abs_rel {zs['metrics']['abs_rel']:.3f}, rmse {zs['metrics']['rmse']:.3f} m")
            t1 = time.time()
            log(f"[{done + 1}/{n_total}] arm {arm} seed {seed}: fine-tuning on real ({len(plan.real_train)} images)"
                f"{' from the pre-trained generator' if init else ' from scratch'}...")
            r = train(ft_cfg, plan.real, base / "finetune", source=plan.real_train, progress=False,
                      init_from=init, remap_output="affine")
            rec["finetune_s"] = time.time() - t1
            rec["finetune_steps"] = r.steps
            ev = _eval(r.checkpoint, plan.real_test, plan.eigen_crop, plan.device)
            write_json(base / "eval.json", json_safe(ev))
            rec["metrics"], rec["per_image"] = ev["metrics"], ev["per_image"]
            rec["total_s"] = time.time() - t0
            runs[arm][str(seed)] = rec
            done += 1
            m = ev["metrics"]
            elapsed = time.time() - t_start
            log(f"    fine-tuned in {_fmt_s(rec['finetune_s'])} ({r.steps} steps): abs_rel {m['abs_rel']:.3f}, "
                f"rmse {m['rmse']:.3f} m, delta1 {m['delta1']:.3f}  [{done}/{n_total} done, "
                f"{_fmt_s(elapsed)} elapsed, ~{_fmt_s(elapsed / done * (n_total - done))} left]")
    results = aggregate(plan, runs, summary)
    results["wall_time_s"] = time.time() - t_start
    write_json(plan.out / "results.json", json_safe(results))
    write_plots(plan, runs)
    write_text(plan.out / "results.md", results_markdown(results))
    log(f"wrote {plan.out / 'results.md'}, results.json, curves.png, samples.png "
        f"({_fmt_s(results['wall_time_s'])} in all)")
    log(results_table(results))
    return results


# ----------------------------------------------------------------------------- aggregation

def _mean_sd(values: list[float]) -> tuple[float, float]:
    v = np.asarray([x for x in values if x is not None and np.isfinite(x)], dtype=np.float64)
    if v.size == 0:
        return float("nan"), float("nan")
    return float(v.mean()), float(v.std(ddof=1)) if v.size > 1 else 0.0


def aggregate(plan: Plan, runs: dict[str, dict[str, Any]], summary: dict[str, Any]) -> dict[str, Any]:
    """Mean and s.d. over seeds per arm, and which differences to arm a exceed the seed spread."""
    arms: dict[str, Any] = {}
    for arm, by_seed in runs.items():
        seeds = [by_seed[str(s)] for s in plan.seeds if str(s) in by_seed]
        entry: dict[str, Any] = {"label": ARMS[arm]["label"], "n_seeds": len(seeds), "mean": {}, "sd": {},
                                 "per_seed": {str(r["seed"]): r["metrics"] for r in seeds},
                                 "time_s": {k: float(np.mean([r.get(k, 0.0) for r in seeds]))
                                            for k in ("pretrain_s", "finetune_s", "total_s")}}
        for k in TABLE_METRICS:
            entry["mean"][k], entry["sd"][k] = _mean_sd([r["metrics"][k] for r in seeds])
        if ARMS[arm]["pretrain"] is not None:
            entry["zeroshot_mean"], entry["zeroshot_sd"] = {}, {}
            for k in TABLE_METRICS:
                entry["zeroshot_mean"][k], entry["zeroshot_sd"][k] = _mean_sd([r["zeroshot"][k] for r in seeds])
        entry["per_image"] = {str(r["seed"]): r["per_image"] for r in seeds}
        arms[arm] = entry
    comparisons: dict[str, Any] = {}
    if "a" in arms:
        ref = arms["a"]
        for arm, e in arms.items():
            if arm == "a":
                continue
            comparisons[arm] = {}
            for k in KEY_METRICS:
                diff = e["mean"][k] - ref["mean"][k]
                spread = e["sd"][k] + ref["sd"][k]
                better = diff > 0 if k.startswith("delta") else diff < 0
                within = not (abs(diff) > spread) or min(e["n_seeds"], ref["n_seeds"]) < 2
                comparisons[arm][k] = {"diff": diff, "spread": spread,
                                       "verdict": "within spread" if within else ("better" if better else "worse")}
    return {"experiment": "transfer", "budget": plan.budget, "budget_settings": summary, "seeds": plan.seeds,
            "arms_run": plan.arms, "skipped": plan.skipped, "command": plan.command,
            "data": {"synthetic": str(plan.synthetic), "synthetic_frames": len(plan.synth_sources["outdoor"]),
                     "synthetic_indoor": None if plan.synthetic_indoor is None else str(plan.synthetic_indoor),
                     "synthetic_indoor_frames": len(plan.synth_sources["indoor"]) if "indoor" in plan.synth_sources
                     else 0,
                     "real": str(plan.real), "real_kind": plan.real_kind,
                     "real_train": [plan.real_train.load(i).key for i in range(len(plan.real_train))]
                     if len(plan.real_train) <= 20 else len(plan.real_train),
                     "real_test": [plan.real_test.load(i).key for i in range(len(plan.real_test))]
                     if len(plan.real_test) <= 20 else len(plan.real_test)},
            "evaluation": {"mask": "ones", "min_depth": 1e-3, "max_depth": REAL_MAX_DEPTH,
                           "eigen_crop": plan.eigen_crop, "resolution": "native (prediction resized back)"},
            "pretrain_max_depth": PRETRAIN_MAX_DEPTH, "arms": arms, "comparisons_vs_a": comparisons}


def _cell(mean: float, sd: float, n: int, metric: str) -> str:
    digits = 3 if metric != "silog" else 2
    if not np.isfinite(mean):
        return "n/a"
    return f"{mean:.{digits}f} ± {sd:.{digits}f}" if n > 1 else f"{mean:.{digits}f}"


def results_table(results: dict[str, Any], zeroshot: bool = False) -> str:
    """Markdown table: one row per arm, mean ± s.d. over seeds for every metric."""
    heads = [f"{k} {'↑' if k.startswith('delta') else '↓'}" for k in TABLE_METRICS]
    lines = ["| arm | " + " | ".join(heads) + " |", "|---|" + "---|" * len(heads)]
    for arm, e in results["arms"].items():
        key_m, key_s = ("zeroshot_mean", "zeroshot_sd") if zeroshot else ("mean", "sd")
        if key_m not in e:
            continue
        cells = [_cell(e[key_m][k], e[key_s][k], e["n_seeds"], k) for k in TABLE_METRICS]
        lines.append(f"| ({arm}) {e['label']} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def results_markdown(results: dict[str, Any]) -> str:
    """The ``results.md`` report."""
    b = results["budget_settings"]
    ev = results["evaluation"]
    d = results["data"]
    n_seeds = len(results["seeds"])
    lines = [f"# Transfer experiment ({results['budget']} budget)", "",
             f"Command: `{results['command']}`", "",
             f"Wall time: {_fmt_s(results.get('wall_time_s', float('nan')))}.", "",
             f"Seeds: {', '.join(map(str, results['seeds']))} (the same seed for pre-training and fine-tuning, "
             f"and across arms). Cells are mean ± sample s.d. over the {n_seeds} seeds.", "",
             f"Held-out real images ({d['real_kind']}): {d['real_test']}; fine-tuning images: {d['real_train']}.",
             f"Metrics per image at native resolution, then averaged; gate input all ones (`--mask ones`), depth "
             f"cap {ev['max_depth']:g} m, min {ev['min_depth']:g} m, Eigen crop {'on' if ev['eigen_crop'] else 'off'}.",
             "", "## Fine-tuned on real", "", results_table(results), ""]
    if any("zeroshot_mean" in e for e in results["arms"].values()):
        lines += ["## Pre-trained only (zero-shot on the real test images, before fine-tuning)", "",
                  results_table(results, zeroshot=True), ""]
    comp = results.get("comparisons_vs_a") or {}
    if comp:
        lines += ["## Differences to arm (a)", "",
                  "A difference counts as *within spread* when |mean(x) - mean(a)| <= sd(x) + sd(a) "
                  "(with one seed every difference is reported as within spread).", "",
                  "| arm | " + " | ".join(KEY_METRICS) + " |", "|---|" + "---|" * len(KEY_METRICS)]
        for arm, c in comp.items():
            cells = [f"{c[k]['diff']:+.3f} ({c[k]['verdict']})" for k in KEY_METRICS]
            lines.append(f"| ({arm}) | " + " | ".join(cells) + " |")
        lines.append("")
    if results["skipped"]:
        lines += ["## Skipped", ""] + [f"* ({a}) {ARMS[a]['label']}: {why}" for a, why in results["skipped"].items()]
        lines.append("")
    lines += ["## Budget", "",
              f"* model: {json.dumps(b['model'])}; temporal arm (d): k = {b['temporal_frames (arm d)']} previous frames",
              f"* pre-training: {b['pretrain']['steps']} steps (batch {b['pretrain']['batch_size']}, "
              f"{b['pretrain']['epochs']} epochs of {b['pretrain']['samples_per_epoch']} samples), encoding "
              f"max depth {results['pretrain_max_depth']}",
              f"* fine-tuning: {b['finetune']['steps']} steps (batch {b['finetune']['batch_size']}, "
              f"{b['finetune']['epochs']} epochs of {b['finetune']['samples_per_epoch']} samples), max depth "
              f"{REAL_MAX_DEPTH:g} m, encoder frozen for the first {b['finetune']['freeze_encoder_epochs']} "
              f"epoch(s) in the pre-trained arms, new optimizers, discriminator re-initialised, "
              f"output remap `affine`",
              "", "Mean wall time per arm and seed:", "",
              "| arm | pre-training | fine-tuning |", "|---|---|---|"]
    for arm, e in results["arms"].items():
        t = e["time_s"]
        lines.append(f"| ({arm}) | {_fmt_s(t['pretrain_s']) if t['pretrain_s'] else '-'} | "
                     f"{_fmt_s(t['finetune_s'])} |")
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
    """``curves.png`` (ROI L1 per arm, mean over seeds) and ``samples.png`` (first seed's predictions)."""
    from synthgen.dataset.format import write_png

    from .viz import colourize_depth, make_grid, save_figure

    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(1, 2, figsize=(11, 4))
        for arm in plan.arms:
            for ax, phase in zip(axes, ("pretrain", "finetune")):
                curves = [_read_l1(plan.out / "arms" / arm / f"seed{s}" / phase / "losses.csv") for s in plan.seeds]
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
    seed = plan.seeds[0]
    preds = {arm: _predictions(plan.out / "arms" / arm / f"seed{seed}" / "finetune" / "checkpoints" / "latest.pt",
                               plan.real_test, plan.device, (w, h)) for arm in plan.arms}
    rows = []
    for i in range(len(plan.real_test)):
        s = plan.real_test.load(i)
        rgb = cv2.resize(s.rgb, (w, h), interpolation=cv2.INTER_AREA)
        gt = cv2.resize(np.where(s.valid, s.depth, np.nan).astype(np.float32), (w, h),
                        interpolation=cv2.INTER_NEAREST_EXACT)
        rows.append([rgb, colourize_depth(gt, REAL_MAX_DEPTH, np.isfinite(gt))] +
                    [colourize_depth(preds[a][i], REAL_MAX_DEPTH) for a in plan.arms])
    labels = ["RGB", "GT"] + [f"({a})" for a in plan.arms]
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
