"""Depth cGAN training for synthgen datasets: pix2pix with ROI attention masks.

Importing ``training`` (and ``training.config``, ``training.cli``,
``training.encoding``, ``training.camera``, ``training.eval.metrics``, ``training.eval.people``,
``training.model.checkpoints``, ``training.model.finetune`` and the numpy-only
modules of ``training.data``) does not import torch; ``training.model.networks``,
``training.model.pix2pix``, ``training.data.dataset``, ``training.train``,
``training.eval.inference`` and ``training.experiment.run`` do.

Layers (bottom to top; a module imports only from its own layer or lower ones,
``data`` and ``model`` never from each other; see docs/architecture.md)
---------------------------------------------------------------------------
config, encoding, camera, viz  TrainConfig and the TOML loader; DepthEncoding (metres <-> [-1, 1]);
             the canonical camera (camera-aware depth); pictures
data/        the data kinds (registry: one module per source), DepthSample, DepthDataset
model/       networks, Pix2PixModel, loss terms, checkpoint files, fine-tuning surgery (--init-from)
eval/        depth metrics and bootstrap CIs, people-level errors, Predictor and evaluate
train        the resumable training loop (also fine-tuning)
experiment/  the transfer-learning experiment: plan, run, report
cli          add_*_args / run_* for train, evaluate, predict, experiment (COMMANDS)
testing      test support: tiny fake synthgen datasets (for tests and benchmarks only)

Errors are those of :mod:`synthgen.errors`: bad input raises ``UsageError``, a
corrupt or foreign file (checkpoint, image, ``.mat``) ``DataError``; both exit 2.
"""

from .config import TrainConfig, load_config
from .encoding import DepthEncoding

__all__ = ["TrainConfig", "load_config", "DepthEncoding"]
