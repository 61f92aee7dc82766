"""The typed training configuration :class:`TrainConfig` and its TOML loader.

One flat dataclass replaces pix2pix's untyped options namespace.  Every field is
documented below (timm style); :func:`load_config` reads a TOML file (flat
``key = value`` pairs, or grouped in tables whose names are ignored), rejects
unknown keys and wrong types with a message naming the file and the key.

This module does not import torch, so CLI parsers can be built without it.
"""

from __future__ import annotations

import dataclasses
import math
import os
import tomllib
import types
import typing
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, Mapping

from synthgen.errors import UsageError

from .camera import default_canonical_focal

CONFIG_DIR = Path(__file__).resolve().parent / "configs"
#: The generator loss terms of ``losses`` (config key).
LOSS_TERMS = ("l1", "gan", "silog", "grad")


@dataclass
class TrainConfig:
    """All the settings of a depth pix2pix training run.

    Data
    ----
    size : int
        Training resolution S (square S x S); a power of two >= 32.  The number of
        U-Net down levels is log2(S) (8 at 256, 7 at 128).
    resize_mode : str
        ``"squash"``: resize the whole frame to S x S (what ``predict`` does, so
        train and test see the same geometry); ``"crop"``: resize the shorter side
        to S and crop S x S (random crop in training, centre crop otherwise).
    max_depth : float or None
        Metres mapped to +1 by the depth encoding.  ``None``: the dataset's
        ``roi_max_depth``.  Pixels beyond it (and sky) are clipped to +1 and masked
        out of the losses.
    depth_encoding : str
        ``"linear"`` (metres -> [-1, 1] over [0, max_depth]), ``"log"`` (log depth
        over [min_depth, max_depth]) or ``"inverse"`` (inverse depth over the same
        range; :mod:`training.encoding`).
    min_depth : float
        Metres; lower end of the log and inverse encodings (pixels nearer than it
        are masked out).  Unused by the linear encoding.
    camera_aware : bool
        Canonical camera (:mod:`training.camera`): every depth target is scaled by
        ``canonical_focal / f``, ``f`` the frame's horizontal focal length in the
        model's input pixels (from the data's K); prediction divides it out again
        with the K of the image.  The encoding's range is then in canonical metres.
    canonical_focal : float or None
        Pixels at the training size S: the focal length of the canonical camera.
        ``None``: that of a 60 degree horizontal field of view, ``0.5 S / tan 30``.
    flip_horizontal : bool
        Random horizontal flips (p = 0.5) in training.
    flip_vertical : bool
        Random vertical flips (p = 0.5) in training (off by default: CCTV views
        have a strong up/down prior).
    temporal_frames : int
        k previous frames stacked with the current one as the generator input
        (3 (k + 1) channels: current, previous, ..., k-th previous).  Synthgen
        sequences supply real previous frames (the first frames of a sequence
        repeat the earliest one); data without sequences (photos, NYU) and
        ``predict`` repeat the current frame k times.  0: single-frame model.
        The discriminator always sees the current frame only.
    samples_per_epoch : int
        Samples drawn per epoch (0: one pass over the data).  More than the data
        size concatenates further seeded permutations, so a tiny real set (6
        images) can have long epochs without writing a checkpoint every 3 steps.

    Model
    -----
    ngf : int
        Generator filters in the first conv layer (pix2pix ``--ngf``).
    ndf : int
        Discriminator filters in the first conv layer (pix2pix ``--ndf``).
    n_layers_d : int
        PatchGAN depth; 3 gives the 70 x 70 receptive field.
    norm : str
        ``"batch"`` or ``"instance"``.  Instance norm by default: at batch size 1
        it behaves identically in training and in eval mode.
    dropout : float
        Dropout probability in the innermost decoder blocks (0 disables).
    n_dropout_blocks : int
        How many decoder blocks, counted from the innermost, get dropout (3 as in
        the pix2pix paper's CD512-CD512-CD512).
    use_roi_mask : bool
        ROI attention gate: the binary mask goes through its own conv (same
        kernel/stride/channels as the first conv) whose output multiplies the
        first conv layer's output, in G and in D.  Off: no gate (ablation).
    roi_gate_init : str
        ``"box"``: gate weights start as a 4 x 4 mean filter, so an all-ones mask
        starts as the identity; ``"normal"``: N(0, init_gain) like the others.
    init_gain : float
        Std of the N(0, gain) weight init (BatchNorm gamma ~ N(1, gain)).
    output_scale, output_shift : float
        Fixed affine map after the generator's tanh, ``e = scale * tanh(z) + shift``
        (identity by default).  Set by fine-tuning with ``--remap-output affine``
        so that a pre-trained generator predicts the same metres under the new
        depth encoding; not meant to be set by hand.
    output_map_kind, output_map_min_depth, output_map_max_depth : str, float, float
        Fixed non-linear map after the affine one: the generator's output is read
        in this encoding (``""``: none) and re-expressed, differentiably and
        without clipping, in the run's own (``--remap-output map``, e.g. a log
        250 m pre-training fine-tuned under NYU's linear 10 m).  Set by
        fine-tuning; not meant to be set by hand.

    Losses
    ------
    gan_mode : str
        ``"vanilla"`` (BCE with logits, as pix2pix) or ``"lsgan"`` (MSE).
    losses : str
        The generator's loss terms, joined by ``+``: ``l1`` (ROI-masked L1 on the
        encoded depth, weight ``lambda_l1``), ``gan`` (the discriminator's; without
        it D is not trained), ``silog`` (scale-invariant log loss, Eigen et al. 2014,
        weight ``silog_weight``) and ``grad`` (multi-scale gradient matching of the
        log depth, MiDaS, weight ``grad_weight``).  ``"l1+gan"``: pix2pix.
    lambda_l1 : float
        Weight of the ROI-masked L1 term in the generator loss.
    silog_lambda : float
        The silog variance weight lambda in [0, 1] (0.85 as in BTS / AdaBins; 1 is fully
        scale invariant, 0 is the RMSE of log depth).
    silog_weight : float
        Weight of the silog term (10 as in BTS, whose loss is ``10 sqrt(...)``).
    grad_weight : float
        Weight of the gradient-matching term.
    grad_scales : int
        Scales of the gradient-matching term (each halves the resolution; MiDaS: 4).
    mask_gan_input : bool
        Replace invalid pixels (outside the ROI) of both the real and the fake
        depth by +1 before the discriminator sees them, so no invalid pixel enters
        the GAN loss either.
    real_label_smoothing : bool
        Draw the discriminator's real-target labels per patch from
        U(real_label_low, real_label_high) instead of 1.
    real_label_low, real_label_high : float
        Range of the smoothed real labels (default 0.7 .. 1.2).

    Optimisation
    ------------
    lr_g : float
        Generator Adam learning rate.
    beta1, beta2 : float
        Generator Adam betas (and the discriminator's when it uses Adam).
    d_optimizer : str
        ``"sgd"`` (no momentum) or ``"adam"``.
    lr_d : float
        Discriminator learning rate.
    n_epochs : int
        Epochs at the initial learning rate.
    n_epochs_decay : int
        Further epochs over which the learning rate decays linearly to 0.  Total
        epochs = n_epochs + n_epochs_decay.
    batch_size : int
        Images per step (pix2pix uses 1).
    freeze_encoder_epochs : int
        Fine-tuning: keep the generator's encoder (first conv, gate and all down
        levels) fixed for the first k epochs; only the decoder (and D) learn.

    Run
    ---
    seed : int
        Seeds the weight init, the per-epoch data order and augmentation.
    num_workers : int
        DataLoader workers; results do not depend on it (augmentation is seeded
        per (seed, epoch, sample)).
    checkpoint_every : int
        Also write ``checkpoints/latest.pt`` every this many steps (0: only at
        epoch ends).
    save_epoch_freq : int
        Keep ``checkpoints/epoch_NNNN.pt`` every this many epochs (0: never).
    log_every : int
        Append a row to ``losses.csv`` every this many steps.
    n_grid_samples : int
        Frames shown in the per-epoch sample grid.
    device : str
        ``"cpu"``, ``"cuda"`` or ``"auto"`` (cuda when available).  Bitwise
        reproducibility of resume is guaranteed on CPU only.
    """

    # data
    size: int = 256
    resize_mode: str = "squash"
    max_depth: float | None = None
    depth_encoding: str = "linear"
    min_depth: float = 0.1
    camera_aware: bool = False
    canonical_focal: float | None = None
    flip_horizontal: bool = True
    flip_vertical: bool = False
    temporal_frames: int = 0
    samples_per_epoch: int = 0
    # model
    ngf: int = 64
    ndf: int = 64
    n_layers_d: int = 3
    norm: str = "instance"
    dropout: float = 0.5
    n_dropout_blocks: int = 3
    use_roi_mask: bool = True
    roi_gate_init: str = "box"
    init_gain: float = 0.02
    output_scale: float = 1.0
    output_shift: float = 0.0
    output_map_kind: str = ""
    output_map_min_depth: float = 0.1
    output_map_max_depth: float = 10.0
    # losses
    losses: str = "l1+gan"
    gan_mode: str = "vanilla"
    lambda_l1: float = 100.0
    silog_lambda: float = 0.85
    silog_weight: float = 10.0
    grad_weight: float = 5.0
    grad_scales: int = 4
    mask_gan_input: bool = True
    real_label_smoothing: bool = False
    real_label_low: float = 0.7
    real_label_high: float = 1.2
    # optimisation
    lr_g: float = 2e-4
    beta1: float = 0.5
    beta2: float = 0.999
    d_optimizer: str = "sgd"
    lr_d: float = 2e-4
    n_epochs: int = 100
    n_epochs_decay: int = 100
    batch_size: int = 1
    freeze_encoder_epochs: int = 0
    # run
    seed: int = 0
    num_workers: int = 0
    checkpoint_every: int = 0
    save_epoch_freq: int = 1
    log_every: int = 1
    n_grid_samples: int = 4
    device: str = "cpu"

    def __post_init__(self) -> None:
        self.validate()

    @property
    def loss_terms(self) -> tuple[str, ...]:
        """The terms of :attr:`losses`, in the order given (``"l1+gan"`` -> ``("l1", "gan")``)."""
        return tuple(t.strip() for t in self.losses.split("+"))

    @property
    def canonical_focal_px(self) -> float:
        """:attr:`canonical_focal`, or the 60 degree default ``0.5 size / tan 30`` (pixels at ``size``)."""
        if self.canonical_focal is not None:
            return float(self.canonical_focal)
        return default_canonical_focal(self.size)

    @property
    def total_epochs(self) -> int:
        """``n_epochs + n_epochs_decay``."""
        return self.n_epochs + self.n_epochs_decay

    def validate(self) -> None:
        """Raise :class:`UsageError` for out-of-range or inconsistent values."""
        choices = {"resize_mode": ("squash", "crop"), "depth_encoding": ("linear", "log", "inverse"),
                   "norm": ("batch", "instance"), "roi_gate_init": ("box", "normal"),
                   "gan_mode": ("vanilla", "lsgan"), "d_optimizer": ("sgd", "adam"),
                   "device": ("cpu", "cuda", "auto")}
        for name, allowed in choices.items():
            if getattr(self, name) not in allowed:
                raise UsageError(f"config {name} = {getattr(self, name)!r}: must be one of {', '.join(allowed)}")
        s = self.size
        if s < 32 or s & (s - 1):
            raise UsageError(f"config size = {s}: must be a power of two >= 32")
        if self.max_depth is not None and not (math.isfinite(self.max_depth) and self.max_depth > 0):
            raise UsageError(f"config max_depth = {self.max_depth}: must be a positive number of metres")
        if self.depth_encoding != "linear" and not (0 < self.min_depth < (self.max_depth or math.inf)):
            raise UsageError(f"config min_depth = {self.min_depth}: {self.depth_encoding} encoding needs "
                             f"0 < min_depth < max_depth")
        self._validate_losses()
        self._validate_camera()
        for name in ("ngf", "ndf", "n_layers_d", "batch_size"):
            if getattr(self, name) < 1:
                raise UsageError(f"config {name} = {getattr(self, name)}: must be >= 1")
        for name in ("n_epochs", "n_epochs_decay", "num_workers", "checkpoint_every", "save_epoch_freq",
                     "n_dropout_blocks", "n_grid_samples", "temporal_frames", "samples_per_epoch",
                     "freeze_encoder_epochs"):
            if getattr(self, name) < 0:
                raise UsageError(f"config {name} = {getattr(self, name)}: must be >= 0")
        if self.log_every < 1:
            raise UsageError(f"config log_every = {self.log_every}: must be >= 1")
        if self.total_epochs < 1:
            raise UsageError("config n_epochs + n_epochs_decay must be >= 1")
        if not 0.0 <= self.dropout < 1.0:
            raise UsageError(f"config dropout = {self.dropout}: must be in [0, 1)")
        if not (math.isfinite(self.output_scale) and self.output_scale > 0 and math.isfinite(self.output_shift)):
            raise UsageError("config output_scale must be a positive number and output_shift finite")
        if self.real_label_low > self.real_label_high:
            raise UsageError("config real_label_low must be <= real_label_high")

    def _validate_losses(self) -> None:
        terms = self.loss_terms
        bad = [t for t in terms if t not in LOSS_TERMS]
        if bad:
            raise UsageError(f"config losses = {self.losses!r}: unknown term {bad[0]!r} "
                             f"(terms: {', '.join(LOSS_TERMS)}, joined by '+')")
        if len(set(terms)) != len(terms):
            raise UsageError(f"config losses = {self.losses!r}: a term is given twice")
        if not set(terms) - {"gan"}:
            raise UsageError(f"config losses = {self.losses!r}: needs a depth term (l1, silog or grad), "
                             f"a GAN alone never sees the depth targets")
        if not 0.0 <= self.silog_lambda <= 1.0:
            raise UsageError(f"config silog_lambda = {self.silog_lambda}: must be in [0, 1]")
        for name in ("lambda_l1", "silog_weight", "grad_weight"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise UsageError(f"config {name} = {v}: must be a finite number >= 0")
        if self.grad_scales < 1:
            raise UsageError(f"config grad_scales = {self.grad_scales}: must be >= 1")

    def _validate_camera(self) -> None:
        f = self.canonical_focal
        if f is not None and not (math.isfinite(f) and f > 0):
            raise UsageError(f"config canonical_focal = {f}: must be a positive number of pixels (or omitted)")
        if self.output_map_kind not in ("", "linear", "log", "inverse"):
            raise UsageError(f"config output_map_kind = {self.output_map_kind!r}: must be '', linear, log or "
                             f"inverse")
        if self.output_map_kind and not (0 < self.output_map_min_depth < self.output_map_max_depth):
            raise UsageError(f"config output_map_min_depth = {self.output_map_min_depth}: must be in "
                             f"(0, output_map_max_depth)")

    def to_dict(self) -> dict[str, Any]:
        """Plain ``dict`` of the fields (stored in checkpoints)."""
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], source: str = "config") -> "TrainConfig":
        """Build from a mapping, checking keys and types; ``source`` names it in errors."""
        return cls(**_check_mapping(data, source))

    def replace(self, **changes: Any) -> "TrainConfig":
        """A copy with ``changes`` applied (type-checked like a config file)."""
        merged = self.to_dict()
        merged.update(_check_mapping(changes, "override"))
        return TrainConfig(**merged)


