"""Depth cGAN training for synthgen datasets: pix2pix with ROI attention masks.

Importing ``training`` (and ``training.config``, ``training.cli``,
``training.encoding``, ``training.metrics``, ``training.checkpoints``,
``training.finetune``, ``training.people``) does not import torch; ``training.networks``, ``models``,
``data``, ``realdata``, ``train``, ``inference`` and ``experiment`` do.

Modules
-------
config     TrainConfig (typed, flat) and the TOML loader
encoding   DepthEncoding: metres <-> [-1, 1] (linear / log), remap
metrics    Eigen / KITTI depth metrics, alignments (median, MiDaS lsq), bootstrap CIs (numpy)
networks   U-Net generator, PatchGAN discriminator, ROI-gated first conv
models     Pix2PixModel (set_input / optimize_parameters / save / load)
checkpoints checkpoint files: save (atomic), read, latest_checkpoint, peek_config
data       DepthSample, SampleSource, SynthgenSource, DepthDataset (incl. temporal stacks)
realdata   real RGB-D sources: NYU v2 labeled .mat (h5py) or folder, outdoor LiDAR, pair folders, nyu2_mini
people     people-level evaluation: per-person depth and ground-plane position errors
finetune   --init-from: architecture check, depth-range remap, loading pre-trained weights
train      the resumable training loop (also fine-tuning)
inference  Predictor, evaluate
experiment the transfer-learning experiment (arms, budgets, resume, statistics, report)
cli        add_*_args / run_* for train, evaluate, predict, experiment

Errors are those of :mod:`synthgen.errors`: bad input raises ``UsageError``, a
corrupt or foreign file (checkpoint, image, ``.mat``) ``DataError``; both exit 2.
"""

from .config import TrainConfig, load_config
from .encoding import DepthEncoding

__all__ = ["TrainConfig", "load_config", "DepthEncoding"]
