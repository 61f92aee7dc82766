"""synthgen: procedural crowd-scene datasets with exact ground truth.

``import synthgen`` needs only numpy and trimesh.  Blender (bpy) is imported
only by the Cycles backend, pyrender only by the raster backend, and torch
only by ``training/``.
"""

from synthgen._version import __version__
from synthgen.dataset import Dataset, Frame, open_dataset

__all__ = ["__version__", "open_dataset", "Dataset", "Frame", "flow_between"]


def __getattr__(name: str):
    """``synthgen.flow_between``, imported on first use (PEP 562) so that ``import synthgen``
    stays light: it needs the scene model and the flow math (:mod:`synthgen.tools.flow`)."""
    if name == "flow_between":
        from synthgen.tools.flow import flow_between

        return flow_between
    raise AttributeError(f"module 'synthgen' has no attribute {name!r}")
