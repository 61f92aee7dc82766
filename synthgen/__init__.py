"""synthgen: procedural crowd-scene datasets with exact ground truth.

``import synthgen`` needs only numpy and trimesh.  Blender (bpy) is imported
only by the Cycles backend, pyrender only by the raster backend, and torch
only by ``training/``.
"""

from synthgen._version import __version__
from synthgen.dataset import Dataset, Frame, open_dataset

__all__ = ["__version__", "open_dataset", "Dataset", "Frame"]
