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

from synthgen.assets.bodies import DEFAULT_MIX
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
class MountWeights:
    """Relative weights of the camera mounts (``[camera] mounts``); absent mounts weigh 0.

    ``mast``: today's elevated CCTV (the ``[camera]`` ranges); ``pole``: a low pole looking
    almost level; ``corner``: on a building's corner; ``handheld``: an eye-level hand camera.
    """

    mast: float = 0.0
    pole: float = 0.0
    corner: float = 0.0
    handheld: float = 0.0


@dataclass(frozen=True)
class MountRanges:
    """Ranges of one camera mount (``[camera.pole]``, ``[camera.corner]``, ``[camera.handheld]``);
    unset ranges take the mount's defaults (:data:`synthgen.core.camera.MOUNT_DEFAULTS`).
    ``hfov_deg`` and ``roll_deg`` are the ``[camera]`` ones for every mount."""

    height_m: Range | None = None
    pitch_deg: Range | None = None
    distance_m: Range | None = None


@dataclass(frozen=True)
class CameraRanges:
    """Ranges the camera is sampled from; unset ranges take the sampler's defaults."""

    target: Polygon
    mode: Literal["cctv", "handheld"] = "cctv"
    region: Polygon | None = None
    height_m: Range | None = None
    pitch_deg: Range | None = None
    hfov_deg: Range | None = None
    hfov_core_deg: Range | None = None    # where most fields of view lie (synthgen.core.camera.draw_hfov)
    hfov_core_share: float = 0.0          # share of the draws in hfov_core_deg; 0: uniform over hfov_deg
    roll_deg: Range | None = None
    azimuth_deg: Range | None = None
    mounts: MountWeights | None = None
    pole: MountRanges | None = None
    corner: MountRanges | None = None
    handheld: MountRanges | None = None


@dataclass(frozen=True)
class FarField:
    """Cheap far geometry out to ``radius_m`` (``[far_field]``): a terrain ring that continues the
    ground to hills on the horizon, tree lines, scattered buildings and a town skyline."""

    radius_m: float = 2500.0
    terrain: str = "grass"
    hills_m: Range = (15.0, 60.0)
    tree_lines: int = 40
    buildings: int = 30
    town_buildings: int = 80
    town_azimuth_deg: Range = (60.0, 120.0)
    town_distance_m: Range = (700.0, 2000.0)
    town_height_m: Range = (8.0, 70.0)


@dataclass(frozen=True)
class CrowdSettings:
    """Crowd defaults: ``--crowd`` when not given, and the mix of groups."""

    default: int = 200
    queue_fraction: float = 0.25
    cluster_fraction: float = 0.45
    packed_fraction: float = 0.0
    max: int | None = None        # the most people the preset holds: caps --crowd under a --scene mix


@dataclass(frozen=True)
class PeopleMix:
    """Age mix of ``--people anny`` crowds: relative weights of the age groups
    (children 3-12 years, teens 13-17, adults 18-59, elderly 60-88); a group not given
    keeps its default weight (:data:`synthgen.assets.bodies.DEFAULT_MIX`)."""

    children: float = DEFAULT_MIX["children"]
    teens: float = DEFAULT_MIX["teens"]
    adults: float = DEFAULT_MIX["adults"]
    elderly: float = DEFAULT_MIX["elderly"]


