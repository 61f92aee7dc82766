"""The depth pix2pix model, with the pytorch-CycleGAN-and-pix2pix lifecycle.

``set_input(batch)`` -> ``optimize_parameters()`` (which calls ``forward()``) ->
``get_current_losses()`` / ``get_current_visuals()``; ``save`` / ``load`` write and
read checkpoints (the file handling is :mod:`training.model.checkpoints`).  Unlike the
original it takes a typed :class:`TrainConfig`.

Losses (pix2pix, config ``losses = "l1+gan"``):

* G: ``GAN(D(A, G(A)), real) + lambda_l1 * L1_roi(G(A), B)``
* D: ``0.5 * (GAN(D(A, B), real_label) + GAN(D(A, G(A)), 0))``

``losses`` may add or replace terms: ``silog_weight * silog`` and ``grad_weight *
grad`` (:mod:`training.model.losses`); without ``gan`` the discriminator is neither
trained nor used (the G_GAN / D_* columns stay 0), without ``l1`` the L1 term is
still logged (G_L1) but not optimised.

``L1_roi`` averages over the mask's pixels only, so invalid pixels (sky, beyond
``max_depth``) never contribute.  With ``mask_gan_input`` the invalid pixels of
both depths are also set to +1 before D sees them.
"""

from __future__ import annotations

import os
from typing import Any, Callable

import torch
from torch import nn

from synthgen.errors import UsageError

from ..config import TrainConfig
from ..camera import camera_record
from ..encoding import DepthEncoding
from .checkpoints import CHECKPOINT_FORMAT, CHECKPOINT_VERSION, checkpoint_config, read_checkpoint, save_checkpoint
from .losses import gradient_matching_loss, silog_loss
from .networks import NLayerDiscriminator, UnetGenerator


class GANLoss(nn.Module):
    """``vanilla``: BCE with logits; ``lsgan``: MSE.  Targets are a float or a tensor of labels."""

    def __init__(self, mode: str = "vanilla") -> None:
        super().__init__()
        if mode not in ("vanilla", "lsgan"):
            raise ValueError(f"gan_mode {mode!r}")
        self.loss = nn.BCEWithLogitsLoss() if mode == "vanilla" else nn.MSELoss()

    def forward(self, prediction: torch.Tensor, target: float | torch.Tensor) -> torch.Tensor:
        if not torch.is_tensor(target):
            target = torch.full_like(prediction, float(target))
        return self.loss(prediction, target)


