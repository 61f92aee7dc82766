"""Depth cGAN training for synthgen datasets: pix2pix with ROI attention masks.

Importing ``training`` (and ``training.config``, ``training.cli``,
``training.encoding``, ``training.metrics``, ``training.errors``) does not import
torch; ``training.networks``, ``models``, ``data``, ``train`` and ``inference`` do.

Modules
-------
config     TrainConfig (typed, flat) and the TOML loader
encoding   DepthEncoding: metres <-> [-1, 1] (linear / log), remap
metrics    Eigen / KITTI depth metrics (numpy)
networks   U-Net generator, PatchGAN discriminator, ROI-gated first conv
models     Pix2PixModel (set_input / optimize_parameters / save / load)
data       DepthSample, SampleSource, SynthgenSource, DepthDataset
train      the resumable training loop
inference  Predictor, evaluate
cli        add_*_args / run_* for train, evaluate, predict
"""

from .config import TrainConfig, load_config
from .encoding import DepthEncoding
from .errors import UsageError

__all__ = ["TrainConfig", "load_config", "DepthEncoding", "UsageError"]