@dataclass(frozen=True)
class CameraEffectsRanges:
    """Ranges the ``--camera cctv`` effects are drawn from, once per sequence.

    Every key is optional; an absent ``[camera_effects]`` table takes these
    defaults.  Ranges are ``[lo, hi]``; :data:`_RANGE_LIMITS` bounds them.  What
    each effect does: :mod:`synthgen.render.camera_effects` and ``docs/format.md``.
    """

    barrel: Range = (0.01, 0.06)                   # fraction the image corner is pulled in (< 0: pincushion)
    tangential: Range = (-0.0005, 0.0005)          # p1 and p2 (decentring), each drawn from this
    chromatic_aberration_px: Range = (0.3, 1.0)    # red/blue offset at the image corner, pixels
    vignetting: Range = (0.10, 0.35)               # light lost at the image corner, fraction
    full_well_e: Range = (2000.0, 6000.0)          # electrons at full scale and unit gain (shot noise)
    read_noise_e: Range = (1.0, 3.0)               # read noise, electrons rms
    exposure_target: Range = (0.08, 0.13)          # mean linear luminance auto-exposure aims for
    exposure_speed: Range = (0.25, 0.6)            # share of the exposure error corrected per frame
    white_balance_strength: Range = (0.2, 0.5)     # share of the grey-world warm/cool cast removed
    white_balance_speed: Range = (0.15, 0.4)       # share of the white-balance error corrected per frame
    white_balance_tint: Range = (-0.04, 0.04)      # the camera's own red/blue bias, log gain
    downscale: Range = (0.6, 1.0)                 # stream size / output size (then upscaled back)
    jpeg_quality: Range = (35.0, 85.0)             # JPEG quality (single frames, and codec = "jpeg")
    h264_qp: Range = (24.0, 36.0)                  # H.264 constant quantiser (sequences)
    gop_frames: Range = (8.0, 25.0)                # H.264 keyframe interval, frames
    shutter_s: Range = (0.004, 0.02)               # exposure time: moving people blur over it (RGB only)
    codec: Literal["auto", "jpeg", "h264"] = "auto"   # auto: H.264 for sequences of 2+ frames, else JPEG


@dataclass(frozen=True)
class Preset:
    """A whole preset file (see ``docs/presets.md``).

    Every reader takes the typed fields.  ``table`` is not a key of the file: it is the
    table as written (as :func:`synthgen.scene.presets.load_preset` completed it), kept only
    so that :meth:`to_dict` records the preset in ``scene.json`` with the bytes it always had.
    """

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
    camera_effects: CameraEffectsRanges = field(default_factory=CameraEffectsRanges)
    people: PeopleMix = field(default_factory=PeopleMix)
    far_field: FarField | None = None
    table: dict = field(default_factory=dict, compare=False, repr=False, metadata={"key": False})

    def to_dict(self) -> dict[str, Any]:
        """The preset as a JSON-safe table: the one it was parsed from (a copy), as ``scene.json``
        records it; a preset built in code without one records its typed fields."""
        if self.table:
            return dict(self.table)
        return _plain({f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name != "table"})

    def with_props(self, props: tuple[dict, ...]) -> "Preset":
        """This preset with ``props`` in place of its props and no ``[[scatter]]`` (scatter expanded)."""
        table = {**self.table, "props": list(props), "scatter": []} if self.table else {}
        return dataclasses.replace(self, props=tuple(props), scatter=(), table=table)


def preset_from_table(table: dict[str, Any], where: str) -> Preset:
    """The typed :class:`Preset` of a recorded table (``scene.json``), keeping ``table`` as its record."""
    return dataclasses.replace(parse(Preset, table, where), table=table)


def _plain(value: Any) -> Any:
    """Dataclasses and tuples -> dicts and lists (JSON-safe)."""
    if dataclasses.is_dataclass(value):
        return {f.name: _plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, (tuple, list)):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    return value


_LIMITS = {   # value ranges the code relies on, by key path suffix
    "crowd.default": (0, 5000),
    "crowd.queue_fraction": (0.0, 1.0),
    "crowd.cluster_fraction": (0.0, 1.0),
    "crowd.packed_fraction": (0.0, 1.0),
    "crowd.max": (1, 5000),
    "camera.hfov_core_share": (0.0, 1.0),
    "camera.mounts.mast": (0.0, 1000.0),
    "camera.mounts.pole": (0.0, 1000.0),
    "camera.mounts.corner": (0.0, 1000.0),
    "camera.mounts.handheld": (0.0, 1000.0),
    "far_field.radius_m": (300.0, 5000.0),
    "far_field.tree_lines": (0, 500),
    "far_field.buildings": (0, 500),
    "far_field.town_buildings": (0, 2000),
    "people.children": (0.0, 1000.0),
    "people.teens": (0.0, 1000.0),
    "people.adults": (0.0, 1000.0),
    "people.elderly": (0.0, 1000.0),
    "queue_direction_deg": (-720.0, 720.0),
    "lanes": (1, 20),
    "lane_spacing": (0.3, 10.0),
    "weight": (0.0, math.inf),
}


#: Every world coordinate (a polygon's points, a goal's position) lies within +-MAX_COORD_M metres.
MAX_COORD_M = 10_000.0

