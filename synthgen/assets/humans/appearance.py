"""What a person looks like (:class:`Appearance`), the colour palettes, and :func:`sample_appearance`."""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields
from typing import Any

import numpy as np

from synthgen.errors import UsageError

from .styles import ACCESSORIES, BOTTOM_STYLES, HAIR_STYLES, SLEEVES, TOP_PATTERNS, check_choice

#: An sRGB colour, components in [0, 1].
RGB = tuple[float, float, float]

_COLOUR_FIELDS = ("skin", "hair_color", "top_color", "top_pattern_color", "bottom_color", "shoe_color",
                  "accessory_color")


def to_rgb(value: Any) -> RGB:
    """The first three components of ``value`` as floats clipped to [0, 1].

    Raises
    ------
    UsageError
        If ``value`` has fewer than three components.
    """
    arr = np.clip(np.asarray(value, dtype=float).reshape(-1)[:3], 0.0, 1.0)
    if arr.shape != (3,):
        raise UsageError(f"expected 3 colour components, got {value!r}")
    return (float(arr[0]), float(arr[1]), float(arr[2]))


@dataclass
class Appearance:
    """Everything about a person that does not change over time.

    Attributes
    ----------
    height : float
        Standing height in metres (sole to top of the hair); sampled in
        [1.5, 2.0], accepted in [1.2, 2.3].
    build : float
        Girth in [0, 1]: 0 slim, 1 heavy.
    skin : (3,) tuple of float
        sRGB skin colour, components in [0, 1].
    hair_style : str
        One of :data:`HAIR_STYLES`: ``"short"``, ``"long"``, ``"bald"``,
        ``"ponytail"``.
    hair_color : (3,) tuple of float
        sRGB hair colour.
    top_color : (3,) tuple of float
        sRGB main colour of the top (shirt / jacket).
    top_pattern : str
        ``"plain"``, ``"stripes"`` (horizontal) or ``"checks"``.
    top_pattern_color : (3,) tuple of float
        sRGB second colour used by stripes and checks.
    sleeves : str
        ``"short"`` (forearms and lower upper arms bare) or ``"long"``.
    bottom_color : (3,) tuple of float
        sRGB colour of trousers / shorts / skirt.
    bottom_style : str
        ``"trousers"``, ``"shorts"`` or ``"skirt"``.
    shoe_color : (3,) tuple of float
        sRGB shoe colour.
    accessories : tuple of str
        Subset of :data:`ACCESSORIES` (``"cap"``, ``"backpack"``, ``"bag"``).
    accessory_color : (3,) tuple of float
        sRGB colour of all accessories.

    Raises
    ------
    UsageError
        For a height outside [1.2, 2.3] m, a colour without three components or an
        unknown option (``build`` is clipped to [0, 1] instead).
    """

    height: float = 1.75
    build: float = 0.4
    skin: RGB = (0.85, 0.67, 0.54)
    hair_style: str = "short"
    hair_color: RGB = (0.15, 0.10, 0.07)
    top_color: RGB = (0.20, 0.35, 0.65)
    top_pattern: str = "plain"
    top_pattern_color: RGB = (0.95, 0.95, 0.95)
    sleeves: str = "short"
    bottom_color: RGB = (0.15, 0.20, 0.35)
    bottom_style: str = "trousers"
    shoe_color: RGB = (0.10, 0.10, 0.10)
    accessories: tuple[str, ...] = ()
    accessory_color: RGB = (0.20, 0.20, 0.20)

    def __post_init__(self) -> None:
        self.height = float(self.height)
        self.build = float(np.clip(self.build, 0.0, 1.0))
        if not 1.2 <= self.height <= 2.3:
            raise UsageError(f"height {self.height} m is outside [1.2, 2.3]")
        for name in _COLOUR_FIELDS:
            setattr(self, name, to_rgb(getattr(self, name)))
        check_choice("hair_style", self.hair_style, HAIR_STYLES)
        check_choice("top_pattern", self.top_pattern, TOP_PATTERNS)
        check_choice("sleeves", self.sleeves, SLEEVES)
        check_choice("bottom_style", self.bottom_style, BOTTOM_STYLES)
        acc = tuple(str(a) for a in self.accessories)
        for a in acc:
            check_choice("accessories", a, ACCESSORIES)
        # canonical order, no duplicates
        self.accessories = tuple(a for a in ACCESSORIES if a in acc)

    def to_dict(self) -> dict[str, Any]:
        """Return a JSON-safe dict (floats, strings and lists only)."""
        out = {}
        for key, value in asdict(self).items():
            if isinstance(value, (tuple, list)):
                value = [float(v) if not isinstance(v, str) else v for v in value]
            out[key] = value
        return out

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> "Appearance":
        """Inverse of :meth:`to_dict`; unknown keys raise ``KeyError``."""
        names = {f.name for f in fields(cls)}
        unknown = set(d) - names
        if unknown:
            raise KeyError(f"unknown Appearance fields: {sorted(unknown)}")
        kwargs = {k: (tuple(v) if isinstance(v, list) else v) for k, v in d.items()}
        return cls(**kwargs)


