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
from synthgen.core.camera import MOUNTS
from synthgen.core.materials import GROUND_MATERIALS
from synthgen.scene.catalog import available_presets, preset_path, scene_mix
from synthgen.scene.schema import Preset, fill_defaults, parse

__all__ = ["available_presets", "load_preset", "load_scene", "parse_preset", "preset_path", "pick_preset"]


def parse_preset(table: dict[str, Any], where: str) -> Preset:
    """Check a preset table and return it as a typed :class:`~synthgen.scene.schema.Preset`.

    ``where`` prefixes every error message (e.g. ``"preset scenes/plaza.toml"``).
    """
    preset = parse(Preset, table, where)
    for i, spec in enumerate(preset.props):
        validate_prop(spec, f"{where}: props[{i}]")
    for i, spec in enumerate(preset.scatter):
        validate_scatter(spec, f"{where}: scatter[{i}]")
    surfaces = [("ground.material", preset.ground.material)]
    surfaces += [(f"ground.paths[{i}].material", p.material) for i, p in enumerate(preset.ground.paths)]
    if preset.far_field is not None:
        surfaces.append(("far_field.terrain", preset.far_field.terrain))
    for key, name in surfaces:
        if name not in GROUND_MATERIALS:
            raise UsageError(f"{where}: {key} must be one of {', '.join(GROUND_MATERIALS)}, got {name!r}")
    mounts = preset.camera.mounts
    if mounts is not None:
        if preset.camera.mode == "handheld":
            raise UsageError(f"{where}: camera.mounts is for mode = \"cctv\" cameras (handheld cameras have none)")
        weights = {m: getattr(mounts, m) for m in MOUNTS}
        if sum(weights.values()) <= 0:
            raise UsageError(f"{where}: camera.mounts needs a positive weight (mounts: {', '.join(MOUNTS)})")
        buildings = [s for s in (*preset.props, *preset.scatter) if s.get("kind") == "building"]
        if weights["corner"] > 0 and not buildings:
            raise UsageError(f"{where}: camera.mounts.corner = {weights['corner']:g} needs building props "
                             f"to mount on, and the preset has none")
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
    fill_defaults(Preset, table)   # the code reads the raw table: every key a preset may omit is there
    for key in ("props", "scatter", "goals"):
        table.setdefault(key, [])
    table.setdefault("crowd", {})
    table["_path"] = str(path)
    return table


def load_scene(scene: str) -> tuple[dict[str, dict[str, Any]], dict[str, float] | None]:
    """Load ``--scene``: one preset, or every preset of a mix (:func:`~synthgen.scene.catalog.scene_mix`).

    Returns
    -------
    presets : dict of str to dict
        Preset name (its ``name``) to the loaded preset (:func:`load_preset`), in mix order.
    weights : dict of str to float or None
        ``None`` for a single preset; else preset name to relative weight.
    """
    mix = scene_mix(scene)
    if mix is None:
        preset = load_preset(scene)
        return {preset["name"]: preset}, None
    presets, weights = {}, {}
    for entry, weight in mix.items():
        preset = load_preset(entry)
        if preset["name"] in presets:
            raise UsageError(f"--scene {scene!r}: two presets are named {preset['name']!r}")
        presets[preset["name"]] = preset
        weights[preset["name"]] = weight
    return presets, weights


def preset_crowd(preset: dict[str, Any], crowd: int | None = None) -> int:
    """People per sequence: ``crowd`` (``--crowd``) if given, else the preset's ``[crowd] default`` (200)."""
    return int(crowd if crowd is not None else preset.get("crowd", {}).get("default", 200))


def pick_preset(weights: dict[str, float], seed: int, sequence: int) -> str:
    """The preset of sequence ``sequence`` in a mix, from its own random stream ``[seed, 43, sequence]``."""
    import numpy as np

    names = list(weights)
    p = np.array([weights[n] for n in names], dtype=float)
    return names[int(np.random.default_rng([int(seed), 43, int(sequence)]).choice(len(names), p=p / p.sum()))]
