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

``auto`` (default)
    ``affine`` when the two encodings are of one kind, else ``map``.
``affine``
    When the remap is affine in ``e`` - linear -> linear (``e' = a e + a - 1``,
    ``a = Dmax_old / Dmax_new``), log -> log (affine in log depth) or inverse ->
    inverse (affine in 1 / depth) - a fixed
    affine map after the tanh, ``e' = a tanh(z) + b`` (config ``output_scale`` /
    ``output_shift``, composed with any earlier one), makes the fine-tuned model
    start by predicting *exactly the same metres* as the pre-trained one.  With
    ``a > 1`` part of the tanh range maps beyond +1 (depths past the new
    Dmax); decoding clips there, and the loss pulls such outputs back.  With
    ``a < 1`` depths beyond the old Dmax stay unreachable until fine-tuning
    shifts the pre-activations (tanh saturates).  A change of kind (log ->
    linear) is not affine: use ``map``.
``map``
    Any encoding to any other (e.g. log over 0.3-250 m -> NYU's linear 10 m): the
    generator's output keeps its pre-training meaning and a fixed map after it
    (config ``output_map_*``) decodes it to metres and encodes them again in the
    new encoding, without clipping (a depth beyond the new max gives more than +1,
    so the loss still pulls it back).  The fine-tuned model starts by predicting
    exactly the pre-trained metres within the new range.
``keep``
    Weights and output map unchanged: a given output value now means other
    metres (a 10 m prediction of the 20 m model reads as 5 m), and fine-tuning
    has to adapt.

Architecture fields (:data:`ARCH_FIELDS`) must match the checkpoint's.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from synthgen.errors import UsageError

from ..config import TrainConfig
from ..encoding import DepthEncoding, feature
from .checkpoints import checkpoint_config, peek_config

#: Config fields that shape the generator's weights; a fine-tuning config must match them.
ARCH_FIELDS = ("size", "ngf", "norm", "use_roi_mask", "temporal_frames")
#: Further fields that must match to load the discriminator (``init_discriminator``).
ARCH_FIELDS_D = ("ndf", "n_layers_d")
REMAP_MODES = ("auto", "affine", "map", "keep")


def output_affine(src: DepthEncoding, dst: DepthEncoding) -> tuple[float, float] | None:
    """``(a, b)`` with ``dst.encode(d) == a * src.encode(d) + b`` for every depth both represent.

    Each encoding is ``e = 2 (g(d) - g(lower)) / (g(max) - g(lower)) - 1`` with one
    feature ``g`` per kind (:func:`training.encoding.feature`), so two of one kind are
    affine in each other.  None when the kinds differ (no affine map exists).
    """
    if src.kind != dst.kind:
        return None
    g = lambda d: float(feature(src.kind, np.float64(d))) if d > 0 else 0.0  # noqa: E731 (linear: g(0) = 0)
    span_s, span_d = g(src.max_depth) - g(src.lower), g(dst.max_depth) - g(dst.lower)
    a = span_s / span_d
    return a, a - 1.0 + 2.0 * (g(src.lower) - g(dst.lower)) / span_d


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
    mode : {"auto", "affine", "map", "keep"}
    init_discriminator : bool
    source : str
        Name of the checkpoint in messages.

    Returns
    -------
    (config, info) where ``info`` records what was done (stored in the new run).

    Raises
    ------
    UsageError
        Architecture mismatch, unknown mode, or ``affine`` for a change of kind.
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
    # what netG's (affine-mapped) output means: the pre-training encoding, or its own output map's source
    src_enc = DepthEncoding.from_dict(ckpt["encoding"])
    raw = (DepthEncoding(old.output_map_kind, old.output_map_max_depth, old.output_map_min_depth)
           if old.output_map_kind else src_enc)
    ab = output_affine(raw, encoding)
    if mode == "auto":
        mode = "affine" if ab is not None else "map"
    changes: dict[str, Any] = {"output_scale": old.output_scale, "output_shift": old.output_shift,
                               "output_map_kind": old.output_map_kind,
                               "output_map_min_depth": old.output_map_min_depth,
                               "output_map_max_depth": old.output_map_max_depth}
    if mode == "affine":
        if ab is None:
            raise UsageError(f"--remap-output affine: {raw.kind} -> {encoding.kind} encoding is not affine; "
                             f"use --remap-output map (or auto)")
        a, b = ab
        changes.update(output_scale=a * old.output_scale, output_shift=a * old.output_shift + b,
                       output_map_kind="", output_map_min_depth=0.1, output_map_max_depth=10.0)
    elif mode == "map":
        changes.update(output_map_kind=raw.kind, output_map_min_depth=raw.min_depth,
                       output_map_max_depth=raw.max_depth)
    cfg = cfg.replace(**{k: (float(v) if isinstance(v, (int, float)) else v) for k, v in changes.items()})
    info = {"init_from": str(source), "remap_output": mode, "init_discriminator": bool(init_discriminator),
            "source_encoding": src_enc.to_dict(), "encoding": encoding.to_dict(),
            "output_scale": cfg.output_scale, "output_shift": cfg.output_shift,
            "output_map": cfg.output_map_kind and DepthEncoding(cfg.output_map_kind, cfg.output_map_max_depth,
                                                                cfg.output_map_min_depth).to_dict(),
            "camera_aware": cfg.camera_aware, "source_camera_aware": old.camera_aware,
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
    ``freeze_encoder_epochs`` to 0 and the output maps to the identity (they are set
    again by :func:`finetune_config`); ``overrides`` apply last.
    """
    changes: dict[str, Any] = {"max_depth": None, "freeze_encoder_epochs": 0, "output_scale": 1.0,
                               "output_shift": 0.0, "output_map_kind": ""}
    changes.update(overrides)
    return peek_config(Path(checkpoint)).replace(**changes)
