"""Camera models (``--camera``): how a backend's pinhole renders become the recorded frames.

Each model is declared once here, by name, as ``module:Class``, and imported only
when a render chooses it (:func:`get_camera_model`); ``--camera`` accepts exactly
these names.  A model implements :class:`synthgen.render.cameras.base.CameraModel`;
adding one is one new module plus an entry (or a :func:`register_camera` call).

========  ==================================================================
clean     a perfect pinhole image (:mod:`synthgen.render.cameras.clean`)
cctv      lens, blur, exposure, noise, white balance, compression
          (:mod:`synthgen.render.cameras.cctv`)
========  ==================================================================
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from synthgen.errors import UsageError

if TYPE_CHECKING:
    from synthgen.render.cameras.base import CameraModel

#: ``--camera`` name -> ``"module:Class"`` (or, registered at run time, the class itself).
CAMERAS: dict[str, Any] = {
    "clean": "synthgen.render.cameras.clean:CleanCamera",
    "cctv": "synthgen.render.cameras.cctv:CctvModel",
}
DEFAULT_CAMERA = "clean"


def register_camera(name: str, model: Any) -> None:
    """Declare camera model ``name``: a ``"module:Class"`` string or a class (tests, plug-ins)."""
    CAMERAS[str(name)] = model


def camera_names() -> tuple[str, ...]:
    """Every ``--camera`` name, in declaration order."""
    return tuple(CAMERAS)


def check_camera(name: str) -> None:
    """Refuse an unknown ``--camera`` with one line naming the flag, the value and the choices."""
    if name not in CAMERAS:
        raise UsageError(f"--camera {name!r}: must be one of {', '.join(CAMERAS)}")


def get_camera_model(name: str) -> "CameraModel":
    """A new instance of camera model ``name``, its module imported now."""
    check_camera(name)
    target = CAMERAS[name]
    if isinstance(target, str):
        module, _, cls = target.partition(":")
        target = getattr(importlib.import_module(module), cls)
    return target()
