"""The preset schema, declared once as typed dataclasses, and its strict parser.

:func:`parse` turns a TOML table into these classes and refuses, with one line
naming the file and the key path, any key the schema does not declare and any
value of the wrong type or shape::

    preset scenes/x.toml: camera.pitch_deg must be [lo, hi] numbers, got 'steep'
    preset scenes/x.toml: unknown key 'colour' (known: camera, crowd, ...)

Props and scatter tables are checked by the prop registry
(:func:`synthgen.assets.props.validate_prop`), which knows each kind's parameters.
Units: metres and degrees, z-up world, ground at z = 0.
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from dataclasses import dataclass, field
from typing import Any, Literal

from synthgen.errors import UsageError

#: A ground polygon: at least three [x, y] points, metres.
Polygon = tuple[tuple[float, float], ...]
#: A closed interval [lo, hi] a value is sampled from.
Range = tuple[float, float]
Point = tuple[float, float]


@dataclass(frozen=True)
class GroundPatch:
    """A patch of another ground material (a path, a square)."""

    polygon: Polygon
    material: str = "dirt"


@dataclass(frozen=True)
class Ground:
    """The ground plane, centred on the origin."""

    size: Point = (160.0, 160.0)
    material: str = "grass"
    paths: tuple[GroundPatch, ...] = ()


@dataclass(frozen=True)
class WalkableArea:
    """A polygon where people may stand, clear of every prop footprint."""

    polygon: Polygon
    weight: float = 1.0


@dataclass(frozen=True)
class Goal:
    """Where queues form (``gate``) and walkers head (``stage``, ``stall``, ``exit``)."""

    kind: Literal["gate", "stage", "stall", "exit"]
    position: Point
    queue_direction_deg: float = 270.0
    lanes: int = 3
    lane_spacing: float = 1.6


@dataclass(frozen=True)
class CameraRanges:
    """Ranges the camera is sampled from; unset ranges take the sampler's defaults."""

    target: Polygon
    mode: Literal["cctv", "handheld"] = "cctv"
    region: Polygon | None = None
    height_m: Range | None = None
    pitch_deg: Range | None = None
    hfov_deg: Range | None = None
    roll_deg: Range | None = None
    azimuth_deg: Range | None = None


@dataclass(frozen=True)
class CrowdSettings:
    """Crowd defaults: ``--crowd`` when not given, and the mix of groups."""

    default: int = 200
    queue_fraction: float = 0.25
    cluster_fraction: float = 0.45


@dataclass(frozen=True)
class Preset:
    """A whole preset file (see ``docs/presets.md``)."""

    name: str
    ground: Ground
    walkable: tuple[WalkableArea, ...]
    camera: CameraRanges
    description: str = ""
    indoor: bool = False
    goals: tuple[Goal, ...] = ()
    props: tuple[dict, ...] = ()
    scatter: tuple[dict, ...] = ()
    crowd: CrowdSettings = field(default_factory=CrowdSettings)


_LIMITS = {   # value ranges the code relies on, by key path suffix
    "crowd.default": (0, 5000),
    "crowd.queue_fraction": (0.0, 1.0),
    "crowd.cluster_fraction": (0.0, 1.0),
    "lanes": (1, 20),
    "lane_spacing": (0.3, 10.0),
    "weight": (0.0, math.inf),
}


def parse(cls: type, data: Any, where: str, path: str = "") -> Any:
    """Build dataclass ``cls`` from the table ``data``, checking every key and type.

    ``where`` prefixes every message (``"preset scenes/x.toml"``); ``path`` is the
    key path so far.  Raises :class:`~synthgen.errors.UsageError`.
    """
    if not isinstance(data, dict):
        raise UsageError(f"{where}: {path or 'the file'} must be a table, got {_show(data)}")
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(data) - set(fields))
    if unknown:
        at = f"{path}: " if path else ""
        raise UsageError(f"{where}: {at}unknown key {unknown[0]!r} (known: {', '.join(sorted(fields))})")
    values = {}
    for name, f in fields.items():
        key = f"{path}.{name}" if path else name
        if name not in data:
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                raise UsageError(f"{where}: missing {'[' + key + ']' if _is_table(hints[name]) else key!r}")
            continue
        values[name] = _value(hints[name], data[name], where, key)
    return cls(**values)


def _is_table(hint: Any) -> bool:
    return dataclasses.is_dataclass(hint)


def _value(hint: Any, value: Any, where: str, key: str) -> Any:
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        (inner,) = [a for a in args if a is not type(None)]
        return _value(inner, value, where, key)
    if dataclasses.is_dataclass(hint):
        return parse(hint, value, where, key)
    if origin is Literal:
        if value not in args:
            raise UsageError(f"{where}: {key} must be one of {', '.join(map(repr, args))}, got {_show(value)}")
        return value
    if hint is Polygon:
        return _polygon(value, where, key)
    if hint in (Range, Point):
        pair = _numbers(value, 2, where, key, "[lo, hi] numbers" if hint is Range else "[x, y] numbers")
        if hint is Range and pair[0] > pair[1]:
            raise UsageError(f"{where}: {key} must be [lo, hi] with lo <= hi, got {list(value)}")
        return pair
    if origin is tuple and len(args) == 2 and args[1] is Ellipsis:
        if not isinstance(value, list):
            raise UsageError(f"{where}: {key} must be a list of tables, got {_show(value)}")
        return tuple(_value(args[0], item, where, f"{key}[{i}]") for i, item in enumerate(value))
    if hint is dict:
        if not isinstance(value, dict):
            raise UsageError(f"{where}: {key} must be a table, got {_show(value)}")
        return value
    if hint is bool:
        if not isinstance(value, bool):
            raise UsageError(f"{where}: {key} must be true or false, got {_show(value)}")
        return value
    if hint is str:
        if not isinstance(value, str):
            raise UsageError(f"{where}: {key} must be a string, got {_show(value)}")
        return value
    if hint in (int, float):
        ok = isinstance(value, int) if hint is int else isinstance(value, (int, float))
        if isinstance(value, bool) or not ok or not math.isfinite(value):
            raise UsageError(f"{where}: {key} must be {'an integer' if hint is int else 'a number'}, "
                             f"got {_show(value)}")
        for suffix, (lo, hi) in _LIMITS.items():
            if (key == suffix or key.endswith("." + suffix)) and not lo <= value <= hi:
                raise UsageError(f"{where}: {key} must lie in {lo}..{hi}, got {value}")
        return hint(value)
    raise TypeError(f"schema type {hint!r} of {key} has no parser")  # pragma: no cover - a schema bug


def _numbers(value: Any, n: int, where: str, key: str, what: str) -> tuple[float, ...]:
    if (not isinstance(value, list) or len(value) != n
            or not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in value)):
        raise UsageError(f"{where}: {key} must be {what}, got {_show(value)}")
    return tuple(float(v) for v in value)


def _polygon(value: Any, where: str, key: str) -> Polygon:
    if not isinstance(value, list) or len(value) < 3:
        raise UsageError(f"{where}: {key} needs at least 3 [x, y] points, got {_show(value)}")
    return tuple(_numbers(p, 2, where, f"{key}[{i}]", "[x, y] numbers") for i, p in enumerate(value))


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."
