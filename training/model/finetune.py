"""Fine-tuning a pre-trained checkpoint on other data (e.g. synthgen -> real RGB-D).

``train(..., init_from=CKPT)`` (CLI ``--init-from``) builds a fresh run whose
generator starts from the checkpoint's weights, with **new** optimizers and LR
schedulers and step 0.  The discriminator is re-initialised (default) or loaded
too (``init_discriminator``).  ``freeze_encoder_epochs = k`` keeps the
generator's encoder fixed for the first k epochs.

Different depth ranges
----------------------
The pre-trained generator outputs ``e = tanh(z)`` in the *old* encoding (say
linear over [0, 20 m]); the new data uses another one (linear over [0, 10 m]).
The weights of a tanh network cannot be changed to express the remapped output
``e' = remap(e)`` exactly (``e' = 2 e + 1`` for 20 m -> 10 m is not a tanh of a
linear function of the same features).  Two modes:

``affine`` (default)
    When the remap is affine in ``e`` - linear -> linear (``e' = a e + a - 1``,
    ``a = Dmax_old / Dmax_new``) or log -> log (affine in log depth) - a fixed
    affine map after the tanh, ``e' = a tanh(z) + b`` (config ``output_scale`` /
    ``output_shift``, composed with any earlier one), makes the fine-tuned model
    start by predicting *exactly the same metres* as the pre-trained one.  With
    ``a > 1`` part of the tanh range maps beyond +1 (depths past the new
    Dmax); decoding clips there, and the loss pulls such outputs back.  With
    ``a < 1`` depths beyond the old Dmax stay unreachable until fine-tuning
    shifts the pre-activations (tanh saturates).  A linear <-> log change is not
    affine: use ``keep``.
``keep``
    Weights and output map unchanged: a given output value now means other
    metres (a 10 m prediction of the 20 m model reads as 5 m), and fine-tuning
    has to adapt.

Architecture fields (:data:`ARCH_FIELDS`) must match the checkpoint's.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

from synthgen.errors import UsageError

from ..config import TrainConfig
from ..encoding import DepthEncoding
from .checkpoints import checkpoint_config, peek_config

#: Config fields that shape the generator's weights; a fine-tuning config must match them.
ARCH_FIELDS = ("size", "ngf", "norm", "use_roi_mask", "temporal_frames")
#: Further fields that must match to load the discriminator (``init_discriminator``).
ARCH_FIELDS_D = ("ndf", "n_layers_d")
REMAP_MODES = ("affine", "keep")


def output_affine(src: DepthEncoding, dst: DepthEncoding) -> tuple[float, float] | None:
    """``(a, b)`` with ``dst.encode(d) == a * src.encode(d) + b`` for every depth both represent.

    None when no such affine map exists (linear <-> log).
    """
    if src.kind == "linear" and dst.kind == "linear":
        a = src.max_depth / dst.max_depth
        return a, a - 1.0
    if src.kind == "log" and dst.kind == "log":
        ls, ld = math.log(src.max_depth / src.min_depth), math.log(dst.max_depth / dst.min_depth)
        a = ls / ld
        return a, a - 1.0 + 2.0 * math.log(src.min_depth / dst.min_depth) / ld
    return None


def finetune_config(cfg: TrainConfig, ckpt: dict[str, Any], encoding: DepthEncoding, mode: str = "affine",
                    init_discriminator: bool = False, source: str = "checkpoint") -> tuple[TrainConfig, dict[str, Any]]:
    """Check ``cfg`` against a pre-trained checkpoint and set its output map.

    Parameters
    ----------
    cfg : TrainConfig
        The fine-tuning config (its ``output_scale`` / ``output_shift`` are replaced).
    ckpt : dict
        The loaded pre-trained checkpoint.
    encoding : DepthEncoding
        The new run's encoding.
    mode : {"affine", "keep"}
    init_discriminator : bool
    source : str
        Name of the checkpoint in messages.

    Returns
    -------
    (config, info) where ``info`` records what was done (stored in the new run).

    Raises
    ------
    UsageError
        Architecture mismatch, unknown mode, or ``affine`` for a non-affine remap.
    """
    if mode not in REMAP_MODES:
        raise UsageError(f"--remap-output {mode!r}: must be one of {', '.join(REMAP_MODES)}")
    old = checkpoint_config(ckpt, source)
    names = ARCH_FIELDS + (ARCH_FIELDS_D if init_discriminator else ())
    diff = [f"{n} ({getattr(old, n)!r} there, {getattr(cfg, n)!r} here)" for n in names
            if getattr(old, n) != getattr(cfg, n)]
    if diff:
        raise UsageError(f"--init-from {source}: the architecture differs in {', '.join(diff)}")
    if init_discriminator and "netD" not in ckpt:
        raise UsageError(f"--init-discriminator: {source} holds no discriminator")
    src_enc = DepthEncoding.from_dict(ckpt["encoding"])
    if mode == "affine":
        ab = output_affine(src_enc, encoding)
        if ab is None:
            raise UsageError(f"--remap-output affine: {src_enc.kind} -> {encoding.kind} encoding is not affine; "
                             f"use --remap-output keep")
        a, b = ab
        scale, shift = a * old.output_scale, a * old.output_shift + b
    else:
        scale, shift = old.output_scale, old.output_shift
    cfg = cfg.replace(output_scale=float(scale), output_shift=float(shift))
    info = {"init_from": str(source), "remap_output": mode, "init_discriminator": bool(init_discriminator),
            "source_encoding": src_enc.to_dict(), "encoding": encoding.to_dict(),
            "output_scale": cfg.output_scale, "output_shift": cfg.output_shift,
            "freeze_encoder_epochs": cfg.freeze_encoder_epochs}
    return cfg, info


def load_pretrained(model: Any, ckpt: dict[str, Any], init_discriminator: bool = False) -> None:
    """Copy the checkpoint's generator (and discriminator) weights into ``model``; optimizers stay new."""
    model.netG.load_state_dict(ckpt["netG"])
    if init_discriminator:
        model.netD.load_state_dict(ckpt["netD"])


def base_config_from(checkpoint: str | os.PathLike, **overrides: Any) -> TrainConfig:
    """The pre-training config as the base of a fine-tuning config.

    ``max_depth`` is reset to None (the new data's default, e.g. 10 m for NYU),
    ``freeze_encoder_epochs`` to 0 and the output map to the identity (it is set
    again by :func:`finetune_config`); ``overrides`` apply last.
    """
    changes: dict[str, Any] = {"max_depth": None, "freeze_encoder_epochs": 0, "output_scale": 1.0,
                               "output_shift": 0.0}
    changes.update(overrides)
    return peek_config(Path(checkpoint)).replace(**changes)
