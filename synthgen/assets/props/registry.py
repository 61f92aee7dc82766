"""The prop registry: every kind is declared once, with :func:`register_prop`, and built with :func:`build_prop`.

A declaration names the kind, its placement and the keys it accepts::

    @register_prop("bin", placement="point", params={"style": Choice("round", "wheelie"), "color": Color()})
    def _build_bin(spec, rng, ctx):
        ...
        return builder, lights, footprints

The builder receives a spec that :func:`validate_prop` has accepted and
returns a :class:`~synthgen.assets.props.base.MeshBuilder`, a list of
:class:`~synthgen.core.geometry.LightSpec` and a list of ``(K, 2)`` footprints.
For a ``"point"`` prop they are in the local frame (origin at the footprint
centre on the ground, front towards ``-y``) and :func:`build_prop` places them
at ``position`` / ``yaw_deg``; for a ``"segment"`` prop they are in world
coordinates already.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from synthgen.core.geometry import MATERIALS, LightSpec
from synthgen.core.labels import CLASS_NAMES
from synthgen.errors import UsageError

from .base import MeshBuilder, PropGeometry, ccw, placement_matrix
from .params import Number, Param, Point, PointList, check_table, get_num, get_vec

__all__ = ["PropKind", "register_prop", "prop_kind", "kinds", "validate_prop", "build_prop", "COMMON_PARAMS"]

#: The builder of one kind: ``(spec, rng, ctx) -> (MeshBuilder, lights, footprints)``.
Builder = Callable[[dict, np.random.Generator, str], tuple[MeshBuilder, list[LightSpec], list[np.ndarray]]]

#: Keys every prop of a placement accepts (besides ``kind``).
COMMON_PARAMS: dict[str, dict[str, Param]] = {
    "point": {
        "position": Point(required=True, doc="centre of the footprint on the ground, metres"),
        "yaw_deg": Number(doc="counter-clockwise rotation about +z, degrees; the front faces yaw_deg + 270"),
    },
    "segment": {
        "start": Point(doc="first end of a straight run, metres (with end)"),
        "end": Point(doc="second end of a straight run, metres (with start)"),
        "points": PointList(2, doc="polyline [[x, y], ...] instead of start/end, metres"),
    },
}

#: Shortest run of a segment prop, metres (shorter ones cannot hold a panel).
MIN_SEGMENT_M = 0.3


@dataclass(frozen=True)
class PropKind:
    """One registered prop kind.

    Attributes
    ----------
    name : str
        The ``kind`` value in a preset.
    placement : {"point", "segment"}
        Point props stand at ``position``; segment props run along ``start``/``end`` or ``points``.
    params : dict of str to Param
        Every key the kind accepts besides ``kind``: the placement's common keys, then its own.
    build : callable
        ``(spec, rng, ctx) -> (MeshBuilder, lights, footprints)``.
    indoor : bool
        Rooms and furniture (the indoor preset's kinds).
    scatter_spacing : float
        Default ``min_spacing`` of a ``[[scatter]]`` of this kind, metres.
    """

    name: str
    placement: str
    params: Mapping[str, Param]
    build: Builder
    indoor: bool = False
    scatter_spacing: float = 2.0


_REGISTRY: dict[str, PropKind] = {}


def register_prop(name: str, *, placement: str, params: Mapping[str, Param] | None = None, indoor: bool = False,
                  scatter_spacing: float = 2.0) -> Callable[[Builder], Builder]:
    """Decorator that registers a builder as the prop kind ``name``.

    Parameters
    ----------
    name : str
        The kind's name in presets; registering a name twice is an error.
    placement : {"point", "segment"}
        Adds the placement's common keys (:data:`COMMON_PARAMS`).
    params : dict of str to Param
        The kind's own keys.
    indoor : bool
        Lists the kind in ``INDOOR_KINDS``.
    scatter_spacing : float
        Default centre distance of scattered props of this kind, metres.
    """
    if placement not in COMMON_PARAMS:
        raise ValueError(f"prop kind {name!r}: placement must be one of {', '.join(COMMON_PARAMS)}, got {placement!r}")
    own = dict(params or {})
    clash = set(own) & (set(COMMON_PARAMS[placement]) | {"kind"})
    if clash:
        raise ValueError(f"prop kind {name!r}: {', '.join(sorted(clash))} are common keys")

    def decorate(build: Builder) -> Builder:
        if name in _REGISTRY:
            raise ValueError(f"prop kind {name!r} is registered twice")
        _REGISTRY[name] = PropKind(name, placement, {**COMMON_PARAMS[placement], **own}, build, indoor, scatter_spacing)
        return build

    return decorate


def kinds(placement: str | None = None, indoor: bool | None = None) -> tuple[str, ...]:
    """Registered kind names in registration order, optionally filtered by placement / indoor."""
    return tuple(k.name for k in _REGISTRY.values()
                 if (placement is None or k.placement == placement) and (indoor is None or k.indoor == indoor))


def prop_kind(name: str) -> PropKind:
    """The registered :class:`PropKind` called ``name``; :class:`UsageError` naming the known ones otherwise."""
    try:
        return _REGISTRY[name]
    except (KeyError, TypeError):
        raise UsageError(f"unknown prop kind {name!r} (known: {', '.join(kinds())})") from None


def table_label(where: str, spec: Mapping[str, Any]) -> str:
    """``where`` followed by the table's kind in brackets, for error messages."""
    kind = spec.get("kind", "?")
    return f"{where} ({kind if isinstance(kind, str) else '?'})"


def validate_prop(spec: dict, where: str = "prop") -> None:
    """Check one ``[[props]]`` table without building anything.

    Parameters
    ----------
    spec : dict
        The table: ``kind`` plus the keys the kind declares.
    where : str
        Prefix naming the table in messages, e.g. ``"preset scenes/x.toml: props[3]"``.

    Raises
    ------
    UsageError
        One line naming the key path and the value: an unknown kind or key, a
        missing required key, a value of the wrong type or out of range.
    """
    if not isinstance(spec, dict):
        raise UsageError(f"{where}: a prop must be a table, got {type(spec).__name__}")
    label = table_label(where, spec)
    if "kind" not in spec:
        raise UsageError(f"{where}: missing required key 'kind' (one of {', '.join(kinds())})")
    kind = spec["kind"]
    if not isinstance(kind, str) or kind not in _REGISTRY:
        raise UsageError(f"{label}: unknown prop kind {kind!r} (known: {', '.join(kinds())})")
    entry = _REGISTRY[kind]
    check_table(spec, entry.params, label, ignore=("kind",))
    if entry.placement == "segment":
        segment_points(spec, label)


def segment_points(spec: Mapping[str, Any], label: str = "prop") -> np.ndarray:
    """``(N, 2)`` polyline of a segment prop: ``points``, or ``start`` and ``end``.

    Raises :class:`UsageError` when neither (or both) are given or a run is
    shorter than :data:`MIN_SEGMENT_M`.
    """
    if "points" in spec:
        if "start" in spec or "end" in spec:
            raise UsageError(f"{label}: give either 'points' or 'start' and 'end', not both")
        pts = np.asarray([[float(p[0]), float(p[1])] for p in spec["points"]])
    else:
        for key in ("start", "end"):
            if key not in spec:
                raise UsageError(f"{label}: missing required key {key!r} (or a 'points' polyline)")
        pts = np.vstack([get_vec(spec, "start"), get_vec(spec, "end")])
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    if np.any(seg < MIN_SEGMENT_M):
        raise UsageError(f"{label}: segment shorter than {MIN_SEGMENT_M} m (points {pts.tolist()})")
    return pts


def _height(parts) -> float:
    return float(max((np.asarray(p.mesh.vertices)[:, 2].max() for p in parts), default=0.0))


def build_prop(spec: dict, rng: np.random.Generator, index: int | None = None, *, where: str | None = None) -> PropGeometry:
    """Build the prop described by one ``[[props]]`` table of a preset.

    Parameters
    ----------
    spec : dict
        ``kind`` (one of ``PROP_KINDS``) and that kind's keys.  Point props
        need ``position`` ``[x, y]`` (metres) and accept ``yaw_deg``
        (degrees); segment props need ``start`` and ``end`` or a ``points``
        polyline.  Checked with :func:`validate_prop` first.
    rng : numpy.random.Generator
        The only source of randomness (shape / colour choices).
    index : int, optional
        Index of the entry in the preset; messages then start ``props[index]``.
    where : str, optional
        Message prefix instead of the one from ``index``.

    Returns
    -------
    PropGeometry
        Parts, lights and ``(K, 2)`` footprints in world coordinates (metres).

    Raises
    ------
    UsageError
        One line naming the prop, the key path and the problem.
    """
    if where is None:
        where = f"props[{index}]" if index is not None else "prop"
    validate_prop(spec, where)
    entry = _REGISTRY[spec["kind"]]
    ctx = f"{where} ({entry.name})"
    if entry.placement == "segment":
        builder, lights, fps = entry.build(spec, rng, ctx)
        parts = builder.parts()
    else:
        pos = get_vec(spec, "position")
        yaw = math.radians(get_num(spec, "yaw_deg", 0.0))
        builder, lights_local, fps_local = entry.build(spec, rng, ctx)
        m = placement_matrix(pos[0], pos[1], yaw)
        parts = builder.parts(m)
        lights = [replace(li, position=m[:3, :3] @ np.asarray(li.position, float) + m[:3, 3],
                          direction=m[:3, :3] @ np.asarray(li.direction, float), color=np.asarray(li.color, float))
                  for li in lights_local]
        fps = [ccw(fp @ m[:2, :2].T + m[:2, 3]) for fp in fps_local]
    for p in parts:
        # builders only use the label classes and materials the renderers know
        assert p.semantic in CLASS_NAMES and p.material in MATERIALS, (entry.name, p.semantic, p.material)
    return PropGeometry(parts=parts, lights=lights, footprints=fps, height=_height(parts))
