"""Checkpoint files: where a run keeps them, writing (atomically), reading and peeking.

A checkpoint is a ``torch.save`` dict with ``format`` = :data:`CHECKPOINT_FORMAT`,
``version`` = :data:`CHECKPOINT_VERSION`, ``config`` (the :class:`TrainConfig` as
a dict), ``encoding``, ``netG`` and, for training, ``netD``, the optimizer and
scheduler states and the loop state (``epoch``, ``batch``, ``step``, ``rng``, ...).
It is read with ``weights_only=True``, so loading one runs no code.

Importing this module does not import torch; the functions that need it do.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from synthgen.errors import DataError, UsageError

from ..config import TrainConfig

CHECKPOINT_FORMAT = "synthgen-depth-pix2pix"
CHECKPOINT_VERSION = 1


def latest_checkpoint(run_dir: str | os.PathLike) -> Path:
    """``RUN/checkpoints/latest.pt``."""
    return Path(run_dir) / "checkpoints" / "latest.pt"


def save_checkpoint(state: dict[str, Any], path: str | os.PathLike) -> None:
    """``torch.save(state)`` atomically: a temporary file in the same folder, fsync, then rename.

    A crash mid-write leaves the previous file at ``path`` intact.
    """
    import torch

    from synthgen.dataset.format import atomic_write

    def write(tmp: str) -> None:
        with open(tmp, "wb") as f:
            torch.save(state, f)
            f.flush()
            os.fsync(f.fileno())

    atomic_write(path, write, ".pt")


def read_checkpoint(path: str | os.PathLike) -> dict[str, Any]:
    """Load a checkpoint (``weights_only``: no code runs) onto the CPU.

    Raises
    ------
    UsageError
        ``path`` does not exist.
    DataError
        Not a readable checkpoint, not a synthgen depth checkpoint, or an unsupported version.
    """
    import torch

    path = Path(path)
    if not path.is_file():
        raise UsageError(f"checkpoint {path}: no such file")
    try:
        ckpt = torch.load(path, map_location="cpu", weights_only=True)
    except Exception:
        # synthgen's own words: torch's message advises weights_only=False, which would run the file's code
        raise DataError(f"checkpoint {path}: not a readable checkpoint (corrupt, not a PyTorch file, or holding "
                        f"more than tensors and plain values; synthgen loads weights only, never code)") from None
    _check_header(ckpt, path)
    return ckpt


def _check_header(ckpt: Any, path: Path) -> None:
    if not isinstance(ckpt, dict) or ckpt.get("format") != CHECKPOINT_FORMAT:
        raise DataError(f"checkpoint {path}: not a {CHECKPOINT_FORMAT} checkpoint")
    if ckpt.get("version") != CHECKPOINT_VERSION:
        raise DataError(f"checkpoint {path}: version {ckpt.get('version')} is not supported")


def checkpoint_config(ckpt: dict[str, Any], source: str | os.PathLike) -> TrainConfig:
    """The :class:`TrainConfig` stored in a loaded checkpoint (``source`` names it in errors)."""
    return TrainConfig.from_dict(ckpt["config"], f"{source} config")


def peek_config(path: str | os.PathLike) -> TrainConfig:
    """The config stored in a checkpoint, without reading the weights (memory-mapped load).

    Raises the errors of :func:`read_checkpoint`.
    """
    import torch

    path = Path(path)
    if not path.is_file():
        raise UsageError(f"checkpoint {path}: no such file")
    try:
        ckpt = torch.load(path, map_location="cpu", weights_only=True, mmap=True)
    except Exception:  # e.g. a legacy (non-zip) file that cannot be memory-mapped: read it fully
        ckpt = read_checkpoint(path)
    _check_header(ckpt, path)
    return checkpoint_config(ckpt, path)


def checkpoint_camera(ckpt: dict[str, Any], source: str | os.PathLike) -> dict[str, Any]:
    """``{"aware", "canonical_focal", "size"}`` of a loaded checkpoint (:mod:`training.camera`).

    Checkpoints written before the canonical camera have no ``camera`` entry: they are
    not camera-aware.
    """
    if "camera" in ckpt:
        return dict(ckpt["camera"])
    cfg = checkpoint_config(ckpt, source)
    return {"aware": bool(cfg.camera_aware), "canonical_focal": cfg.canonical_focal_px, "size": cfg.size}
