"""The training loop: deterministic, resumable, with CSV/PNG logs and sample grids.

Run folder layout::

    RUN/losses.csv                    epoch, step, losses, learning rates (one row per log_every steps)
    RUN/losses.png                    loss curves (redrawn every epoch)
    RUN/samples/epoch_NNNN.png        RGB | GT depth | predicted depth | ROI, one row per sample frame
    RUN/checkpoints/latest.pt         full state, written atomically (training.model.checkpoints)
    RUN/checkpoints/epoch_NNNN.pt     every save_epoch_freq epochs
    RUN/config.json                   the resolved config and depth encoding

Exact resume: the checkpoint holds the weights, the optimizer and scheduler
states, the loop position (epoch, batch within it, global step) and the RNG
states of python, numpy and torch.  The data order of an epoch is a pure
function of (seed, epoch) and the augmentation of a sample of (seed, epoch,
index), so a run resumed from any checkpoint replays exactly the steps an
uninterrupted run would take, and ends with identical weights (on CPU).
"""

from __future__ import annotations

import csv
import io
import os
import random
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, Callable

import numpy as np
import torch
from torch.utils.data import DataLoader

from synthgen.dataset.format import write_json, write_png, write_text
from synthgen.errors import UsageError

from .config import TrainConfig
from .data.dataset import DepthDataset, collate, epoch_batches
from .data.sample import SampleSource
from .encoding import DepthEncoding
from .eval.metrics import json_safe
from .model.checkpoints import checkpoint_config, latest_checkpoint, read_checkpoint
from .model.finetune import finetune_config, load_pretrained
from .model.pix2pix import Pix2PixModel
from .viz import colourize_depth, make_grid, mask_to_rgb, plot_losses

#: Fields that may differ between a checkpoint's config and a resumed run (they
#: change neither the model nor the data stream; ``n_epochs*`` extend or shorten training).
RESUMABLE_FIELDS = frozenset({"n_epochs", "n_epochs_decay", "checkpoint_every", "save_epoch_freq",
                              "num_workers", "log_every", "n_grid_samples", "device"})
#: Fields a resumed run always takes from the checkpoint (set by fine-tuning, not by the user).
CHECKPOINT_FIELDS = frozenset({"output_scale", "output_shift", "output_map_kind", "output_map_min_depth",
                               "output_map_max_depth"})

CSV_COLUMNS = ["epoch", "step", "G_GAN", "G_L1", "D_real", "D_fake", "lr_G", "lr_D"]


def csv_columns(loss_names: list[str]) -> list[str]:
    """:data:`CSV_COLUMNS`, with the further loss columns of a model (``G_silog``, ``G_grad``) before the rates."""
    extra = [n for n in loss_names if n not in CSV_COLUMNS]
    return CSV_COLUMNS[:6] + extra + CSV_COLUMNS[6:]


@dataclass
class TrainResult:
    """What :func:`train` did.

    Attributes
    ----------
    run_dir : Path
    checkpoint : Path
        ``RUN/checkpoints/latest.pt``.
    epochs : int
        Completed epochs.
    steps : int
        Global optimisation steps.
    losses : dict
        Losses of the last step.
    """

    run_dir: Path
    checkpoint: Path
    epochs: int
    steps: int
    losses: dict[str, float]


# ----------------------------------------------------------------------------- RNG state

def get_rng_state() -> dict[str, Any]:
    """python / numpy / torch (and CUDA) global RNG states, as checkpoint-safe plain types."""
    np_state = np.random.get_state()
    state = {"python": random.getstate(),
             "numpy": [np_state[0], np_state[1].tolist(), int(np_state[2]), int(np_state[3]), float(np_state[4])],
             "torch": torch.get_rng_state()}
    if torch.cuda.is_available():
        state["cuda"] = torch.cuda.get_rng_state_all()
    return state


def set_rng_state(state: dict[str, Any]) -> None:
    """Inverse of :func:`get_rng_state`."""
    v, internal, gauss = state["python"]
    random.setstate((v, tuple(internal), gauss))
    name, keys, pos, has_gauss, cached = state["numpy"]
    np.random.set_state((name, np.asarray(keys, dtype=np.uint32), pos, has_gauss, cached))
    torch.set_rng_state(state["torch"])
    if "cuda" in state and torch.cuda.is_available():
        torch.cuda.set_rng_state_all(state["cuda"])