# palettes (sRGB) -----------------------------------------------------------

# light .. dark, roughly spanning the Fitzpatrick range.
_SKIN_TONES = np.array([
    [0.98, 0.87, 0.79],
    [0.95, 0.80, 0.69],
    [0.90, 0.72, 0.60],
    [0.82, 0.63, 0.49],
    [0.73, 0.53, 0.38],
    [0.62, 0.43, 0.30],
    [0.50, 0.34, 0.23],
    [0.38, 0.25, 0.17],
    [0.28, 0.19, 0.13],
])
_HAIR_NATURAL = np.array([
    [0.05, 0.04, 0.04],  # black
    [0.12, 0.08, 0.06],  # dark brown
    [0.25, 0.16, 0.10],  # brown
    [0.42, 0.29, 0.18],  # light brown
    [0.72, 0.58, 0.36],  # blonde
    [0.88, 0.78, 0.55],  # light blonde
    [0.50, 0.22, 0.10],  # auburn / red
    [0.55, 0.55, 0.55],  # grey
    [0.85, 0.85, 0.83],  # white
])
_HAIR_NATURAL_P = np.array([0.30, 0.24, 0.14, 0.08, 0.07, 0.03, 0.05, 0.06, 0.03])
_HAIR_DYED = np.array([[0.95, 0.35, 0.65], [0.25, 0.45, 0.90], [0.30, 0.75, 0.45], [0.60, 0.30, 0.80]])
_NEUTRALS = np.array([
    [0.06, 0.06, 0.07],  # black
    [0.93, 0.93, 0.91],  # white
    [0.50, 0.50, 0.50],  # grey
    [0.28, 0.28, 0.30],  # charcoal
    [0.12, 0.16, 0.32],  # navy
    [0.76, 0.69, 0.55],  # beige
    [0.33, 0.36, 0.20],  # olive
    [0.40, 0.26, 0.16],  # brown
    [0.55, 0.10, 0.14],  # maroon
    [0.30, 0.45, 0.65],  # denim-ish blue
])
_COLOURS = np.array([
    [0.80, 0.12, 0.12],  # red
    [0.12, 0.45, 0.22],  # green
    [0.15, 0.35, 0.75],  # blue
    [0.90, 0.75, 0.20],  # mustard
    [0.55, 0.70, 0.85],  # light blue
    [0.85, 0.55, 0.60],  # pink
    [0.35, 0.20, 0.45],  # purple
])
_FESTIVAL = np.array([
    [0.95, 0.95, 0.10],  # neon yellow
    [1.00, 0.20, 0.60],  # hot pink
    [1.00, 0.50, 0.05],  # orange
    [0.10, 0.85, 0.90],  # cyan
    [0.55, 0.95, 0.15],  # lime
    [0.60, 0.20, 0.90],  # violet
    [0.95, 0.10, 0.20],  # bright red
])
_BOTTOMS = np.array([
    [0.18, 0.25, 0.42],  # dark denim
    [0.32, 0.45, 0.62],  # mid denim
    [0.55, 0.65, 0.78],  # light denim
    [0.07, 0.07, 0.08],  # black
    [0.70, 0.62, 0.45],  # khaki
    [0.40, 0.40, 0.42],  # grey
    [0.13, 0.15, 0.25],  # navy
    [0.30, 0.33, 0.20],  # olive
    [0.45, 0.30, 0.20],  # brown
])
_SHOES = np.array([
    [0.06, 0.06, 0.06],
    [0.92, 0.92, 0.90],
    [0.35, 0.22, 0.13],
    [0.45, 0.45, 0.47],
    [0.20, 0.22, 0.35],
    [0.80, 0.15, 0.15],
])
_SHOES_P = np.array([0.38, 0.27, 0.13, 0.10, 0.07, 0.05])


def _jitter_colour(rgb: np.ndarray, rng: np.random.Generator, amount: float) -> RGB:
    """``rgb`` with a random overall brightness change and a smaller per-channel shift (sd ``amount``)."""
    return to_rgb(np.asarray(rgb) * (1.0 + rng.normal(0.0, amount)) + rng.normal(0.0, amount * 0.4, 3))


