"""Scene presets: one TOML file each in ``scenes/``.

A preset declares the environment (ground, props, scattered props), the
walkable polygons where people stand, goals (gates, stage, stalls) that
queues and walkers head for, camera ranges and crowd defaults.  See
``docs/presets.md`` for the schema.
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

import numpy as np

from synthgen.errors import UsageError

#: Presets shipped with synthgen.
PRESET_DIR = Path(__file__).resolve().parents[2] / "scenes"


def available_presets() -> list[str]:
    """Names of the shipped presets."""
    return sorted(p.stem for p in PRESET_DIR.glob("*.toml"))


def preset_path(name: str) -> Path:
    """Resolve a preset name or path; raises :class:`UsageError` for unknown names."""
    candidate = Path(name)
    if candidate.suffix == ".toml" and candidate.is_file():
        return candidate
    path = PRESET_DIR / f"{name}.toml"
    if not path.is_file():
        known = ", ".join(available_presets()) or "none found"
        raise UsageError(f"--scene {name!r}: unknown preset (known: {known})")
    return path


def load_preset(name: str) -> dict[str, Any]:
    """Load and check a preset; raises :class:`UsageError` with a one-line message."""
    path = preset_path(name)
    try:
        with open(path, "rb") as f:
            preset = tomllib.load(f)
    except tomllib.TOMLDecodeError as exc:
        raise UsageError(f"preset {path}: invalid TOML ({exc})") from None
    preset.setdefault("name", path.stem)
    for key in ("ground", "walkable", "camera"):
        if key not in preset:
            raise UsageError(f"preset {path}: missing [{key}]")
    for i, area in enumerate(preset["walkable"]):
        poly = np.asarray(area.get("polygon", []), dtype=float)
        if poly.ndim != 2 or poly.shape[0] < 3 or poly.shape[1] != 2:
            raise UsageError(f"preset {path}: walkable[{i}].polygon needs at least 3 [x, y] points")
    if "target" not in preset["camera"]:
        raise UsageError(f"preset {path}: [camera] needs a target polygon")
    preset.setdefault("props", [])
    preset.setdefault("scatter", [])
    preset.setdefault("goals", [])
    preset.setdefault("crowd", {})
    preset["_path"] = str(path)
    return preset
