"""The model: networks, the pix2pix model, checkpoint files and fine-tuning surgery.

``networks`` (U-Net generator, PatchGAN discriminator, ROI-gated first conv) and
``pix2pix`` (:class:`~training.model.pix2pix.Pix2PixModel`) import torch;
``checkpoints`` and ``finetune`` import it only when they read or write a file.
"""