def _clothing_colour(rng: np.random.Generator, festival: float = 0.25) -> RGB:
    """A garment colour: festival-bright with probability ``festival``, common colours 30%, else neutral."""
    u = rng.random()
    if u < festival:
        base = _FESTIVAL[rng.integers(len(_FESTIVAL))]
    elif u < festival + 0.30:
        base = _COLOURS[rng.integers(len(_COLOURS))]
    else:
        base = _NEUTRALS[rng.integers(len(_NEUTRALS))]
    return _jitter_colour(base, rng, 0.06)


def sample_appearance(rng: np.random.Generator) -> Appearance:
    """Draw a plausible, diverse person.

    Parameters
    ----------
    rng : numpy.random.Generator
        Source of randomness.

    Returns
    -------
    Appearance
        Height from a two-mode mixture (means 1.63 m and 1.77 m, sd 0.07 m)
        clipped to [1.5, 2.0]; build ~ Beta(2, 2.6); skin from a light-to-dark
        range; clothing from neutral, common and festival-bright palettes;
        ~15% caps, ~25% backpacks, ~15% shoulder bags.

    Notes
    -----
    The result is a deterministic function of the generator state.  Scenes are
    reproduced from their seeds, so keep the order of the draws when editing.
    """
    feminine = rng.random() < 0.5
    height = float(np.clip(rng.normal(1.63 if feminine else 1.77, 0.07), 1.5, 2.0))
    build = float(np.clip(rng.beta(2.0, 2.6), 0.0, 1.0))

    t = rng.random() * (len(_SKIN_TONES) - 1)
    i = int(t)
    skin_base = _SKIN_TONES[i] * (1 - (t - i)) + _SKIN_TONES[min(i + 1, len(_SKIN_TONES) - 1)] * (t - i)
    skin = _jitter_colour(skin_base, rng, 0.03)

    if feminine:
        hair_style = str(rng.choice(HAIR_STYLES, p=[0.22, 0.50, 0.03, 0.25]))
    else:
        hair_style = str(rng.choice(HAIR_STYLES, p=[0.76, 0.08, 0.13, 0.03]))
    if rng.random() < 0.05:
        hair = _HAIR_DYED[rng.integers(len(_HAIR_DYED))]
    else:
        hair = _HAIR_NATURAL[rng.choice(len(_HAIR_NATURAL), p=_HAIR_NATURAL_P / _HAIR_NATURAL_P.sum())]
    hair_color = _jitter_colour(hair, rng, 0.08)

    top_color = _clothing_colour(rng)
    top_pattern = str(rng.choice(TOP_PATTERNS, p=[0.70, 0.18, 0.12]))
    pattern_color = _clothing_colour(rng, festival=0.15)
    if np.abs(np.subtract(pattern_color, top_color)).sum() < 0.5:  # keep patterns visible
        pattern_color = to_rgb(1.0 - np.asarray(top_color) * 0.8)
    sleeves = str(rng.choice(SLEEVES, p=[0.6, 0.4]))

    if feminine:
        bottom_style = str(rng.choice(BOTTOM_STYLES, p=[0.55, 0.22, 0.23]))
    else:
        bottom_style = str(rng.choice(BOTTOM_STYLES, p=[0.70, 0.30, 0.00]))
    if bottom_style == "trousers" or rng.random() < 0.6:
        bottom_color = _jitter_colour(_BOTTOMS[rng.integers(len(_BOTTOMS))], rng, 0.06)
    else:
        bottom_color = _clothing_colour(rng, festival=0.3)
    shoe_color = _jitter_colour(_SHOES[rng.choice(len(_SHOES), p=_SHOES_P / _SHOES_P.sum())], rng, 0.05)

    accessories = []
    if rng.random() < 0.15:
        accessories.append("cap")
    if rng.random() < 0.25:
        accessories.append("backpack")
    if rng.random() < 0.15:
        accessories.append("bag")
    accessory_color = _clothing_colour(rng, festival=0.2)

    return Appearance(
        height=height,
        build=build,
        skin=skin,
        hair_style=hair_style,
        hair_color=hair_color,
        top_color=top_color,
        top_pattern=top_pattern,
        top_pattern_color=pattern_color,
        sleeves=sleeves,
        bottom_color=bottom_color,
        bottom_style=bottom_style,
        shoe_color=shoe_color,
        accessories=tuple(accessories),
        accessory_color=accessory_color,
    )
