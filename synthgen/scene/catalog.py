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

__all__ = ["PRESET_PACKAGE", "available_presets", "preset_path", "scene_mix", "MIX", "INDOOR_MIX_WEIGHT"]

#: ``--scene mix``: every shipped preset, outdoor ones weight 1 and indoor ones this weight.
MIX = "mix"
INDOOR_MIX_WEIGHT = 0.5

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


def _is_indoor(path: Path) -> bool:
    import tomllib

    try:
        with open(path, "rb") as f:
            return bool(tomllib.load(f).get("indoor", False))
    except (OSError, tomllib.TOMLDecodeError):
        return False


def scene_mix(text: str) -> dict[str, float] | None:
    """Parse ``--scene``: ``None`` for one preset (a name or a ``.toml`` path), else the mix weights.

    ``mix`` is every shipped preset (outdoor weight 1, indoor :data:`INDOOR_MIX_WEIGHT`);
    ``NAME:W,NAME:W,...`` (or ``NAME,NAME``, weight 1 each) lists presets (names or
    ``.toml`` paths) with relative weights.  Each sequence draws one preset.

    Raises
    ------
    synthgen.errors.UsageError
        One line for an unknown preset, a weight that is not a positive number, a preset
        listed twice or an empty entry.
    """
    text = str(text)
    if text == MIX:
        files = _preset_files()
        if not files:
            raise UsageError("--scene mix: no shipped presets found (broken install)")
        return {name: (INDOOR_MIX_WEIGHT if _is_indoor(path) else 1.0) for name, path in sorted(files.items())}
    if "," not in text and not (":" in text and not (text.endswith(".toml") and Path(text).is_file())):
        preset_path(text)
        return None
    weights: dict[str, float] = {}
    for entry in text.split(","):
        entry = entry.strip()
        name, weight = entry, 1.0
        if ":" in entry:
            name, _, value = entry.rpartition(":")
            try:
                weight = float(value)
            except ValueError:
                raise UsageError(f"--scene {text!r}: weight of {name!r} must be a positive number, "
                                 f"got {value!r}") from None
        if not name:
            raise UsageError(f"--scene {text!r}: empty preset name in the mix")
        if not (weight > 0 and weight < float("inf")):
            raise UsageError(f"--scene {text!r}: weight of {name!r} must be a positive number, got {weight:g}")
        if name == MIX:
            raise UsageError(f"--scene {text!r}: 'mix' cannot be part of a list")
        try:
            preset_path(name)
        except UsageError:
            known = ", ".join(available_presets()) or "none found"
            raise UsageError(f"--scene {text!r}: unknown preset {name!r} in the mix (known: {known})") from None
        if name in weights:
            raise UsageError(f"--scene {text!r}: preset {name!r} listed twice")
        weights[name] = weight
    return weights