def seed_everything(seed: int) -> None:
    """Seed python, numpy and torch."""
    random.seed(seed)
    np.random.seed(seed % 2 ** 32)
    torch.manual_seed(seed)


# ----------------------------------------------------------------------------- logging

def _reset_csv(path: Path, keep_until_step: int | None, columns: list[str] = CSV_COLUMNS) -> None:
    """Start ``losses.csv`` (header only) or, on resume, drop rows logged after the checkpoint."""
    rows: list[dict[str, str]] = []
    if keep_until_step is not None and path.is_file():
        with open(path, newline="") as f:
            rows = [r for r in csv.DictReader(f) if int(r["step"]) <= keep_until_step]
    buf = io.StringIO()
    w = csv.DictWriter(buf, columns, lineterminator="\n")
    w.writeheader()
    w.writerows(rows)
    write_text(path, buf.getvalue())


def _append_csv(path: Path, row: dict[str, Any], columns: list[str] = CSV_COLUMNS) -> None:
    with open(path, "a", newline="") as f:
        csv.DictWriter(f, columns, lineterminator="\n").writerow(
            {k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in row.items()})


def sample_grid(model: Pix2PixModel, dataset: DepthDataset, indices: list[int]) -> np.ndarray:
    """(H, W, 3) uint8 grid, one row per index: RGB | GT depth | predicted depth | ROI mask.

    Uses G in eval mode and no random numbers, so it does not perturb training.
    """
    rows = []
    enc = model.encoding
    for i in indices:
        item = dataset[i]
        pred = model.predict_encoded(item.get("rgb_in", item["rgb"])[None], item["mask"][None])[0, 0]
        pred = pred.float().cpu().numpy()
        rgb = ((item["rgb"].numpy().transpose(1, 2, 0) + 1.0) * 127.5).round().clip(0, 255).astype(np.uint8)
        mask = item["mask"][0].numpy() > 0.5
        rows.append([rgb, colourize_depth(item["depth_m"][0].numpy(), enc.max_depth, mask),
                     colourize_depth(enc.decode(pred), enc.max_depth), mask_to_rgb(mask)])
    return make_grid(rows)


# ----------------------------------------------------------------------------- train

@dataclass
class _Start:
    """Where a run starts: the config and encoding it trains with, and the states it loads."""

    cfg: TrainConfig
    encoding: DepthEncoding
    ckpt: dict[str, Any] | None = None        # resume: this run's own checkpoint
    pretrained: dict[str, Any] | None = None  # fine-tune: the --init-from checkpoint
    init_info: dict[str, Any] | None = None   # fine-tune: what was carried over (recorded)


def _resume_start(cfg: TrainConfig, ckpt_path: Path, source: SampleSource) -> _Start:
    """The start of a resumed run: its checkpoint, checked against ``cfg``."""
    if not ckpt_path.is_file():
        raise UsageError(f"--resume: {ckpt_path} does not exist (nothing to resume)")
    ckpt = read_checkpoint(ckpt_path)
    saved = checkpoint_config(ckpt, ckpt_path)
    diff = [f.name for f in fields(TrainConfig)
            if f.name not in RESUMABLE_FIELDS | CHECKPOINT_FIELDS and getattr(saved, f.name) != getattr(cfg, f.name)]
    if diff:
        raise UsageError(f"--resume: config differs from the checkpoint in {', '.join(diff)} "
                         f"(only {', '.join(sorted(RESUMABLE_FIELDS))} may change)")
    cfg = cfg.replace(**{k: getattr(saved, k) for k in CHECKPOINT_FIELDS})
    if int(ckpt.get("n_samples", len(source))) != len(source):
        print(f"warning: the dataset now has {len(source)} frames, the checkpoint saw "
              f"{ckpt['n_samples']}: the data order differs from an uninterrupted run")
    return _Start(cfg, DepthEncoding.from_dict(ckpt["encoding"]), ckpt=ckpt, init_info=ckpt.get("finetune"))


