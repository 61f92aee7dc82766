"""Loading scene presets: one TOML file each in ``scenes/`` (see ``docs/presets.md``).

A preset declares the environment (ground, props, scattered props), the
walkable polygons where people stand, goals (gates, stage, stalls) that
queues and walkers head for, camera ranges and crowd defaults.

:func:`load_preset` parses the file against the typed schema
(:mod:`synthgen.scene.schema`) and the prop registry, so any unknown key or
wrong type, at any level, is one :class:`~synthgen.errors.UsageError` line
naming the file and the key path, before anything is rendered.
"""

from __future__ import annotations

import tomllib
from typing import Any

from synthgen.assets.props import validate_prop, validate_scatter
from synthgen.errors import UsageError
from synthgen.scene.catalog import available_presets, preset_path
from synthgen.scene.schema import Preset, parse

__all__ = ["available_presets", "load_preset", "parse_preset", "preset_path"]


def parse_preset(table: dict[str, Any], where: str) -> Preset:
    """Check a preset table and return it as a typed :class:`~synthgen.scene.schema.Preset`.

    ``where`` prefixes every error message (e.g. ``"preset scenes/plaza.toml"``).
    """
    preset = parse(Preset, table, where)
    for i, spec in enumerate(preset.props):
        validate_prop(spec, f"{where}: props[{i}]")
    for i, spec in enumerate(preset.scatter):
        validate_scatter(spec, f"{where}: scatter[{i}]")
    return preset


def load_preset(name: str) -> dict[str, Any]:
    """Load and check the preset ``name`` (a shipped name or a ``.toml`` path).

    Returns
    -------
    dict
        The preset table as written in the file, with the ``name`` (default: the
        file's stem), ``props``, ``scatter``, ``goals`` and ``crowd`` keys always
        present.  It is what a scene saves in ``scene.json``; the typed view of
        the same data is :func:`parse_preset`.

    Raises
    ------
    UsageError
        Unknown preset, invalid TOML, or any key or value the schema refuses.
    """
    path = preset_path(name)
    try:
        with open(path, "rb") as f:
            table = tomllib.load(f)
    except tomllib.TOMLDecodeError as exc:
        raise UsageError(f"preset {path}: invalid TOML ({exc})") from None
    except OSError as exc:
        raise UsageError(f"preset {path}: cannot read ({exc.strerror})") from None
    table.setdefault("name", path.stem)
    parse_preset(table, f"preset {path}")
    for key in ("props", "scatter", "goals"):
        table.setdefault(key, [])
    table.setdefault("crowd", {})
    table["_path"] = str(path)
    return table
