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
j  the old recipe (the thesis' pix2pix as run before issue 23): linear depth to 20 m, L1 + GAN, no camera
k  the new recipe: log depth over 0.3-250 m, L1 + GAN + silog + gradient matching in both phases,
   camera-aware (the canonical camera, :mod:`training.camera`)
l  the new recipe without the camera

Arms b-i pre-train with the experiment's default encoding, log depth over 0.3-250 m
(:data:`training.experiment.plan.RECIPES`), and L1 + GAN.  ``--views N`` cuts every
pre-training set to N views by whole builds (sequences until the sets carry builds),
for the data-scaling curve: one experiment folder per size.

An arm whose data is not given is skipped with a note.  Every arm gets the same
fine-tuning budget (steps, batch, learning rate, schedule); the pre-trained arms
also share one pre-training budget.  All arms are evaluated on the same
held-out real images (NYU conventions: depth cap 10 m, min 1e-3 m, the gate fed
all ones as for a photo, optional Eigen crop, metrics per image at native
resolution), each in three alignments: ``none`` (metric), ``median`` (per-image
median scaling) and ``lsq`` (per-image least-squares scale and shift in
disparity, the MiDaS protocol; :func:`training.eval.metrics.align_prediction`).  The
pre-trained generators are also evaluated zero-shot (before fine-tuning), every
model on each ``--zero-shot`` set (e.g. outdoor_lidar) and on the held-out
synthgen crowd set ``--people-test`` (people-level errors, :mod:`training.eval.people`).

Statistics: per arm, mean ± sample s.d. over seeds (the seed spread) and a 95 %
percentile bootstrap interval over test images (per-image metrics averaged over
seeds, :data:`N_BOOTSTRAP` resamples, fixed rng); each arm against (a) on the same
images: the paired bootstrap of the per-image difference (averaged over the
seeds both have); a difference is *beyond the interval* when the paired 95 %
interval excludes 0.  The same paired comparison, one change at a time
(:data:`training.experiment.plan.CONTRASTS`): (c), (d), (e), (f) and (h) against (b) (or (g) / (i)
where run), fine-tuned and pre-trained generators alike.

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
import json
import shutil
import time
from pathlib import Path
from typing import Any

from synthgen.errors import UsageError

from .plan import (ALIGNS, ARMS, BUDGETS, EVAL_VERSION, PEOPLE_ALIGNS, REAL_MAX_DEPTH, RECIPES, Plan, _fmt_s,
                   plan_from_args, training_settings)
from .people_v1 import aggregate_people_v1, collect_people_v1, run_people_v1
from .report import aggregate, results_markdown, results_table, write_plots

# ----------------------------------------------------------------------------- configs

def arm_configs(budget: str, arm: str, seed: int, device: str | None = None,
                real_max_depth: float = REAL_MAX_DEPTH) -> tuple[Any, Any]:
    """``(pretrain_config or None, finetune_config)`` of one arm and seed.

    The pre-trained arms take their encoding and per-phase losses from their recipe
    (:data:`training.experiment.plan.RECIPES`); arm (a) trains pix2pix (L1 + GAN) from scratch.
    """
    from ..config import load_config

    b = BUDGETS[budget]
    spec = ARMS[arm]
    recipe = RECIPES[spec.get("recipe", "default")]
    k = b["temporal_frames"] if spec["temporal_frames"] is None else spec["temporal_frames"]
    common = dict(b["model"], use_roi_mask=spec["use_roi_mask"], temporal_frames=k, seed=seed, save_epoch_freq=0,
                  log_every=1, n_grid_samples=2, checkpoint_every=0, camera_aware=bool(spec.get("camera", False)))
    if device is not None:
        common["device"] = device
    pre = None
    if spec["pretrain"] is not None:
        pre = load_config("default", **common, **b["pretrain"], **recipe["encoding"],
                          losses=recipe["pretrain_losses"])
    ft = dict(b["finetune"])
    if spec["pretrain"] is None:
        ft["freeze_encoder_epochs"] = 0  # nothing to protect in a random encoder
    else:
        ft["losses"] = recipe["finetune_losses"]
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



def _eval(ckpt: Path, source: Any, eigen_crop: bool, device: str | None, max_depth: float = REAL_MAX_DEPTH,
          mask: str = "ones", people: bool = False, limit: int | None = None) -> dict[str, Any]:
    from ..eval.inference import Predictor, evaluate

    pred = Predictor(ckpt, device=device)
    return evaluate(pred, source, mask, eigen_crop=eigen_crop, min_depth=1e-3, max_depth=max_depth,
                    progress=False, align=list(ALIGNS), people=people,
                    people_align=list(PEOPLE_ALIGNS) if people else None, limit=limit)




def _phase_done(run_dir: Path) -> dict[str, Any] | None:
    """``done.json`` of a finished training phase (None when it is missing or its checkpoint is)."""
    from ..model.checkpoints import latest_checkpoint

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


def _train_phase(cfg: Any, source: Any, run_dir: Path, **kwargs: Any) -> dict[str, Any]:
    """Train one phase from scratch (an unfinished folder is deleted first); ``done.json`` last, atomically."""
    from synthgen.dataset.format import write_json

    from ..train import train

    if run_dir.exists():
        shutil.rmtree(run_dir)
    t0 = time.time()
    r = train(cfg, source, run_dir, progress=False, **kwargs)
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

    from ..model.checkpoints import latest_checkpoint
    from ..eval.metrics import json_safe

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
                ignore = {"device", "num_workers", "output_scale", "output_shift", "output_map_kind",
                          "output_map_min_depth", "output_map_max_depth"}
                saved = {k: v for k, v in done.get("config", {}).items() if k not in ignore}
                now = {k: v for k, v in json.loads(json.dumps(cfg.to_dict())).items() if k not in ignore}
                if saved != now:
                    diff = sorted(k for k in set(saved) | set(now) if saved.get(k) != now.get(k))
                    raise UsageError(f"--resume: {base / phase} was trained with another config "
                                     f"({', '.join(diff)} differ)")


def run_transfer(plan: Plan, log: Any = print) -> dict[str, Any]:
    """Train (or, with ``--resume``, skip finished runs) and evaluate every arm and seed; write the results."""
    from synthgen.dataset.format import write_json

    from ..eval.metrics import json_safe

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
            trained_earlier = _phase_done(base / "finetune") is not None and not pre_missing
            if plan.no_train and not trained_earlier:
                log(f"{tag}: not trained, skipped (--no-train)")
                done_n += 1
                continue
            if trained_earlier:
                log(f"{tag}: {'finished' if run_finished(base) else 'trained'} earlier, training skipped")
            else:
                if pre_missing:
                    if base.exists():
                        shutil.rmtree(base)  # everything after an unfinished pre-training depends on it
                    src = plan.synth_sources[spec["pretrain"]]
                    log(f"{tag}: pre-training on {spec['pretrain']} synthgen ({len(src)} frames)...")
                    d = _train_phase(pre_cfg, src, base / "pretrain")
                    log(f"    pre-trained in {_fmt_s(d['seconds'])} ({d['steps']} steps)")
                elif pre_cfg is not None:
                    log(f"{tag}: pre-training finished earlier, reused")
                if (base / "eval.json").exists():
                    (base / "eval.json").unlink()
                init = None if pre_cfg is None else base / "pretrain" / "checkpoints" / "latest.pt"
                log(f"{tag}: fine-tuning on real ({len(plan.real_train)} images)"
                    f"{' from the pre-trained generator' if init else ' from scratch'}...")
                d = _train_phase(ft_cfg, plan.real_train, base / "finetune", init_from=init,
                                 remap_output="auto")
                log(f"    fine-tuned in {_fmt_s(d['seconds'])} ({d['steps']} steps)")
                trained = True
            _run_evals(plan, arm, base, log)
            run_people_v1(plan, arm, base, log)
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
            rec["people_v1"] = collect_people_v1(plan, arm, base)
            pv1_s = sum(float(ev.get("elapsed_s") or 0.0) for ev in rec["people_v1"].values())
            rec["eval_s"] += pv1_s
            rec["total_s"] += pv1_s
            runs.setdefault(arm, {})[str(seed)] = rec
    return runs


def write_results(plan: Plan, summary: dict[str, Any], t_start: float, plots: bool) -> dict[str, Any]:
    """Aggregate the finished runs into ``results.json`` / ``results.md`` (and the plots)."""
    from synthgen.dataset.format import write_json, write_text

    from ..eval.metrics import json_safe

    runs = collect_runs(plan)
    results = aggregate(plan, runs, summary)
    results["people_v1"] = aggregate_people_v1(plan, runs)
    results["wall_time_s"] = time.time() - t_start
    write_json(plan.out / "results.json", json_safe(results))
    if plots and runs:
        write_plots(plan, runs)
    write_text(plan.out / "results.md", results_markdown(results))
    return json.loads(json.dumps(json_safe(results)))


# ----------------------------------------------------------------------------- CLI

def run_transfer_cli(args: argparse.Namespace) -> int:
    """``experiment transfer``: validate (nothing written on bad input), then run."""
    plan = plan_from_args(args)
    if args.threads is not None:
        import torch

        torch.set_num_threads(args.threads)
    run_transfer(plan, log=lambda msg: print(msg, flush=True))
    return 0
