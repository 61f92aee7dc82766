"""Reading and checking the values of a prop's spec (one ``[[props]]`` table).

Each prop kind declares the keys it accepts as a mapping ``name -> Param``
(see :func:`synthgen.assets.props.registry.register_prop`).  A :class:`Param`
checks one value without building anything, and raises
:class:`~synthgen.errors.UsageError` with one line naming the key path and the
value, e.g. ``props[3] (tent).size[1] must be >= 1.0, got -3``.

The ``get_*`` readers are what the builders use once a spec has passed
:func:`check_table`: they only convert values and fill in defaults, so the
bounds live in one place (the declaration), not in every builder.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any, NoReturn

import numpy as np

from synthgen.errors import UsageError

__all__ = [
    "Param", "Number", "Integer", "Flag", "Choice", "Vector", "Color", "Point", "PointList",
    "check_table", "is_number",
    "get_num", "get_vec", "get_color", "get_bool", "get_choice", "get_style", "pick",
]


def is_number(value: Any) -> bool:
    """True for an int or float (numpy scalars included) that is not a bool."""
    return not isinstance(value, bool) and isinstance(value, (int, float, np.integer, np.floating))


def _fmt(bound: float) -> str:
    return repr(float(bound))


class Param:
    """One key a prop accepts.

    Parameters
    ----------
    required : bool
        The key must be present.
    doc : str
        One-line description (units included), for documentation.
    """

    #: What a valid value looks like, completing "must be ...".
    expects = "a value"

    def __init__(self, *, required: bool = False, doc: str = "") -> None:
        self.required = required
        self.doc = doc

    def check(self, value: Any, path: str) -> None:
        """Raise :class:`UsageError` naming ``path`` when ``value`` is not valid."""
        raise NotImplementedError

    def fail(self, path: str, value: Any, expects: str | None = None) -> NoReturn:
        """Raise the one-line :class:`UsageError` ``"<path> must be <expects>, got <value>"``."""
        raise UsageError(f"{path} must be {expects or self.expects}, got {value!r}")

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.expects})"


class Number(Param):
    """A finite real number in ``[lo, hi]`` (either bound optional)."""

    def __init__(self, lo: float | None = None, hi: float | None = None, **kw: Any) -> None:
        super().__init__(**kw)
        self.lo, self.hi = lo, hi
        if lo is not None and hi is not None:
            self.expects = f"a number in [{_fmt(lo)}, {_fmt(hi)}]"
        elif lo is not None:
            self.expects = f"a number >= {_fmt(lo)}"
        elif hi is not None:
            self.expects = f"a number <= {_fmt(hi)}"
        else:
            self.expects = "a number"

    def check(self, value: Any, path: str) -> None:
        if not is_number(value):
            self.fail(path, value, "a number")
        v = float(value)
        if not math.isfinite(v):
            self.fail(path, value, "finite")
        if self.lo is not None and v < self.lo:
            self.fail(path, value, f">= {_fmt(self.lo)}")
        if self.hi is not None and v > self.hi:
            self.fail(path, value, f"<= {_fmt(self.hi)}")


class Integer(Param):
    """An integer (not a bool) in ``lo..hi``."""

    def __init__(self, lo: int, hi: int, **kw: Any) -> None:
        super().__init__(**kw)
        self.lo, self.hi = lo, hi
        self.expects = f"an integer in {lo}..{hi}"

    def check(self, value: Any, path: str) -> None:
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not self.lo <= value <= self.hi:
            self.fail(path, value)


class Flag(Param):
    """``true`` or ``false``."""

    expects = "true or false"

    def check(self, value: Any, path: str) -> None:
        if not isinstance(value, bool):
            self.fail(path, value)


class Choice(Param):
    """One of a fixed set of strings."""

    def __init__(self, *options: str, **kw: Any) -> None:
        super().__init__(**kw)
        self.options = tuple(options)
        self.expects = f"one of {', '.join(map(str, self.options))}"

    def check(self, value: Any, path: str) -> None:
        if not isinstance(value, str) or value not in self.options:
            self.fail(path, value)


class Vector(Param):
    """A list of ``n`` numbers, each in ``[lo, hi]``; a bound may be one value or one per element."""

    def __init__(self, n: int, lo: float | Sequence[float] | None = None, hi: float | Sequence[float] | None = None,
                 **kw: Any) -> None:
        super().__init__(**kw)
        self.n = n
        los = lo if isinstance(lo, Sequence) else [lo] * n
        his = hi if isinstance(hi, Sequence) else [hi] * n
        self.elements = [Number(a, b) for a, b in zip(los, his)]
        self.expects = f"a list of {n} numbers"

    def check(self, value: Any, path: str) -> None:
        if not isinstance(value, (list, tuple, np.ndarray)) or len(value) != self.n:
            self.fail(path, value)
        for i, (v, elem) in enumerate(zip(value, self.elements)):
            elem.check(v, f"{path}[{i}]")


class Color(Vector):
    """An sRGB colour ``[r, g, b]``, each in ``[0, 1]``."""

    def __init__(self, **kw: Any) -> None:
        super().__init__(3, 0.0, 1.0, **kw)
        self.expects = "a list of 3 numbers in [0, 1] (sRGB)"


class Point(Vector):
    """A ground-plane point ``[x, y]`` in metres."""

    def __init__(self, **kw: Any) -> None:
        super().__init__(2, **kw)
        self.expects = "a list of 2 numbers [x, y]"


class PointList(Param):
    """A list of at least ``min_points`` ground-plane points ``[[x, y], ...]``."""

    def __init__(self, min_points: int = 2, **kw: Any) -> None:
        super().__init__(**kw)
        self.min_points = min_points
        self.expects = f"a list of at least {min_points} [x, y] points"
        self._point = Point()

    def check(self, value: Any, path: str) -> None:
        if not isinstance(value, (list, tuple)) or len(value) < self.min_points:
            self.fail(path, value)
        for i, p in enumerate(value):
            self._point.check(p, f"{path}[{i}]")


def check_table(table: Mapping[str, Any], params: Mapping[str, Param], path: str, *, ignore: Sequence[str] = (),
                key_path: str | None = None) -> None:
    """Check a table against its declared ``params``: no unknown key, required keys present, values valid.

    Parameters
    ----------
    table : mapping
        The spec (or a nested table of it).
    params : mapping of str to Param
        Every key the table accepts.
    path : str
        Prefix of the error messages, e.g. ``"props[3] (tent)"``.
    ignore : sequence of str
        Keys that are allowed but checked elsewhere (e.g. ``kind``).
    key_path : str, optional
        Prefix of a value's path (default ``path``); ``"<key_path>.<key>"`` names the value.

    Raises
    ------
    UsageError
        On the first problem, in the table's key order.
    """
    key_path = path if key_path is None else key_path
    for key in table:
        if key not in params and key not in ignore:
            known = ", ".join(sorted([*params, *ignore]))
            raise UsageError(f"{path}: unknown key {key!r} (known: {known})")
    for key, param in params.items():
        if key in table:
            param.check(table[key], f"{key_path}.{key}")
        elif param.required:
            raise UsageError(f"{path}: missing required key {key!r}")


# ------------------------------------------------------------------ readers
# The builders run on checked specs only, so these convert and fill in defaults.
# A default is an already evaluated argument: the random draws behind it
# happen whether or not the key is given, which keeps the draw order fixed.

def get_num(spec: Mapping[str, Any], key: str, default: float | None = None) -> float:
    """``spec[key]`` (or ``default``) as a float."""
    return float(spec[key]) if key in spec else float(default)


def get_vec(spec: Mapping[str, Any], key: str, default: Sequence[float] | None = None) -> np.ndarray:
    """``spec[key]`` (or ``default``) as a float array."""
    if key not in spec:
        return np.asarray(default, dtype=float)
    return np.array([float(v) for v in spec[key]], dtype=float)


def get_color(spec: Mapping[str, Any], key: str, default: Sequence[float]) -> tuple[float, ...]:
    """``spec[key]`` (or ``default``) as an sRGB tuple."""
    if key not in spec:
        return tuple(float(c) for c in default)
    return tuple(get_vec(spec, key))


def get_bool(spec: Mapping[str, Any], key: str, default: bool) -> bool:
    """``spec[key]`` (or ``default``) as a bool."""
    return spec[key] if key in spec else bool(default)


def pick(rng: np.random.Generator, seq: Sequence[Any]) -> Any:
    """One element of ``seq``, uniformly (one ``rng.integers`` draw)."""
    return seq[int(rng.integers(len(seq)))]


def get_choice(spec: Mapping[str, Any], key: str, options: Sequence[Any], rng: np.random.Generator) -> Any:
    """``spec[key]``, else a uniform pick from ``options`` (a draw only when the key is absent)."""
    return spec[key] if key in spec else pick(rng, options)


def get_style(spec: Mapping[str, Any], options: Sequence[str], rng: np.random.Generator,
              weights: Sequence[float] | None = None) -> str:
    """``spec["style"]``, else a (weighted) random pick from ``options``."""
    if "style" in spec:
        return spec["style"]
    p = None if weights is None else np.asarray(weights, float) / float(np.sum(weights))
    return str(options[int(rng.choice(len(options), p=p))])
