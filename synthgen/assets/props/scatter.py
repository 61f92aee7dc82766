"""``[[scatter]]`` tables: N point props of one kind at random inside a region.

A scatter table has its own keys (:data:`SCATTER_PARAMS`) and may carry any
key of its kind, copied to every prop.  A numeric key given as ``[lo, hi]``
(e.g. ``height = [5.0, 11.0]``) is sampled uniformly per prop, and ``size``
may be ``[[wlo, whi], [dlo, dhi], [hlo, hhi]]``.  :func:`validate_scatter`
checks the table, including what its expansion will give each prop, before
anything is drawn.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from synthgen.core.polygons import points_in_polygon, polygon_area
from synthgen.errors import UsageError

from .params import Integer, Number, Param, PointList, Vector, check_table, get_num, get_vec, is_number
from .registry import kinds, prop_kind, table_label

__all__ = ["SCATTER_PARAMS", "scatter_specs", "validate_scatter"]

#: Keys of the scatter table itself (the kind's own keys come on top).
SCATTER_PARAMS: dict[str, Param] = {
    "count": Integer(0, 100_000, required=True, doc="props to place (fewer when the region is too crowded)"),
    "region": PointList(3, required=True, doc="polygon [[x, y], ...] the centres lie in, metres"),
    "min_spacing": Number(0.0, doc="minimum distance between centres, metres (default per kind)"),
    "margin": Number(0.0, doc="minimum distance of a centre from the region's boundary, metres (default 0.5)"),
    "yaw_deg": Vector(2, doc="[lo, hi] range of the random yaw, degrees (default [0, 360])"),
}
# the scatter places each prop itself: these keys of the kind are not copied
_PLACED_KEYS = ("position", "yaw_deg")


def _expansion(key: str, value: Any) -> str:
    """How a copied key expands per prop: ``"ranges"`` (size per element), ``"range"`` (one number) or ``"copy"``."""
    if key == "size" and isinstance(value, (list, tuple)) and value and all(isinstance(v, (list, tuple)) for v in value):
        return "ranges"
    if key != "color" and isinstance(value, (list, tuple)) and len(value) == 2 and all(is_number(v) for v in value):
        return "range"
    return "copy"


def validate_scatter(spec: dict, where: str = "scatter") -> None:
    """Check one ``[[scatter]]`` table without drawing or building anything.

    Parameters
    ----------
    spec : dict
        ``kind`` (a point kind), ``count``, ``region`` and optional
        ``min_spacing``, ``margin``, ``yaw_deg`` range, plus keys of the kind.
    where : str
        Prefix naming the table in messages, e.g. ``"preset scenes/x.toml: scatter[0]"``.

    Raises
    ------
    UsageError
        One line naming the key path and the value.  A copied key is checked
        as each prop will receive it (a ``[lo, hi]`` range must suit a number
        key, both ends in its bounds).
    """
    if not isinstance(spec, dict):
        raise UsageError(f"{where}: a scatter must be a table, got {type(spec).__name__}")
    label = table_label(where, spec)
    if "kind" not in spec:
        raise UsageError(f"{where}: missing required key 'kind' (one of {', '.join(kinds(placement='point'))})")
    name = spec["kind"]
    if not isinstance(name, str) or name not in kinds(placement="point"):
        raise UsageError(f"{label}: scatter kind must be a point prop ({', '.join(kinds(placement='point'))}), got {name!r}")
    entry = prop_kind(name)
    own = {k: p for k, p in entry.params.items() if k not in _PLACED_KEYS}
    # the scatter's own keys first, then the kind's keys as the scatter hands them on
    check_table({k: v for k, v in spec.items() if k in SCATTER_PARAMS or k == "kind"}, SCATTER_PARAMS, label,
                ignore=("kind",))
    extra = {k: v for k, v in spec.items() if k not in SCATTER_PARAMS and k != "kind"}
    for key in extra:
        if key not in own:
            known = ", ".join(sorted([*SCATTER_PARAMS, *own, "kind"]))
            raise UsageError(f"{label}: unknown key {key!r} (known: {known})")
    if polygon_area(np.asarray(spec["region"], dtype=float)) < 1e-6:
        raise UsageError(f"{label}.region must be a polygon of at least 3 [x, y] points with positive area, "
                         f"got {spec['region']!r}")
    for key, param in own.items():
        path = f"{label}.{key}"
        if key not in extra:
            if param.required:
                raise UsageError(f"{label}: missing required key {key!r}")
            continue
        value = extra[key]
        mode = _expansion(key, value)
        if mode == "copy":
            param.check(value, path)
        elif mode == "range":
            if not isinstance(param, Number):
                raise UsageError(f"{path}: a [lo, hi] range is sampled to one number per prop, but {key} must be "
                                 f"{param.expects}, got {value!r}")
            for i, end in enumerate(value):
                param.check(end, f"{path}[{i}]")
        else:
            if not isinstance(param, Vector) or len(value) != param.n:
                raise UsageError(f"{path}: per-element [lo, hi] ranges must give {param.expects}, got {value!r}")
            for i, (rng_i, elem) in enumerate(zip(value, param.elements)):
                if len(rng_i) != 2:
                    raise UsageError(f"{path}[{i}] must be a [lo, hi] range, got {rng_i!r}")
                for j, end in enumerate(rng_i):
                    elem.check(end, f"{path}[{i}][{j}]")


def _dist_to_edges(p: np.ndarray, poly: np.ndarray) -> float:
    a = poly
    b = np.roll(poly, -1, axis=0)
    ab = b - a
    t = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-12), 0, 1)
    proj = a + ab * t[:, None]
    return float(np.min(np.linalg.norm(proj - p, axis=1)))


def scatter_specs(scatter: dict, rng: np.random.Generator, index: int | None = None, *,
                  where: str | None = None) -> list[dict]:
    """Expand one ``[[scatter]]`` table into point-prop specs inside its region.

    Parameters
    ----------
    scatter : dict
        ``kind`` (a point kind), ``count``, ``region`` (polygon ``[[x, y],
        ...]``, metres), optional ``min_spacing`` (metres between centres,
        default per kind), ``margin`` (minimum distance of a centre from the
        region boundary, default 0.5 m), ``yaw_deg`` (``[lo, hi]`` degrees,
        default ``[0, 360]``).  Any other key of the kind is copied to every
        spec, sampled per prop when given as a range (see the module notes).
        Checked with :func:`validate_scatter` first.
    rng : numpy.random.Generator
        Source of the positions, yaws and sampled values.
    index : int, optional
        Index of the table in the preset; messages then start ``scatter[index]``.
    where : str, optional
        Message prefix instead of the one from ``index``.

    Returns
    -------
    list of dict
        Up to ``count`` prop specs (rejection sampling: fewer when the region
        is too crowded), each with ``kind``, ``position`` ``[x, y]`` and ``yaw_deg``.

    Raises
    ------
    UsageError
        One line naming the key path and the value.
    """
    if where is None:
        where = f"scatter[{index}]" if index is not None else "scatter"
    validate_scatter(scatter, where)
    kind = scatter["kind"]
    count = scatter["count"]
    region = np.asarray(scatter["region"], dtype=float)
    spacing = get_num(scatter, "min_spacing", prop_kind(kind).scatter_spacing)
    margin = get_num(scatter, "margin", 0.5)
    yaw_range = get_vec(scatter, "yaw_deg", (0.0, 360.0))
    lo, hi = region.min(0), region.max(0)
    placed: list[np.ndarray] = []
    out: list[dict] = []
    attempts = 0
    while len(out) < count and attempts < 200 * max(1, count):
        attempts += 1
        p = rng.uniform(lo, hi)
        if not points_in_polygon(p, region)[0] or (margin > 0 and _dist_to_edges(p, region) < margin):
            continue
        if placed and np.min(np.linalg.norm(np.asarray(placed) - p, axis=1)) < spacing:
            continue
        placed.append(p)
        spec = {"kind": kind, "position": [float(p[0]), float(p[1])], "yaw_deg": float(rng.uniform(*yaw_range))}
        for key, val in scatter.items():
            if key in SCATTER_PARAMS or key == "kind":
                continue
            mode = _expansion(key, val)
            if mode == "ranges":
                spec["size"] = [float(rng.uniform(float(a), float(b_))) for a, b_ in val]
            elif mode == "range":
                spec[key] = float(rng.uniform(float(val[0]), float(val[1])))
            else:
                spec[key] = val
        out.append(spec)
    return out
