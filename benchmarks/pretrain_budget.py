"""Seconds per pre-training step of an experiment arm, and the data-loading share, with the real loop.

Runs :func:`training.train.train` for ``--steps`` steps with the pre-training config
of ``--arm`` under ``--budget`` (:func:`training.experiment.run.arm_configs`; one
epoch of ``steps x batch`` samples instead of the budget's schedule), on ``--data``
or a temporary fake synthgen dataset of ``--frames`` frames at ``--resolution``
written with the format writers (RGB PNG, depth EXR, ROI PNG, meta with K).  Prints:

* the median and mean wall time per step after ``--warmup`` steps (data loading,
  forward, D and G steps, logging: everything the loop does per step);
* the data-loading share: time inside ``DepthDataset.__getitem__`` (read, resize,
  flip, canonical camera, encode) over the wall time of the same steps;
* the budget's pre-training steps and what they take at that rate.

Usage (docs/training.md, "Budgets")::

    nice -n 10 python benchmarks/pretrain_budget.py --budget large --arm k --steps 40
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout without installing


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--budget", default="large")
    p.add_argument("--arm", default="k", help="an arm with pre-training (default k: the new recipe, camera-aware)")
    p.add_argument("--data", default=None, help="synthgen dataset (default: a temporary fake one)")
    p.add_argument("--frames", type=int, default=48, help="frames of the temporary dataset")
    p.add_argument("--resolution", default="640x480", help="WxH of the temporary dataset")
    p.add_argument("--steps", type=int, default=40, help="training steps")
    p.add_argument("--warmup", type=int, default=5, help="first steps left out of the statistics")
    p.add_argument("--threads", type=int, default=None, help="torch CPU threads (default: torch's choice)")
    args = p.parse_args(argv)

    import torch

    if args.threads:
        torch.set_num_threads(args.threads)

    from training import train as train_module
    from training.data.dataset import DepthDataset
    from training.data.synthgen import SynthgenSource
    from training.experiment.plan import BUDGETS
    from training.experiment.run import arm_configs
    from training.testing import write_fake_dataset

    loading: list[float] = []

    class TimedDataset(DepthDataset):
        def __getitem__(self, item):  # type: ignore[override]
            t0 = time.perf_counter()
            try:
                return super().__getitem__(item)
            finally:
                loading.append(time.perf_counter() - t0)

    tmp = None
    if args.data is None:
        w, h = (int(v) for v in args.resolution.lower().split("x"))
        tmp = tempfile.TemporaryDirectory(prefix="synthgen-bench-")
        data = write_fake_dataset(Path(tmp.name) / "data", n_frames=args.frames, height=h, width=w,
                                  n_sequences=4, roi_max_depth=250.0)
    else:
        data = Path(args.data)
    pre, _ = arm_configs(args.budget, args.arm, 0)
    if pre is None:
        raise SystemExit(f"arm {args.arm} has no pre-training")
    batch = pre.batch_size
    cfg = pre.replace(samples_per_epoch=args.steps * batch, n_epochs=1, n_epochs_decay=0, n_grid_samples=1)
    marks: list[float] = []
    per_step_loading: list[float] = []

    def on_step(step: int, model) -> None:
        marks.append(time.perf_counter())
        per_step_loading.append(sum(loading))
        loading.clear()

    train_module.DepthDataset = TimedDataset  # the loop's datasets, timed
    try:
        src = SynthgenSource(data)
        h0, w0 = src.load(0).depth.shape
        with tempfile.TemporaryDirectory(prefix="synthgen-bench-run-") as run:
            t0 = time.perf_counter()
            train_module.train(cfg, src, Path(run) / "run", progress=False, on_step=on_step)
            total = time.perf_counter() - t0
    finally:
        train_module.DepthDataset = DepthDataset
        if tmp is not None:
            tmp.cleanup()
    steps = [b - a for a, b in zip(marks[args.warmup:], marks[args.warmup + 1:])]
    load = per_step_loading[args.warmup + 1:]
    step_s, mean_s = statistics.median(steps), statistics.fmean(steps)
    share = sum(load) / sum(steps)
    b = BUDGETS[args.budget]["pretrain"]
    n_steps = (b["n_epochs"] + b["n_epochs_decay"]) * -(-b["samples_per_epoch"] // b["batch_size"])
    print(f"torch {torch.__version__}, {torch.get_num_threads()} threads; data {len(src)} frames at {w0}x{h0}")
    print(f"arm {args.arm}, budget {args.budget}: size {cfg.size}, ngf {cfg.ngf}, ndf {cfg.ndf}, batch {batch}, "
          f"losses {cfg.losses}, encoding {cfg.depth_encoding} {cfg.min_depth:g}-{cfg.max_depth:g} m, "
          f"camera_aware {cfg.camera_aware}")
    print(f"{len(steps)} timed steps (after {args.warmup + 1}): median {step_s:.3f} s, mean {mean_s:.3f} s "
          f"(min {min(steps):.3f}, max {max(steps):.3f}); whole run {total:.1f} s")
    print(f"data loading: {share * 100:.1f} % of the step time "
          f"({statistics.fmean(load) / batch * 1000:.1f} ms per sample)")
    print(f"budget {args.budget} pre-training: {n_steps} steps -> {n_steps * mean_s / 60:.1f} min at the mean step "
          f"({n_steps * step_s / 60:.1f} min at the median)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
