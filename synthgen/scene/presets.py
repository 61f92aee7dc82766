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

from synthgen.render.config import ConfigError

#: Presets shipped with synthgen.
PRESET_DIR = Path(__file__).resolve().parents[2] / "scenes"


def available_presets() -> list[str]:
    """Names of the shipped presets."""
    return sorted(p.stem for p in PRESET_DIR.glob("*.toml"))


def preset_path(name: str) -> Path:
    """Resolve a preset name or path; raises :class:`ConfigError` for unknown names."""
    candidate = Path(name)
    if candidate.suffix == ".toml" and candidate.is_file():
        return candidate
    path = PRESET_DIR / f"{name}.toml"
    if not path.is_file():
        known = ", ".join(available_presets()) or "none found"
        raise ConfigError(f"--scene {name!r}: unknown preset (known: {known})")
    return path


def load_preset(name: str) -> dict[str, Any]:
    """Load and check a preset; raises :class:`ConfigError` with a one-line message."""
    path = preset_path(name)
    try:
        with open(path, "rb") as f:
            preset = tomllib.load(f)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"preset {path}: invalid TOML ({exc})") from None
    preset.setdefault("name", path.stem)
    for key in ("ground", "walkable", "camera"):
        if key not in preset:
            raise ConfigError(f"preset {path}: missing [{key}]")
    for i, area in enumerate(preset["walkable"]):
        poly = np.asarray(area.get("polygon", []), dtype=float)
        if poly.ndim != 2 or poly.shape[0] < 3 or poly.shape[1] != 2:
            raise ConfigError(f"preset {path}: walkable[{i}].polygon needs at least 3 [x, y] points")
    if "target" not in preset["camera"]:
        raise ConfigError(f"preset {path}: [camera] needs a target polygon")
    preset.setdefault("props", [])
    preset.setdefault("scatter", [])
    preset.setdefault("goals", [])
    preset.setdefault("crowd", {})
    preset["_path"] = str(path)
    return preset


def polygon_area(poly: np.ndarray) -> float:
    """Unsigned area of a simple (K, 2) polygon, square metres."""
    x, y = np.asarray(poly, dtype=float).T
    return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


def points_in_polygon(points: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """(N,) bool: which (N, 2) points lie inside the simple (K, 2) polygon (even-odd rule)."""
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    poly = np.asarray(poly, dtype=float)
    x, y = points[:, 0:1], points[:, 1:2]
    x0, y0 = poly[:, 0], poly[:, 1]
    x1, y1 = np.roll(x0, -1), np.roll(y0, -1)
    with np.errstate(divide="ignore", invalid="ignore"):
        crosses = ((y0 > y) != (y1 > y)) & (x < (x1 - x0) * (y - y0) / (y1 - y0) + x0)
    return (np.count_nonzero(crosses, axis=1) % 2) == 1


def sample_in_polygon(poly: np.ndarray, n: int, rng: np.random.Generator) -> np.ndarray:
    """(n, 2) points uniform inside ``poly`` (rejection sampling in its bounding box)."""
    poly = np.asarray(poly, dtype=float)
    lo, hi = poly.min(axis=0), poly.max(axis=0)
    out: list[np.ndarray] = []
    count = 0
    while count < n:
        cand = rng.uniform(lo, hi, size=(max(16, 2 * (n - count)), 2))
        cand = cand[points_in_polygon(cand, poly)]
        out.append(cand)
        count += len(cand)
    return np.concatenate(out)[:n]
