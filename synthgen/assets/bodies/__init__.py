"""Body-model registry: how people's bodies are built (``--people``).

==============  ==============================================================
``primitive``   rigid lofted parts (:mod:`synthgen.assets.humans`); the default
``anny``        skinned MakeHuman bodies from NAVER LABS' ``anny`` package
                (:mod:`.anny_model`), posed through their rig and clothed with
                vertex colours; imported (with torch) only when chosen
==============  ==============================================================

Nothing here imports torch: :func:`load` imports a model's module on demand.
"""

from __future__ import annotations

import importlib
from types import ModuleType

from synthgen.errors import UsageError

#: name -> module implementing it (``None``: the primitive people, built by :mod:`synthgen.assets.humans`).
BODY_MODELS: dict[str, str | None] = {
    "primitive": None,
    "anny": "synthgen.assets.bodies.anny_model",
}
#: ``--people`` default: skinned MakeHuman bodies (issue 12); ``primitive`` stays for speed and old datasets.
DEFAULT_BODY_MODEL = "anny"
#: Default age mix of anny crowds (relative weights; a preset's ``[people]`` table overrides groups).
DEFAULT_MIX: dict[str, float] = {"children": 0.1, "teens": 0.1, "adults": 0.65, "elderly": 0.15}


def check_body_model(name: str) -> str:
    """Return ``name`` if it is a known body model, else raise a one-line :class:`UsageError`."""
    if name not in BODY_MODELS:
        raise UsageError(f"--people {name!r}: unknown body model (known: {', '.join(BODY_MODELS)})")
    return name


def load(name: str) -> ModuleType:
    """The module of body model ``name`` (imported on first use; ``primitive`` has none)."""
    module = BODY_MODELS[check_body_model(name)]
    if module is None:
        raise UsageError("--people primitive: built by synthgen.assets.humans, not a body-model module")
    return importlib.import_module(module)