def masked_l1(pred: torch.Tensor, target: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
    """Mean |pred - target| over pixels where ``mask`` is 1 (0 if the mask is empty).

    Shapes: all (B, 1, S, S); ``mask`` float 0/1.
    """
    return ((pred - target).abs() * mask).sum() / mask.sum().clamp_min(1.0)


def linear_decay(n_epochs: int, n_epochs_decay: int) -> Callable[[int], float]:
    """pix2pix ``linear`` policy: factor 1 for ``n_epochs``, then linearly to 0 over ``n_epochs_decay``."""
    def factor(epoch: int) -> float:
        return 1.0 - max(0, epoch + 1 - n_epochs) / float(n_epochs_decay + 1)
    return factor


def resolve_device(name: str) -> torch.device:
    """``"auto"`` -> cuda if available else cpu."""
    if name == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    if name == "cuda" and not torch.cuda.is_available():
        raise UsageError("config device = 'cuda' but no CUDA device is available")
    return torch.device(name)


class Pix2PixModel:
    """Depth cGAN: U-Net generator + PatchGAN discriminator with the ROI gate.

    Parameters
    ----------
    cfg : TrainConfig
    encoding : DepthEncoding
        Resolved depth encoding (``max_depth`` known).
    is_train : bool
        Build the discriminator, losses, optimizers and schedulers.

    Attributes
    ----------
    loss_names : list of str
        Keys of :meth:`get_current_losses` (``loss_<name>`` attributes).
    visual_names : list of str
        Keys of :meth:`get_current_visuals`.
    real_A : (B, 3, S, S) RGB in [-1, 1]; real_B, fake_B : (B, 1, S, S) encoded depth;
    mask : (B, 1, S, S) float 0/1 loss mask; gate : gate-input mask (the ROI mask).
    """

    loss_names = ["G_GAN", "G_L1", "D_real", "D_fake"]
    #: Further loss columns, present when their term is in ``losses``.
    extra_loss_names = {"silog": "G_silog", "grad": "G_grad"}
    visual_names = ["real_A", "real_B", "fake_B", "mask"]

    def __init__(self, cfg: TrainConfig, encoding: DepthEncoding, is_train: bool = True) -> None:
        self.cfg, self.encoding, self.is_train = cfg, encoding, is_train
        self.device = resolve_device(cfg.device)
        self.terms = cfg.loss_terms
        self.loss_names = list(Pix2PixModel.loss_names) + [n for t, n in self.extra_loss_names.items()
                                                           if t in self.terms]
        self.output_map = (DepthEncoding(cfg.output_map_kind, cfg.output_map_max_depth, cfg.output_map_min_depth)
                           if cfg.output_map_kind else None)
        self.in_channels = 3 * (1 + cfg.temporal_frames)
        self.netG = UnetGenerator(cfg.size, self.in_channels, 1, cfg.ngf, cfg.norm, cfg.dropout,
                                  cfg.n_dropout_blocks, cfg.use_roi_mask, cfg.roi_gate_init, cfg.init_gain,
                                  cfg.output_scale, cfg.output_shift).to(self.device)
        self.model_names = ["G"]
        if is_train:
            self.netD = NLayerDiscriminator(4, cfg.ndf, cfg.n_layers_d, cfg.norm, cfg.use_roi_mask,
                                            cfg.roi_gate_init, cfg.init_gain).to(self.device)
            self.model_names.append("D")
            self.criterionGAN = GANLoss(cfg.gan_mode)
            self.optimizer_G = torch.optim.Adam(self.netG.parameters(), lr=cfg.lr_g, betas=(cfg.beta1, cfg.beta2))
            if cfg.d_optimizer == "adam":
                self.optimizer_D = torch.optim.Adam(self.netD.parameters(), lr=cfg.lr_d, betas=(cfg.beta1, cfg.beta2))
            else:  # plain SGD, no momentum: a slower D keeps it from overpowering G early
                self.optimizer_D = torch.optim.SGD(self.netD.parameters(), lr=cfg.lr_d, momentum=0.0)
            self.optimizers = [self.optimizer_G, self.optimizer_D]
            rule = linear_decay(cfg.n_epochs, cfg.n_epochs_decay)
            self.schedulers = [torch.optim.lr_scheduler.LambdaLR(o, rule) for o in self.optimizers]
        for name in self.loss_names:
            setattr(self, f"loss_{name}", torch.zeros(()))

    # ------------------------------------------------------------------ lifecycle
    def set_input(self, batch: dict[str, Any]) -> None:
        """Unpack a batch from :class:`training.data.dataset.DepthDataset`.

        Parameters
        ----------
        batch : dict
            ``rgb`` (B, 3, S, S) in [-1, 1]; ``depth`` (B, 1, S, S) encoded; ``mask``
            (B, 1, S, S) float 0/1; optional ``gate`` (B, 1, S, S) gate input (default: ``mask``);
            optional ``rgb_in`` (B, 3 (k + 1), S, S) temporal generator input (default:
            ``rgb`` repeated k + 1 times).
        """
        self.real_A = batch["rgb"].to(self.device)
        rgb_in = batch.get("rgb_in")
        self.input_A = self.stack_input(rgb_in.to(self.device) if rgb_in is not None else self.real_A)
        self.real_B = batch["depth"].to(self.device) if "depth" in batch else None
        mask = batch.get("mask")
        self.mask = (mask.to(self.device).float() if mask is not None else
                     torch.ones_like(self.real_A[:, :1]))
        gate = batch.get("gate", mask)
        self.gate = gate.to(self.device).float() if gate is not None else None
        self.keys = batch.get("key")

    def stack_input(self, rgb: torch.Tensor) -> torch.Tensor:
        """The generator input: ``rgb`` as is, or a single frame (B, 3, ...) repeated k + 1 times."""
        if rgb.shape[1] == self.in_channels:
            return rgb
        if rgb.shape[1] == 3:
            return rgb.repeat(1, self.in_channels // 3, 1, 1)
        raise ValueError(f"generator input has {rgb.shape[1]} channels; the model takes 3 or {self.in_channels}")

    def set_encoder_trainable(self, flag: bool) -> None:
        """Freeze (False) or unfreeze the generator's encoder (``freeze_encoder_epochs``).

        Frozen parameters get no gradient (``None``), so Adam leaves them and their
        moment estimates untouched.
        """
        for p in self.netG.encoder_parameters():
            p.requires_grad_(flag)

    def generate(self, x: torch.Tensor, gate: torch.Tensor | None) -> torch.Tensor:
        """G's output in this model's encoding: ``netG``, then the fine-tuning output map when set.

        The map (config ``output_map_*``) reads netG's output in the pre-training
        encoding and re-expresses the same metres in :attr:`encoding`, unclipped.
        """
        e = self.netG(x, gate)
        if self.output_map is None:
            return e
        return self.encoding.encode_unclipped(self.output_map.decode(e))

    def forward(self) -> None:
        """``fake_B = G(input_A, gate)`` (``input_A``: the current frame, or the temporal stack)."""
        self.fake_B = self.generate(self.input_A, self.gate)

    def _for_d(self, depth: torch.Tensor) -> torch.Tensor:
        # Invalid pixels become +1 ("far") in real and fake alike: D cannot use them.
        if not self.cfg.mask_gan_input:
            return depth
        return depth * self.mask + (1.0 - self.mask)

    def _real_target(self, like: torch.Tensor) -> float | torch.Tensor:
        if not self.cfg.real_label_smoothing:
            return 1.0
        lo, hi = self.cfg.real_label_low, self.cfg.real_label_high
        return torch.rand(like.shape, device=like.device, dtype=like.dtype) * (hi - lo) + lo

    def backward_D(self) -> None:
        """D loss, halved (pix2pix) so D learns more slowly than G."""
        pred_fake = self.netD(self.real_A, self._for_d(self.fake_B.detach()), self.gate)
        self.loss_D_fake = self.criterionGAN(pred_fake, 0.0)
        pred_real = self.netD(self.real_A, self._for_d(self.real_B), self.gate)
        self.loss_D_real = self.criterionGAN(pred_real, self._real_target(pred_real))
        self.loss_D = (self.loss_D_fake + self.loss_D_real) * 0.5
        self.loss_D.backward()

    def backward_G(self) -> None:
        """G loss: the terms of ``losses`` (pix2pix: fool D + lambda_l1 * ROI-masked L1)."""
        cfg, terms = self.cfg, self.terms
        self.loss_G_L1 = masked_l1(self.fake_B, self.real_B, self.mask) * cfg.lambda_l1
        loss = self.loss_G_L1 if "l1" in terms else self.fake_B.sum() * 0.0
        if "gan" in terms:
            pred_fake = self.netD(self.real_A, self._for_d(self.fake_B), self.gate)
            self.loss_G_GAN = self.criterionGAN(pred_fake, 1.0)
            loss = loss + self.loss_G_GAN
        if "silog" in terms:
            self.loss_G_silog = silog_loss(self.fake_B, self.real_B, self.mask, self.encoding,
                                           cfg.silog_lambda) * cfg.silog_weight
            loss = loss + self.loss_G_silog
        if "grad" in terms:
            self.loss_G_grad = gradient_matching_loss(self.fake_B, self.real_B, self.mask, self.encoding,
                                                      cfg.grad_scales) * cfg.grad_weight
            loss = loss + self.loss_G_grad
        self.loss_G = loss
        self.loss_G.backward()

    def optimize_parameters(self) -> None:
        """One training step: forward, update D (when ``gan`` is a term), then update G."""
        self.forward()
        if "gan" in self.terms:
            self.set_requires_grad(self.netD, True)
            self.optimizer_D.zero_grad(set_to_none=True)
            self.backward_D()
            self.optimizer_D.step()
        self.set_requires_grad(self.netD, False)  # D is fixed while G steps
        self.optimizer_G.zero_grad(set_to_none=True)
        self.backward_G()
        self.optimizer_G.step()

    def update_learning_rate(self) -> None:
        """Advance the per-epoch schedulers (call once at the end of each epoch; D's only when it trains)."""
        for s in self.schedulers[:1] if "gan" not in self.terms else self.schedulers:
            s.step()

    @property
    def learning_rates(self) -> dict[str, float]:
        """Current ``{"lr_G", "lr_D"}``."""
        return {"lr_G": self.optimizer_G.param_groups[0]["lr"], "lr_D": self.optimizer_D.param_groups[0]["lr"]}

    def get_current_losses(self) -> dict[str, float]:
        """``{name: float}`` for :attr:`loss_names` (G_L1 includes the lambda_l1 weight)."""
        return {name: float(getattr(self, f"loss_{name}").detach()) for name in self.loss_names}

    def get_current_visuals(self) -> dict[str, torch.Tensor]:
        """``{name: tensor}`` for :attr:`visual_names` (detached, on CPU)."""
        return {name: getattr(self, name).detach().cpu() for name in self.visual_names
                if getattr(self, name, None) is not None}

    @staticmethod
    def set_requires_grad(net: nn.Module, flag: bool) -> None:
        for p in net.parameters():
            p.requires_grad_(flag)

    def train(self) -> None:
        """Networks in training mode."""
        for name in self.model_names:
            getattr(self, f"net{name}").train()

    def eval(self) -> None:
        """Networks in eval mode (no dropout, BatchNorm running statistics)."""
        for name in self.model_names:
            getattr(self, f"net{name}").eval()

    @torch.no_grad()
    def predict_encoded(self, rgb: torch.Tensor, gate: torch.Tensor | None = None) -> torch.Tensor:
        """G in eval mode: (B, 3, S, S) in [-1, 1] (+ gate mask) -> (B, 1, S, S) encoded depth.

        ``rgb`` may also be the full temporal stack (B, 3 (k + 1), S, S); a single
        frame is repeated for a temporal generator.  Restores the previous
        train/eval mode afterwards.
        """
        was_training = self.netG.training
        self.netG.eval()
        try:
            return self.generate(self.stack_input(rgb.to(self.device)), None if gate is None else gate.to(self.device))
        finally:
            self.netG.train(was_training)

    # ------------------------------------------------------------------ checkpoints
    def state_dict(self) -> dict[str, Any]:
        """Everything needed to rebuild and continue the model (not the loop counters)."""
        state: dict[str, Any] = {"format": CHECKPOINT_FORMAT, "version": CHECKPOINT_VERSION,
                                 "config": self.cfg.to_dict(), "encoding": self.encoding.to_dict(),
                                 "camera": camera_record(self.cfg.camera_aware, self.cfg.canonical_focal_px,
                                                         self.cfg.size),
                                 "netG": self.netG.state_dict()}
        if self.is_train:
            state |= {"netD": self.netD.state_dict(),
                      "optimizer_G": self.optimizer_G.state_dict(), "optimizer_D": self.optimizer_D.state_dict(),
                      "scheduler_G": self.schedulers[0].state_dict(), "scheduler_D": self.schedulers[1].state_dict()}
        return state

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Inverse of :meth:`state_dict` (networks, and optimizers/schedulers when training)."""
        self.netG.load_state_dict(state["netG"])
        if self.is_train:
            self.netD.load_state_dict(state["netD"])
            self.optimizer_G.load_state_dict(state["optimizer_G"])
            self.optimizer_D.load_state_dict(state["optimizer_D"])
            self.schedulers[0].load_state_dict(state["scheduler_G"])
            self.schedulers[1].load_state_dict(state["scheduler_D"])

    def save(self, path: str | os.PathLike, **extra: Any) -> None:
        """Write :meth:`state_dict` plus ``extra`` (loop state, RNG states) atomically to ``path``."""
        save_checkpoint({**self.state_dict(), **extra}, path)

    @classmethod
    def load(cls, path: str | os.PathLike, is_train: bool = False,
             device: str | None = None) -> tuple["Pix2PixModel", dict[str, Any]]:
        """Rebuild a model from a checkpoint.

        Returns
        -------
        (model, checkpoint dict)
        """
        ckpt = read_checkpoint(path)
        cfg = checkpoint_config(ckpt, path)
        if device is not None:
            cfg = cfg.replace(device=device)
        model = cls(cfg, DepthEncoding.from_dict(ckpt["encoding"]), is_train=is_train)
        model.load_state_dict(ckpt)
        return model, ckpt