_POINT_LIMITS = {   # bounds of [x, y] pairs other than coordinates, by key path suffix
    "ground.size": (1.0, 2 * MAX_COORD_M),
}


_RANGE_LIMITS = {   # bounds of [lo, hi] ranges the code relies on, by key path suffix
    "camera.height_m": (0.1, 1000.0),
    "camera.pitch_deg": (-89.0, 89.0),
    "camera.hfov_deg": (1.0, 170.0),
    "camera.roll_deg": (-90.0, 90.0),
    "camera.azimuth_deg": (-720.0, 720.0),
    "camera_effects.barrel": (-0.2, 0.25),          # the mapping stays monotonic below 1/3
    "camera_effects.tangential": (-0.01, 0.01),
    "camera_effects.chromatic_aberration_px": (0.0, 5.0),
    "camera_effects.vignetting": (0.0, 0.9),
    "camera_effects.full_well_e": (100.0, 1e6),
    "camera_effects.read_noise_e": (0.0, 100.0),
    "camera_effects.exposure_target": (0.01, 0.9),
    "camera_effects.exposure_speed": (0.0, 1.0),
    "camera_effects.white_balance_strength": (0.0, 1.0),
    "camera_effects.white_balance_speed": (0.0, 1.0),
    "camera_effects.white_balance_tint": (-0.5, 0.5),
    "camera_effects.downscale": (0.1, 1.0),
    "camera_effects.jpeg_quality": (1.0, 100.0),
    "camera_effects.h264_qp": (0.0, 51.0),
    "camera_effects.gop_frames": (1.0, 1000.0),
    "camera_effects.shutter_s": (1e-5, 1.0),
    "far_field.hills_m": (0.0, 300.0),
    "far_field.town_azimuth_deg": (-360.0, 720.0),
    "far_field.town_distance_m": (250.0, 5000.0),
    "far_field.town_height_m": (2.0, 400.0),
    "camera.hfov_core_deg": (1.0, 170.0),
    "pole.height_m": (0.5, 50.0),
    "corner.height_m": (0.5, 100.0),
    "handheld.height_m": (0.3, 3.0),
    "pole.distance_m": (0.5, 500.0),
    "corner.distance_m": (0.5, 500.0),
    "handheld.distance_m": (0.5, 500.0),
    "pole.pitch_deg": (-45.0, 89.0),
    "corner.pitch_deg": (-45.0, 89.0),
    "handheld.pitch_deg": (-45.0, 89.0),
}


def parse(cls: type, data: Any, where: str, path: str = "") -> Any:
    """Build dataclass ``cls`` from the table ``data``, checking every key and type.

    ``where`` prefixes every message (``"preset scenes/x.toml"``); ``path`` is the
    key path so far.  Raises :class:`~synthgen.errors.UsageError`.
    """
    if not isinstance(data, dict):
        raise UsageError(f"{where}: {path or 'the file'} must be a table, got {_show(data)}")
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.metadata.get("key", True)}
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
        values[name] = _value(_ALIASES.get(f.type, hints[name]) if isinstance(f.type, str) else hints[name],
                              data[name], where, key)
    return cls(**values)


#: ``typing.get_type_hints`` rebuilds a bare ``tuple[float, float]`` annotation, losing which
#: alias it was (Range and Point are equal); the written annotation tells them apart.
_ALIASES = {"Range": Range, "Point": Point, "Polygon": Polygon}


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
        limits = _RANGE_LIMITS if hint is Range else _POINT_LIMITS
        bounds = [b for suffix, b in limits.items() if key == suffix or key.endswith("." + suffix)]
        if hint is Point and not bounds:
            bounds = [(-MAX_COORD_M, MAX_COORD_M)]   # a position
        for lo, hi in bounds:
            if not (lo <= min(pair) and max(pair) <= hi):
                raise UsageError(f"{where}: {key} must lie within {lo:g}..{hi:g}, got {list(value)}")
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
    points = tuple(_numbers(p, 2, where, f"{key}[{i}]", "[x, y] numbers") for i, p in enumerate(value))
    for i, point in enumerate(points):
        if max(abs(c) for c in point) > MAX_COORD_M:
            raise UsageError(f"{where}: {key}[{i}] must lie within -{MAX_COORD_M:g}..{MAX_COORD_M:g} m, "
                             f"got {list(value[i])}")
    return points


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."