def _field_types() -> dict[str, Any]:
    hints = typing.get_type_hints(TrainConfig)
    return {f.name: hints[f.name] for f in fields(TrainConfig)}


def _coerce(name: str, value: Any, annotation: Any, source: str) -> Any:
    """Check ``value`` against the field annotation; ints are accepted for floats."""
    args = typing.get_args(annotation)
    optional = isinstance(annotation, types.UnionType) and type(None) in args
    base = next((a for a in args if a is not type(None)), annotation) if optional else annotation
    if value is None and optional:
        return None
    ok = (isinstance(value, bool) if base is bool else
          isinstance(value, int) and not isinstance(value, bool) if base is int else
          isinstance(value, (int, float)) and not isinstance(value, bool) if base is float else
          isinstance(value, str) if base is str else True)
    if not ok:
        want = base.__name__ + (" (or omit it for None)" if optional else "")
        raise UsageError(f"{source}: key {name!r} must be {want}, got {value!r}")
    return float(value) if base is float else value


def _check_mapping(data: Mapping[str, Any], source: str) -> dict[str, Any]:
    known = _field_types()
    unknown = sorted(set(data) - set(known))
    if unknown:
        raise UsageError(f"{source}: unknown config key(s) {', '.join(map(repr, unknown))} "
                         f"(known: {', '.join(known)})")
    return {k: _coerce(k, v, known[k], source) for k, v in data.items()}