def _new_start(cfg: TrainConfig, out: Path, ckpt_path: Path, source: SampleSource,
               init_from: str | os.PathLike | None, init_discriminator: bool, remap_output: str) -> _Start:
    """The start of a new run (``out`` must not hold one), fine-tuned from ``init_from`` when given."""
    if ckpt_path.exists():
        raise UsageError(f"{out} already holds a run ({ckpt_path}); pass --resume to continue it "
                         f"or choose another --out")
    default_max = float(getattr(source, "default_max_depth", 10.0))
    try:
        encoding = DepthEncoding(cfg.depth_encoding, cfg.max_depth or default_max, cfg.min_depth)
    except ValueError as exc:
        raise UsageError(f"depth encoding: {exc}") from None
    if init_from is None:
        return _Start(cfg, encoding)
    pre = read_checkpoint(init_from)
    cfg, init_info = finetune_config(cfg, pre, encoding, remap_output, init_discriminator, str(init_from))
    return _Start(cfg, encoding, pretrained=pre, init_info=init_info)


class _Run:
    """One training run in progress: the model, its data and its position (epoch, batch, step)."""

    def __init__(self, start: _Start, source: SampleSource, out: Path, init_discriminator: bool) -> None:
        cfg = self.cfg = start.cfg
        self.source, self.out, self.init_info = source, out, start.init_info
        seed_everything(cfg.seed)
        self.model = Pix2PixModel(cfg, start.encoding, is_train=True)  # D (and G) initialised from the seed ...
        if start.pretrained is not None:  # ... then G (and D) overwritten by the pre-trained weights
            load_pretrained(self.model, start.pretrained, init_discriminator)
        self.epoch, self.batch_pos, self.step = 0, 0, 0
        if start.ckpt is not None:
            self.model.load_state_dict(start.ckpt)
            self.epoch, self.batch_pos, self.step = (int(start.ckpt[k]) for k in ("epoch", "batch", "step"))
            set_rng_state(start.ckpt["rng"])  # after building the model: its init draws from the RNG
        enc = self.encoding = start.encoding
        focal = cfg.canonical_focal_px if cfg.camera_aware else None  # canonical-camera targets
        self.train_ds = DepthDataset(source, cfg.size, enc, cfg.resize_mode, cfg.flip_horizontal, cfg.flip_vertical,
                                     augment=True, seed=cfg.seed, temporal_frames=cfg.temporal_frames,
                                     canonical_focal=focal)
        self.view_ds = DepthDataset(source, cfg.size, enc, cfg.resize_mode, augment=False,
                                    temporal_frames=cfg.temporal_frames, canonical_focal=focal)
        self.columns = csv_columns(self.model.loss_names)
        self.grid_idx = list(range(min(cfg.n_grid_samples, len(source))))
        self.n_batches = -(-(cfg.samples_per_epoch or len(source)) // cfg.batch_size)
        self.ckpt_path = latest_checkpoint(out)
        self.csv_path = out / "losses.csv"
        self.losses: dict[str, float] = {}

    def write_header(self, resume: bool) -> None:
        """The run folder, ``losses.csv`` (cut back to the checkpoint on resume) and ``config.json``."""
        out, source = self.out, self.source
        out.mkdir(parents=True, exist_ok=True)
        (out / "checkpoints").mkdir(exist_ok=True)
        (out / "samples").mkdir(exist_ok=True)
        _reset_csv(self.csv_path, self.step if resume else None, self.columns)
        write_json(out / "config.json", json_safe({"config": self.cfg.to_dict(), "encoding": self.encoding.to_dict(),
                                                   "data": str(Path(source.root).resolve()), "data_kind": source.kind,
                                                   "split": getattr(source, "split", None),
                                                   "n_samples": len(source), "finetune": self.init_info}))

    def checkpoint(self, path: Path) -> None:
        """The full state at the current position (atomically)."""
        extra = {"finetune": self.init_info} if self.init_info is not None else {}
        self.model.save(path, epoch=self.epoch, batch=self.batch_pos, step=self.step, rng=get_rng_state(),
                        n_samples=len(self.source), data=str(Path(self.source.root).resolve()), **extra)

    def run_epoch(self, bar: Any, on_step: Callable[[int, Pix2PixModel], None] | None) -> None:
        """The rest of the current epoch, then its samples, loss plot and checkpoints."""
        cfg, model = self.cfg, self.model
        model.set_encoder_trainable(self.epoch >= cfg.freeze_encoder_epochs)
        batches = epoch_batches(len(self.source), cfg.batch_size, cfg.seed, self.epoch, cfg.samples_per_epoch)
        # Own generator: DataLoader would otherwise draw its base seed from the
        # global torch RNG, and a mid-epoch resume would draw it once more.
        loader = DataLoader(self.train_ds, batch_sampler=batches[self.batch_pos:], collate_fn=collate,
                            num_workers=cfg.num_workers, generator=torch.Generator().manual_seed(cfg.seed))
        for batch in loader:
            model.set_input(batch)
            model.optimize_parameters()
            self.step += 1
            self.batch_pos += 1
            losses = self.losses = model.get_current_losses()
            if self.step % cfg.log_every == 0:
                _append_csv(self.csv_path, {"epoch": self.epoch + 1, "step": self.step, **losses,
                                            **model.learning_rates}, self.columns)
            bar.update(1)
            bar.set_postfix(epoch=self.epoch + 1, L1=f"{losses['G_L1']:.3f}", G=f"{losses['G_GAN']:.3f}",
                            D=f"{0.5 * (losses['D_real'] + losses['D_fake']):.3f}", refresh=False)
            if cfg.checkpoint_every and self.step % cfg.checkpoint_every == 0 and self.batch_pos < self.n_batches:
                self.checkpoint(self.ckpt_path)
            if on_step is not None:
                on_step(self.step, model)
        model.update_learning_rate()
        self.epoch, self.batch_pos = self.epoch + 1, 0
        write_png(self.out / "samples" / f"epoch_{self.epoch:04d}.png",
                  sample_grid(model, self.view_ds, self.grid_idx))
        plot_losses(self.csv_path, self.out / "losses.png")
        self.checkpoint(self.ckpt_path)
        if cfg.save_epoch_freq and (self.epoch % cfg.save_epoch_freq == 0 or self.epoch == cfg.total_epochs):
            self.checkpoint(self.out / "checkpoints" / f"epoch_{self.epoch:04d}.pt")


def train(cfg: TrainConfig, source: SampleSource, out: str | os.PathLike, *, resume: bool = False,
          on_step: Callable[[int, Pix2PixModel], None] | None = None, progress: bool = True,
          init_from: str | os.PathLike | None = None, init_discriminator: bool = False,
          remap_output: str = "affine") -> TrainResult:
    """Train (or continue training) a depth pix2pix model.

    Parameters
    ----------
    cfg : TrainConfig
        On ``resume`` it must equal the checkpoint's config except for
        :data:`RESUMABLE_FIELDS` (and :data:`CHECKPOINT_FIELDS`, taken from it).
    source : SampleSource
        The training data, opened (and so checked) before anything is written:
        :func:`training.data.registry.open_source` or a source class of
        :mod:`training.data`.  Its ``root``, ``kind`` and ``split`` are recorded
        in ``config.json`` (``root`` also in the checkpoints).
    out : path-like
        Run folder (created).  Without ``resume`` it must not already hold a run.
    resume : bool
        Continue from ``out/checkpoints/latest.pt`` exactly where it stopped.
    on_step : callable(step, model), optional
        Called after every step (and after any checkpoint of that step); tests
        use it to simulate an interruption.
    progress : bool
        Show a tqdm bar.
    init_from : path-like, optional
        Fine-tune: start the generator (and with ``init_discriminator`` the
        discriminator) from this checkpoint, with new optimizers and schedulers
        (see :mod:`training.model.finetune`).  Not with ``resume``.
    remap_output : {"affine", "keep"}
        How the checkpoint's depth encoding is carried over to this run's.

    Raises
    ------
    UsageError
        An existing run without ``resume``, a missing checkpoint with it, or a
        config incompatible with the checkpoint - all before writing.
    DataError
        A checkpoint (``resume``, ``init_from``) or data file that is corrupt or foreign.
    """
    from tqdm import tqdm

    out = Path(out)
    ckpt_path = latest_checkpoint(out)
    if resume and init_from is not None:
        raise UsageError("--init-from with --resume: a resumed run continues from its own checkpoint")
    start = (_resume_start(cfg, ckpt_path, source) if resume else
             _new_start(cfg, out, ckpt_path, source, init_from, init_discriminator, remap_output))
    run = _Run(start, source, out, init_discriminator)
    del start  # the checkpoints' tensors: not kept for the whole run
    cfg = run.cfg
    run.write_header(resume)
    total = cfg.total_epochs * run.n_batches
    bar = tqdm(total=total, initial=min(run.step, total), disable=not progress, desc="train", unit="step",
               dynamic_ncols=True)
    run.model.train()
    try:
        while run.epoch < cfg.total_epochs:
            run.run_epoch(bar, on_step)
    finally:
        bar.close()
    return TrainResult(out, ckpt_path, run.epoch, run.step, run.losses)
