"""synthgen: procedural crowd-scene datasets with exact ground truth.

``import synthgen`` needs only numpy and trimesh.  Blender (bpy) is imported
only by the Cycles backend, pyrender only by the raster backend, and torch
only by ``training/``.
"""

__version__ = "0.1.0"

from .dataset import Dataset, Frame, open_dataset  # noqa: E402

__all__ = ["__version__", "open_dataset", "Dataset", "Frame"]
