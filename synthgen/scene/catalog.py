"""Where the shipped scene presets live, for editable and wheel installs alike.

The presets are the ``*.toml`` files of the top-level ``scenes/`` folder of the
repository, the one place where they are read and added.  ``pyproject.toml``
installs that folder as the data package :mod:`synthgen.scenes`: a wheel copies
the files into ``site-packages/synthgen/scenes/``, an editable install maps the
package onto ``scenes/`` itself.  This module finds them through
:mod:`importlib.resources`, so neither case depends on where the source tree is.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from synthgen.errors import UsageError

__all__ = ["PRESET_PACKAGE", "available_presets", "preset_path"]

#: The data package that holds the shipped presets (the ``scenes/`` folder).
PRESET_PACKAGE = "synthgen.scenes"


def _preset_files() -> dict[str, Path]:
    """Map each shipped preset name to its file.

    Returns
    -------
    dict of str to pathlib.Path
        Name (the file stem) to the ``.toml`` file on disk; empty when the
        data package is missing (a broken install).
    """
    try:
        root = resources.files(PRESET_PACKAGE)
    except ModuleNotFoundError:
        return {}
    found: dict[str, Path] = {}
    for entry in root.iterdir():
        if entry.name.endswith(".toml") and entry.is_file():
            # presets are installed as plain files (wheel or editable), never zipped:
            # as_file() then yields the file's own path and deletes nothing on exit
            with resources.as_file(entry) as path:
                found[entry.name[: -len(".toml")]] = Path(path)
    return found


def available_presets() -> list[str]:
    """Names of the presets shipped with synthgen.

    Returns
    -------
    list of str
        Sorted preset names, each usable as ``--scene NAME`` (for example
        ``["festival_entrance", "indoor_room", "plaza"]``).
    """
    return sorted(_preset_files())


def preset_path(name: str) -> Path:
    """Resolve a preset name, or a path to a preset file, to the file.

    Parameters
    ----------
    name : str
        The name of a shipped preset (see :func:`available_presets`), or the
        path of an existing ``.toml`` file, which is returned unchanged.

    Returns
    -------
    pathlib.Path
        The preset's TOML file.

    Raises
    ------
    synthgen.errors.UsageError
        When ``name`` is neither an existing ``.toml`` file nor a shipped
        preset; the one-line message lists the known presets, e.g.
        ``--scene 'x': unknown preset (known: festival_entrance, indoor_room, plaza)``.
    """
    candidate = Path(name)
    if candidate.suffix == ".toml" and candidate.is_file():
        return candidate
    files = _preset_files()
    if name in files:
        return files[name]
    known = ", ".join(sorted(files)) or "none found"
    raise UsageError(f"--scene {name!r}: unknown preset (known: {known})")