def _flatten(data: Mapping[str, Any], source: str) -> dict[str, Any]:
    """Allow ``[data]``/``[model]``... tables for readability; their names are ignored."""
    flat: dict[str, Any] = {}
    for key, value in data.items():
        items = value.items() if isinstance(value, dict) else [(key, value)]
        for k, v in items:
            if isinstance(v, dict):
                raise UsageError(f"{source}: nested table {k!r} is not allowed (config is flat)")
            if k in flat:
                raise UsageError(f"{source}: key {k!r} given twice")
            flat[k] = v
    return flat


def resolve_config_path(name_or_path: str | os.PathLike) -> Path:
    """A path, or the name of a bundled config (``"tiny"`` -> ``training/configs/tiny.toml``)."""
    path = Path(name_or_path)
    if path.is_file():
        return path
    bundled = CONFIG_DIR / (path.name if path.suffix == ".toml" else f"{path.name}.toml")
    if bundled.is_file() and (len(path.parts) == 1 or path.parent.name == "configs"):
        return bundled
    raise UsageError(f"config {str(name_or_path)!r}: no such file "
                     f"(bundled: {', '.join(p.stem for p in sorted(CONFIG_DIR.glob('*.toml')))})")


def load_config(path: str | os.PathLike | None = None, **overrides: Any) -> TrainConfig:
    """Read a TOML config (default: ``training/configs/default.toml``) and apply ``overrides``.

    Parameters
    ----------
    path : path-like or None
        TOML file, or the name of a bundled config (``"tiny"``).
    **overrides
        Field values that win over the file (e.g. from the command line).

    Raises
    ------
    UsageError
        Missing file, invalid TOML, unknown key, wrong type or invalid value.
    """
    file = resolve_config_path(path if path is not None else "default")
    try:
        with open(file, "rb") as f:
            data = tomllib.load(f)
    except tomllib.TOMLDecodeError as exc:
        raise UsageError(f"{file}: invalid TOML ({exc})") from None
    values = _check_mapping(_flatten(data, str(file)), str(file))
    values.update(_check_mapping(overrides, "override"))
    return TrainConfig(**values)


def parse_override(text: str) -> tuple[str, Any]:
    """Parse a ``--set key=value`` string, the value as a TOML value (bare words are strings)."""
    if "=" not in text:
        raise UsageError(f"--set {text!r}: expected key=value")
    key, raw = (s.strip() for s in text.split("=", 1))
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw  # e.g. --set norm=batch
    return key, value
