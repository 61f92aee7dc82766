"""Seconds per training step and data-loading time per sample of the depth pix2pix model.

Measures, on the current machine:

* the median wall time of ``optimize_parameters()`` (D step + G step) at batch 1,
  256 x 256, ngf = ndf = 64 (the pix2pix defaults), over ``--steps`` steps after
  ``--warmup`` steps;
* the median time to produce one training sample from an on-disk synthgen
  dataset (read RGB PNG + depth EXR + ROI PNG, resize, flip, encode) -
  ``--data DIR``, or a temporary 640 x 480 fake dataset written with the format
  writers;
* the ratio loading / step, which must stay below 0.1 for ``num_workers = 0``
  to be fine (exit status 1 otherwise).

Usage::

    python benchmarks/train_step.py [--data DIR] [--steps 8] [--warmup 2] [--size 256] [--ngf 64]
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
    p.add_argument("--data", default=None, help="synthgen dataset (default: temporary 640x480 fake dataset)")
    p.add_argument("--steps", type=int, default=8, help="timed training steps")
    p.add_argument("--warmup", type=int, default=2, help="untimed warm-up steps")
    p.add_argument("--size", type=int, default=256)
    p.add_argument("--ngf", type=int, default=64)
    p.add_argument("--ndf", type=int, default=64)
    p.add_argument("--samples", type=int, default=24, help="timed sample loads")
    p.add_argument("--frames", type=int, default=8, help="frames of the temporary dataset")
    p.add_argument("--device", default="cpu", choices=("cpu", "cuda", "auto"))
    p.add_argument("--threads", type=int, default=None, help="torch CPU threads (default: torch's choice)")
    args = p.parse_args(argv)

    import torch

    if args.threads:
        torch.set_num_threads(args.threads)

    from training.config import load_config
    from training.data.dataset import DepthDataset, collate
    from training.data.synthgen import SynthgenSource
    from training.encoding import DepthEncoding
    from training.testing import write_fake_dataset
    from training.model.pix2pix import Pix2PixModel

    tmp = None
    if args.data is None:
        tmp = tempfile.TemporaryDirectory(prefix="synthgen-bench-")
        data = write_fake_dataset(Path(tmp.name) / "data", n_frames=args.frames, height=480, width=640)
    else:
        data = Path(args.data)
    try:
        src = SynthgenSource(data)
        cfg = load_config("default", size=args.size, ngf=args.ngf, ndf=args.ndf, batch_size=1, device=args.device)
        enc = DepthEncoding(cfg.depth_encoding, cfg.max_depth or src.roi_max_depth, cfg.min_depth)
        ds = DepthDataset(src, cfg.size, enc, cfg.resize_mode, cfg.flip_horizontal, cfg.flip_vertical,
                          augment=True, seed=0)
        h, w = src.load(0).depth.shape

        # --- data loading per sample (first pass over the files warms the page cache, as in training)
        for i in range(min(len(ds), 4)):
            ds[(0, i)]
        load_times = []
        for k in range(args.samples):
            t0 = time.perf_counter()
            ds[(1 + k // len(ds), k % len(ds))]
            load_times.append(time.perf_counter() - t0)
        load_s = statistics.median(load_times)

        # --- training step
        torch.manual_seed(0)
        model = Pix2PixModel(cfg, enc, is_train=True)
        model.train()
        batches = [collate([ds[(0, i % len(ds))]]) for i in range(args.warmup + args.steps)]
        step_times = []
        sync = torch.cuda.synchronize if model.device.type == "cuda" else (lambda: None)
        for k, batch in enumerate(batches):
            sync()
            t0 = time.perf_counter()
            model.set_input(batch)
            model.optimize_parameters()
            sync()
            if k >= args.warmup:
                step_times.append(time.perf_counter() - t0)
        step_s = statistics.median(step_times)
    finally:
        if tmp is not None:
            tmp.cleanup()

    ratio = load_s / step_s
    print(f"device: {model.device} ({torch.get_num_threads()} threads), torch {torch.__version__}")
    print(f"data: {'temporary fake dataset' if args.data is None else data} ({len(src)} frames, {w}x{h})")
    print(f"train step  (batch 1, {cfg.size}x{cfg.size}, ngf {cfg.ngf}, ndf {cfg.ndf}): "
          f"median {step_s:.3f} s over {len(step_times)} steps (min {min(step_times):.3f}, "
          f"max {max(step_times):.3f})")
    print(f"data loading per sample: median {load_s * 1000:.1f} ms over {len(load_times)} "
          f"(min {min(load_times) * 1000:.1f}, max {max(load_times) * 1000:.1f})")
    ok = ratio < 0.1
    print(f"loading / step = {ratio:.4f}  ({'OK' if ok else 'TOO SLOW'}: must be < 0.1)")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
