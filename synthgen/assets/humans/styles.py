"""The discrete options of a person's look, their validation, and the topology :class:`Style`."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from synthgen.errors import UsageError

HAIR_STYLES: tuple[str, ...] = ("short", "long", "bald", "ponytail")
TOP_PATTERNS: tuple[str, ...] = ("plain", "stripes", "checks")
SLEEVES: tuple[str, ...] = ("short", "long")
BOTTOM_STYLES: tuple[str, ...] = ("trousers", "shorts", "skirt")
ACCESSORIES: tuple[str, ...] = ("cap", "backpack", "bag")


def check_choice(name: str, value: str, allowed: tuple[str, ...]) -> None:
    """Raise :class:`~synthgen.errors.UsageError` unless ``value`` is one of ``allowed``."""
    if value not in allowed:
        raise UsageError(f"{name}={value!r}; expected one of {allowed}")


@dataclass(frozen=True)
class Style:
    """The discrete part of an :class:`~.appearance.Appearance`: it alone fixes the mesh topology.

    Hashable, so that lofted templates can be cached per style.
    """

    hair_style: str
    top_pattern: str
    sleeves: str
    bottom_style: str
    accessories: tuple[str, ...]

    @classmethod
    def of(cls, appearance: Any) -> "Style":
        """The style of an :class:`~.appearance.Appearance` (any object with the same fields)."""
        a = appearance
        return cls(a.hair_style, a.top_pattern, a.sleeves, a.bottom_style, tuple(a.accessories))
