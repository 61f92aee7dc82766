"""Procedural, articulated, posed human meshes (no downloaded assets).

A person is a small skeleton of rigid bones (pelvis, spine, neck, head, upper
arms, forearms, hands, thighs, shins, feet).  Every body part is a lofted
mesh -- a stack of elliptical (or super-elliptical) rings with varying radii
-- attached rigidly to one bone, so posing is pure forward kinematics:
``vertex_world = R_bone @ vertex_local + t_bone``.

Clothing is realised as vertex colours on the lofted rings: a top covers the
torso and upper arms (and forearms with long sleeves), bottoms cover the
pelvis and legs (trousers), the thighs (shorts) or hang from the hips
(skirt).  Patterns use the loft structure: horizontal stripes alternate the
colour of consecutive ring bands, checks use the parity of ring band plus
sector.  Patterned parts duplicate the vertices on band/cell borders so that
colours stay crisp under vertex-colour interpolation.

Frames and units
----------------
Person-local frame: metres, origin on the ground (``z = 0`` is the shoe
sole) below the pelvis, which is midway between the ankles when standing;
``+z`` is up, the person faces ``+x`` and their left side is ``+y``.

The key invariant for animation: the number of vertices, the faces and the
vertex colours of every returned part depend only on the
:class:`Appearance`, never on the :class:`Pose`.  A renderer can therefore
animate a person by overwriting vertex positions (see :func:`posed_vertices`
and :class:`HumanRig`).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, fields
from functools import lru_cache

import numpy as np
import trimesh

from synthgen.core.geometry import MeshPart, vertex_colors

__all__ = [
    "JOINT_NAMES",
    "HAIR_STYLES",
    "TOP_PATTERNS",
    "SLEEVES",
    "BOTTOM_STYLES",
    "ACCESSORIES",
    "POSE_KINDS",
    "PART_MATERIALS",
    "Appearance",
    "Pose",
    "PersonMesh",
    "HumanRig",
    "sample_appearance",
    "sample_pose",
    "make_rig",
    "build_person",
    "posed_vertices",
    "person_to_world",
]

#: Named joints reported in :attr:`PersonMesh.joints`, in this order.
JOINT_NAMES: tuple[str, ...] = (
    "head_top",
    "head",
    "neck",
    "left_shoulder",
    "right_shoulder",
    "left_elbow",
    "right_elbow",
    "left_wrist",
    "right_wrist",
    "left_hip",
    "right_hip",
    "left_knee",
    "right_knee",
    "left_ankle",
    "right_ankle",
    "pelvis",
    "left_toe",
    "right_toe",
    # appended extras
    "left_hand",
    "right_hand",
    "left_heel",
    "right_heel",
)

HAIR_STYLES: tuple[str, ...] = ("short", "long", "bald", "ponytail")
TOP_PATTERNS: tuple[str, ...] = ("plain", "stripes", "checks")
SLEEVES: tuple[str, ...] = ("short", "long")
BOTTOM_STYLES: tuple[str, ...] = ("trousers", "shorts", "skirt")
ACCESSORIES: tuple[str, ...] = ("cap", "backpack", "bag")
POSE_KINDS: tuple[str, ...] = ("stand", "walk", "arms_raised")
#: Materials of the parts returned by :func:`build_person`, in order.
PART_MATERIALS: tuple[str, ...] = ("skin", "fabric", "matte")

_REF_HEIGHT = 1.75  # all reference dimensions below are for a 1.75 m person
_HAIR_T = 0.012  # hair thickness on top of the skull (reference metres)
_SKULL_TOP = _REF_HEIGHT - _HAIR_T

RGB = tuple[float, float, float]


# --------------------------------------------------------------------------
# appearance and pose
# --------------------------------------------------------------------------


def _rgb(value) -> RGB:
    arr = np.clip(np.asarray(value, dtype=float).reshape(-1)[:3], 0.0, 1.0)
    if arr.shape != (3,):
        raise ValueError(f"expected 3 colour components, got {value!r}")
    return (float(arr[0]), float(arr[1]), float(arr[2]))


@dataclass
class Appearance:
    """Everything about a person that does not change over time.

    Attributes
    ----------
    height : float
        Standing height in metres (sole to top of the hair), 1.5-2.0.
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
            raise ValueError(f"height {self.height} m is outside [1.2, 2.3]")
        for name in ("skin", "hair_color", "top_color", "top_pattern_color", "bottom_color", "shoe_color", "accessory_color"):
            setattr(self, name, _rgb(getattr(self, name)))
        _check_choice("hair_style", self.hair_style, HAIR_STYLES)
        _check_choice("top_pattern", self.top_pattern, TOP_PATTERNS)
        _check_choice("sleeves", self.sleeves, SLEEVES)
        _check_choice("bottom_style", self.bottom_style, BOTTOM_STYLES)
        acc = tuple(str(a) for a in self.accessories)
        for a in acc:
            _check_choice("accessories", a, ACCESSORIES)
        # canonical order, no duplicates
        self.accessories = tuple(a for a in ACCESSORIES if a in acc)

    def to_dict(self) -> dict:
        """Return a JSON-safe dict (floats, strings and lists only)."""
        out = {}
        for key, value in asdict(self).items():
            out[key] = [float(v) if not isinstance(v, str) else v for v in value] if isinstance(value, (tuple, list)) else value
        return out

    @classmethod
    def from_dict(cls, d: dict) -> "Appearance":
        """Inverse of :meth:`to_dict`; unknown keys raise ``KeyError``."""
        names = {f.name for f in fields(cls)}
        unknown = set(d) - names
        if unknown:
            raise KeyError(f"unknown Appearance fields: {sorted(unknown)}")
        kwargs = {k: (tuple(v) if isinstance(v, list) else v) for k, v in d.items()}
        return cls(**kwargs)


@dataclass
class Pose:
    """A body pose.

    Attributes
    ----------
    kind : str
        ``"stand"``, ``"walk"`` or ``"arms_raised"``.
    phase : float
        Gait phase in [0, 1) (wrapped).  0 and 0.5 are mid-stride with
        opposite legs forward: at 0 the left leg is forward.
    stride : float
        0..1 scale of the walking amplitude (0 = standing still).  A walking
        speed ``v`` (m/s) maps to roughly ``stride = clip(v / 1.4, 0, 1)``.
    arm_raise : float
        For ``"arms_raised"``: 0 (arms down) .. 1 (overhead).
    arms : str
        Which arms are raised: ``"left"``, ``"right"`` or ``"both"``.
    """

    kind: str = "stand"
    phase: float = 0.0
    stride: float = 1.0
    arm_raise: float = 1.0
    arms: str = "both"

    def __post_init__(self) -> None:
        _check_choice("kind", self.kind, POSE_KINDS)
        _check_choice("arms", self.arms, ("left", "right", "both"))
        self.phase = float(self.phase) % 1.0
        self.stride = float(np.clip(self.stride, 0.0, 1.0))
        self.arm_raise = float(np.clip(self.arm_raise, 0.0, 1.0))

    def to_dict(self) -> dict:
        """Return a JSON-safe dict."""
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> "Pose":
        """Inverse of :meth:`to_dict`; unknown keys raise ``KeyError``."""
        names = {f.name for f in fields(cls)}
        unknown = set(d) - names
        if unknown:
            raise KeyError(f"unknown Pose fields: {sorted(unknown)}")
        return cls(**d)


def _check_choice(name: str, value: str, allowed: tuple[str, ...]) -> None:
    if value not in allowed:
        raise ValueError(f"{name}={value!r}; expected one of {allowed}")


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


def _jitter(rng: np.random.Generator, rgb: np.ndarray, amount: float) -> RGB:
    return _rgb(np.asarray(rgb) * (1.0 + rng.normal(0.0, amount)) + rng.normal(0.0, amount * 0.4, 3))


def _clothing_colour(rng: np.random.Generator, festival: float = 0.25) -> RGB:
    u = rng.random()
    if u < festival:
        base = _FESTIVAL[rng.integers(len(_FESTIVAL))]
    elif u < festival + 0.30:
        base = _COLOURS[rng.integers(len(_COLOURS))]
    else:
        base = _NEUTRALS[rng.integers(len(_NEUTRALS))]
    return _jitter(rng, base, 0.06)


def sample_appearance(rng: np.random.Generator) -> Appearance:
    """Draw a plausible, diverse person.

    Parameters
    ----------
    rng : numpy.random.Generator
        Source of randomness; the result is a deterministic function of its
        state.

    Returns
    -------
    Appearance
        Height from a two-mode mixture (means 1.63 m and 1.77 m, sd 0.07 m)
        clipped to [1.5, 2.0]; build ~ Beta(2, 2.6); skin from a light-to-dark
        range; clothing from neutral, common and festival-bright palettes;
        ~15% caps, ~25% backpacks, ~15% shoulder bags.
    """
    feminine = rng.random() < 0.5
    height = float(np.clip(rng.normal(1.63 if feminine else 1.77, 0.07), 1.5, 2.0))
    build = float(np.clip(rng.beta(2.0, 2.6), 0.0, 1.0))

    t = rng.random() * (len(_SKIN_TONES) - 1)
    i = int(t)
    skin_base = _SKIN_TONES[i] * (1 - (t - i)) + _SKIN_TONES[min(i + 1, len(_SKIN_TONES) - 1)] * (t - i)
    skin = _jitter(rng, skin_base, 0.03)

    if feminine:
        hair_style = str(rng.choice(HAIR_STYLES, p=[0.22, 0.50, 0.03, 0.25]))
    else:
        hair_style = str(rng.choice(HAIR_STYLES, p=[0.76, 0.08, 0.13, 0.03]))
    if rng.random() < 0.05:
        hair = _HAIR_DYED[rng.integers(len(_HAIR_DYED))]
    else:
        hair = _HAIR_NATURAL[rng.choice(len(_HAIR_NATURAL), p=_HAIR_NATURAL_P / _HAIR_NATURAL_P.sum())]
    hair_color = _jitter(rng, hair, 0.08)

    top_color = _clothing_colour(rng)
    top_pattern = str(rng.choice(TOP_PATTERNS, p=[0.70, 0.18, 0.12]))
    pattern_color = _clothing_colour(rng, festival=0.15)
    if np.abs(np.subtract(pattern_color, top_color)).sum() < 0.5:  # keep patterns visible
        pattern_color = _rgb(1.0 - np.asarray(top_color) * 0.8)
    sleeves = str(rng.choice(SLEEVES, p=[0.6, 0.4]))

    if feminine:
        bottom_style = str(rng.choice(BOTTOM_STYLES, p=[0.55, 0.22, 0.23]))
    else:
        bottom_style = str(rng.choice(BOTTOM_STYLES, p=[0.70, 0.30, 0.00]))
    if bottom_style == "trousers" or rng.random() < 0.6:
        bottom_color = _jitter(rng, _BOTTOMS[rng.integers(len(_BOTTOMS))], 0.06)
    else:
        bottom_color = _clothing_colour(rng, festival=0.3)
    shoe_color = _jitter(rng, _SHOES[rng.choice(len(_SHOES), p=_SHOES_P / _SHOES_P.sum())], 0.05)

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


def sample_pose(rng: np.random.Generator) -> Pose:
    """Draw a pose: ~55% standing, ~35% walking at a random phase, ~10% arms raised.

    Parameters
    ----------
    rng : numpy.random.Generator
        Source of randomness.

    Returns
    -------
    Pose
    """
    u = rng.random()
    if u < 0.55:
        return Pose("stand")
    if u < 0.90:
        return Pose("walk", phase=float(rng.random()), stride=float(rng.uniform(0.55, 1.0)))
    arms = str(rng.choice(["both", "left", "right"], p=[0.5, 0.25, 0.25]))
    return Pose("arms_raised", arm_raise=float(rng.uniform(0.6, 1.0)), arms=arms)


# --------------------------------------------------------------------------
# loft primitives
# --------------------------------------------------------------------------


@lru_cache(maxsize=None)
def _topology(n_rings: int, n_sect: int, cap0: bool, cap1: bool, gr: int, gs: int):
    """Vertex/face layout of a loft; cached per shape.

    Quads ``(j, k)`` (ring step ``j``, sector ``k``) are grouped in colour
    cells ``(j // gr, k // gs)`` (``gr``/``gs`` of 0 = one cell).  Vertices
    are shared inside a cell and duplicated on cell borders.

    Returns
    -------
    gather : (V,) int64
        Index into the flattened ``(n_rings * n_sect + 2)`` point array
        (ring points, then pole0, pole1).
    faces : (F, 3) int64
    band, cell : (V,) int64
        Colour cell coordinates of every vertex.
    """
    keys: dict[tuple[int, int, int, int], int] = {}
    gather: list[int] = []
    band: list[int] = []
    cell: list[int] = []

    def vid(r: int, s: int, b: int, c: int) -> int:
        key = (r, s, b, c)
        idx = keys.get(key)
        if idx is None:
            idx = keys[key] = len(gather)
            if r == -1:
                gather.append(n_rings * n_sect)
            elif r == n_rings:
                gather.append(n_rings * n_sect + 1)
            else:
                gather.append(r * n_sect + s)
            band.append(b)
            cell.append(c)
        return idx

    def cellof(j: int, k: int) -> tuple[int, int]:
        return (j // gr if gr else 0, k // gs if gs else 0)

    faces: list[tuple[int, int, int]] = []
    for j in range(n_rings - 1):
        for k in range(n_sect):
            b, c = cellof(j, k)
            k1 = (k + 1) % n_sect
            a, bb, cc, d = vid(j, k, b, c), vid(j, k1, b, c), vid(j + 1, k1, b, c), vid(j + 1, k, b, c)
            faces.append((a, bb, cc))
            faces.append((a, cc, d))
    for k in range(n_sect):
        k1 = (k + 1) % n_sect
        if cap0:
            b, c = cellof(0, k)
            faces.append((vid(-1, 0, b, c), vid(0, k1, b, c), vid(0, k, b, c)))
        if cap1:
            b, c = cellof(n_rings - 2, k)
            faces.append((vid(n_rings, 0, b, c), vid(n_rings - 1, k, b, c), vid(n_rings - 1, k1, b, c)))
    return (np.asarray(gather, dtype=np.int64), np.asarray(faces, dtype=np.int64),
            np.asarray(band, dtype=np.int64), np.asarray(cell, dtype=np.int64))


@lru_cache(maxsize=None)
def _unit_ring(n_sect: int, p: float) -> tuple[np.ndarray, np.ndarray]:
    """Super-ellipse unit ring (cos-like, sin-like) for ``n_sect`` sectors, exponent ``p``."""
    phi = 2.0 * np.pi * np.arange(n_sect) / n_sect
    c, s = np.cos(phi), np.sin(phi)
    e = 2.0 / p
    return np.sign(c) * np.abs(c) ** e, np.sign(s) * np.abs(s) ** e


@dataclass
class _Piece:
    """One rigid piece: vertices in rest-pose person coordinates."""

    bone: int
    verts: np.ndarray  # (V, 3) float64, rest pose
    faces: np.ndarray  # (F, 3) int64
    colors: np.ndarray  # (V,) int64 colour slot
    material: str


def _rings_mesh(ring_pts: np.ndarray, pole0, pole1, gr: int = 0, gs: int = 0):
    """Mesh from ``(R, S, 3)`` ring points and optional pole points.

    Orientation is chosen so that faces point away from the loft axis.
    Returns ``(verts, faces, band, cell)``.
    """
    n_rings, n_sect, _ = ring_pts.shape
    pts = np.empty((n_rings * n_sect + 2, 3))
    pts[: n_rings * n_sect] = ring_pts.reshape(-1, 3)
    pts[-2] = pole0 if pole0 is not None else ring_pts[0].mean(axis=0)
    pts[-1] = pole1 if pole1 is not None else ring_pts[-1].mean(axis=0)
    gather, faces, band, cell = _topology(n_rings, n_sect, pole0 is not None, pole1 is not None, gr, gs)
    verts = pts[gather]
    # orientation: outward if (tangent x axis-step) points away from the centre
    c0, c1 = ring_pts[0].mean(axis=0), ring_pts[1].mean(axis=0)
    radial = ring_pts[0, 0] - c0
    tangent = ring_pts[0, 1] - ring_pts[0, 0]
    if np.dot(np.cross(tangent, c1 - c0), radial) < 0:
        faces = faces[:, [0, 2, 1]]
    return verts, faces, band, cell


def _loft(centres, r1, r2, a1=(1.0, 0.0, 0.0), a2=(0.0, 1.0, 0.0), n_sect: int = 12, p: float = 2.0,
          cap0=True, cap1=True, gr: int = 0, gs: int = 0):
    """Loft super-elliptical rings ``c + r1 * cos' * a1 + r2 * sin' * a2``.

    Parameters
    ----------
    centres : (R, 3) float
        Ring centres (metres).
    r1, r2 : (R,) float
        Semi-axes along ``a1`` / ``a2``.
    a1, a2 : (3,) or (R, 3) float
        Unit ring axes.
    cap0, cap1 : bool or (3,) float
        Close the first / last ring with a pole: ``True`` puts the pole just
        beyond the ring centre, an array gives its position, ``False`` leaves
        the end open.
    """
    centres = np.asarray(centres, dtype=float)
    r1 = np.asarray(r1, dtype=float)
    r2 = np.asarray(r2, dtype=float)
    a1 = np.broadcast_to(np.asarray(a1, dtype=float), centres.shape)
    a2 = np.broadcast_to(np.asarray(a2, dtype=float), centres.shape)
    cu, su = _unit_ring(n_sect, float(p))
    ring = (centres[:, None, :]
            + (r1[:, None] * cu[None, :])[..., None] * a1[:, None, :]
            + (r2[:, None] * su[None, :])[..., None] * a2[:, None, :])

    def pole(cap, i, j):
        if cap is True:
            d = centres[i] - centres[j]
            n = np.linalg.norm(d)
            return centres[i] + (d / n) * 0.35 * min(r1[i], r2[i]) if n > 0 else centres[i]
        if cap is False or cap is None:
            return None
        return np.asarray(cap, dtype=float)

    return _rings_mesh(ring, pole(cap0, 0, 1), pole(cap1, -1, -2), gr, gs)


def _zloft(z, rx, ry, cx=0.0, cy=0.0, **kw):
    """Loft along the z axis with rings in the x-y plane (see :func:`_loft`)."""
    z = np.asarray(z, dtype=float)
    centres = np.stack([np.broadcast_to(np.asarray(cx, float), z.shape),
                        np.broadcast_to(np.asarray(cy, float), z.shape), z], axis=1)
    return _loft(centres, rx, ry, **kw)


def _resample(z_keys, values, n: int):
    """Evenly resample keyframed profiles ``values`` (K, M) at ``n`` z levels."""
    z_keys = np.asarray(z_keys, dtype=float)
    values = np.asarray(values, dtype=float)
    zs = np.linspace(z_keys[0], z_keys[-1], n)
    order = np.argsort(z_keys)
    out = np.stack([np.interp(zs, z_keys[order], values[order, m]) for m in range(values.shape[1])], axis=1)
    return zs, out


def _smoothstep(e0: float, e1: float, x):
    t = np.clip((np.asarray(x, dtype=float) - e0) / (e1 - e0), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


# --------------------------------------------------------------------------
# skeleton
# --------------------------------------------------------------------------

_BONES = ("pelvis", "spine", "neck", "head",
          "l_upperarm", "l_forearm", "l_hand", "r_upperarm", "r_forearm", "r_hand",
          "l_thigh", "l_shin", "l_foot", "r_thigh", "r_shin", "r_foot")
_B = {name: i for i, name in enumerate(_BONES)}
_PARENT = np.array([-1, 0, 1, 2, 1, 4, 5, 1, 7, 8, 0, 10, 11, 0, 13, 14])


def _rx(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _ry(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _rz(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _flex(deg: float) -> np.ndarray:
    """Rotation that swings a downward-pointing bone forward (+x) by ``deg``."""
    return _ry(-math.radians(deg))


def _wrap_gauss(u: float, centre: float, width: float) -> float:
    d = (u - centre + 0.5) % 1.0 - 0.5
    return math.exp(-(d / width) ** 2)


# periodic foot pitch keyframes (degrees, + = toes up) over the gait cycle of one leg
_FOOT_U = np.array([0.0, 0.08, 0.42, 0.52, 0.62, 0.72, 0.90, 1.0])
_FOOT_PSI = np.array([14.0, 0.0, 0.0, -12.0, -32.0, -18.0, 8.0, 14.0])


# --------------------------------------------------------------------------
# the rig
# --------------------------------------------------------------------------


# colour slots of template vertices; the palette comes from the Appearance
_SLOT_SKIN, _SLOT_TOP, _SLOT_TOP2, _SLOT_BOTTOM, _SLOT_HAIR, _SLOT_SHOE, _SLOT_ACC, _SLOT_EYE, _SLOT_LIP = range(9)


@dataclass(frozen=True)
class _Style:
    """The discrete part of an :class:`Appearance` that fixes the topology."""

    hair_style: str
    top_pattern: str
    sleeves: str
    bottom_style: str
    accessories: tuple[str, ...]

    @classmethod
    def of(cls, a: Appearance) -> "_Style":
        return cls(a.hair_style, a.top_pattern, a.sleeves, a.bottom_style, tuple(a.accessories))


def _girth(b: float) -> dict[str, float]:
    """Build-dependent proportions (all linear in ``b``, reference metres / degrees)."""
    return dict(
        g=0.86 + 0.36 * b,  # torso girth factor
        gl=0.90 + 0.26 * b,  # limb girth factor
        sy=0.172 + 0.022 * b,  # shoulder joint half-width
        hy=0.085 + 0.016 * b,  # hip joint half-width
        abd=5.0 + 9.0 * b,  # relaxed arm abduction
    )


class _Builder:
    """Lofts every rigid piece of a person of style ``style`` and build ``b``.

    Geometry is in rest-pose reference metres (a 1.75 m person); every vertex
    position is (close to) linear in ``b``, which :func:`_template` exploits.
    """

    def __init__(self, style: _Style, b: float, component: str = "body"):
        self.appearance = style
        self.build = b
        gd = _girth(b)
        self.g, self.gl, self.sy, self.hy = gd["g"], gd["gl"], gd["sy"], gd["hy"]
        sy, hy = self.sy, self.hy
        rest = np.zeros((len(_BONES), 3))
        rest[_B["pelvis"]] = (0.0, 0.0, 0.93)
        rest[_B["spine"]] = (0.0, 0.0, 1.04)
        rest[_B["neck"]] = (0.0, 0.0, 1.46)
        rest[_B["head"]] = (0.012, 0.0, _SKULL_TOP - 0.118)
        for side, sg in (("l", 1.0), ("r", -1.0)):
            rest[_B[side + "_upperarm"]] = (0.0, sg * sy, 1.41)
            rest[_B[side + "_forearm"]] = (0.0, sg * sy, 1.11)
            rest[_B[side + "_hand"]] = (0.0, sg * sy, 0.86)
            rest[_B[side + "_thigh"]] = (0.0, sg * hy, 0.93)
            rest[_B[side + "_shin"]] = (0.0, sg * hy, 0.50)
            rest[_B[side + "_foot"]] = (0.0, sg * hy, 0.075)
        self._rest_ref = rest
        self._pieces: list[_Piece] = []
        self._profiles()
        {"body": self._build_body, "hair": self._build_hair, "cap": self._build_cap,
         "backpack": self._build_backpack, "bag": self._build_bag}[component]()

    # ---------------------------------------------------------------- pieces
    def _add(self, bone: str, mesh, colors, material: str) -> None:
        verts, faces, band, cell = mesh
        if callable(colors):
            col = np.asarray(colors(band, cell), dtype=np.int64)
        else:
            col = np.full(len(verts), int(colors), dtype=np.int64)
        self._pieces.append(_Piece(_B[bone], verts, faces, col, material))

    def _top_colours(self):
        a = self.appearance
        c0, c1 = _SLOT_TOP, _SLOT_TOP2
        if a.top_pattern == "plain":
            return c0, (0, 0)
        if a.top_pattern == "stripes":
            return (lambda band, cell: np.where(band % 2 == 0, c0, c1)), (1, 0)
        return (lambda band, cell: np.where((band + cell) % 2 == 0, c0, c1)), (1, 1)

    def _profiles(self) -> None:
        """Ring profiles ``(z, rx, ry, cx, p)`` of the torso and pelvis (used by lofts and straps)."""
        g, sy, b = self.g, self.sy, self.build
        # torso (spine bone): evenly spaced rings so stripes are even
        keys = np.array([
            # z,    rx,    ry,    cx
            [0.965, 0.122, 0.178, -0.006],
            [1.00, 0.112, 0.160, -0.002],
            [1.05, 0.104, 0.144, 0.000],
            [1.12, 0.104, 0.143, 0.004],
            [1.20, 0.113, 0.153, 0.010],
            [1.28, 0.122, 0.165, 0.013],
            [1.34, 0.120, 0.172, 0.008],
            [1.39, 0.106, 0.190, 0.000],
            [1.425, 0.090, 0.190, -0.004],
            [1.46, 0.068, 0.145, -0.006],
            [1.485, 0.045, 0.070, -0.006],
        ])
        zs, prof = _resample(keys[:, 0], keys[:, 1:], 14)
        w_sh = _smoothstep(1.28, 1.40, zs)
        belly = b * 0.035 * np.exp(-((zs - 1.12) / 0.09) ** 2)
        rx = prof[:, 0] * (g * (1 - w_sh) + (0.93 + 0.15 * b) * w_sh) + belly
        ry = prof[:, 1] * (g * (1 - w_sh) + (sy / 0.172) * w_sh)
        cx = prof[:, 2] + belly * 0.6
        self._torso_prof = (zs, rx, ry, cx, 2.4)
        # pelvis (bottoms colour)
        keys = np.array([
            [1.045, 0.094, 0.128, 0.000],
            [1.00, 0.103, 0.148, 0.000],
            [0.96, 0.110, 0.168, -0.006],
            [0.90, 0.112, 0.172, -0.012],
            [0.85, 0.098, 0.156, -0.010],
            [0.81, 0.070, 0.110, -0.006],
        ])
        self._pelvis_prof = (keys[::-1, 0], keys[::-1, 1] * g, keys[::-1, 2] * g, keys[::-1, 3], 2.4)

    def _build_body(self) -> None:
        a = self.appearance
        g, gl, sy, hy = self.g, self.gl, self.sy, self.hy
        b = self.build
        skin = _SLOT_SKIN
        top_col, (tgr, tgs) = self._top_colours()
        bottom = _SLOT_BOTTOM
        trousers = a.bottom_style == "trousers"

        zs, rx, ry, cx, _ = self._torso_prof
        self._add("spine", _zloft(zs, rx, ry, cx, n_sect=16, p=2.4, cap0=True, cap1=(cx[-1], 0.0, 1.495),
                                  gr=tgr, gs=tgs), top_col, "fabric")
        pz, prx, pry, pcx, _ = self._pelvis_prof
        self._add("pelvis", _zloft(pz[::-1], prx[::-1], pry[::-1], pcx[::-1], n_sect=16, p=2.4,
                                   cap0=True, cap1=(-0.006, 0.0, 0.795)), bottom, "fabric")
        if a.bottom_style == "skirt":
            sk = np.array([
                [1.05, 0.098, 0.134],
                [1.00, 0.124, 0.178],
                [0.92, 0.134, 0.198],
                [0.80, 0.155, 0.218],
                [0.68, 0.177, 0.236],
                [0.60, 0.190, 0.247],
            ])
            self._add("pelvis", _zloft(sk[:, 0], sk[:, 1] * g, sk[:, 2] * g, -0.008, n_sect=16, p=2.2,
                                       cap0=True, cap1=False), bottom, "fabric")

        # ---- neck and head (skin)
        nz = np.array([1.42, 1.47, 1.52, 1.57])
        self._add("neck", _zloft(nz, np.array([0.054, 0.050, 0.048, 0.047]) * (0.93 + 0.2 * b),
                                 np.array([0.060, 0.054, 0.051, 0.050]) * (0.93 + 0.2 * b),
                                 np.array([-0.004, 0.0, 0.006, 0.010]), n_sect=10), skin, "skin")
        self._build_head(skin)

        # ---- arms
        uz = np.array([1.434, 1.424, 1.39, 1.33, 1.25, 1.17, 1.12])
        urx = np.array([0.022, 0.040, 0.049, 0.047, 0.042, 0.039, 0.035])
        ury = np.array([0.022, 0.040, 0.049, 0.046, 0.041, 0.038, 0.035])
        fz = np.array([1.135, 1.11, 1.05, 0.97, 0.90, 0.865])
        frx = np.array([0.032, 0.038, 0.041, 0.034, 0.028, 0.026])
        fry = np.array([0.031, 0.036, 0.038, 0.030, 0.022, 0.020])
        hz = np.array([0.875, 0.85, 0.80, 0.75, 0.72, 0.69, 0.676])
        hrx = np.array([0.022, 0.032, 0.045, 0.046, 0.042, 0.036, 0.025])
        hry = np.array([0.017, 0.018, 0.017, 0.015, 0.012, 0.010, 0.008])
        long_sl = a.sleeves == "long"
        ext = 0.006 if long_sl else 0.0
        for side, sg in (("l", 1.0), ("r", -1.0)):
            yc = sg * sy
            arm_mat = "fabric" if long_sl else "skin"
            self._add(side + "_upperarm", _zloft(uz, urx * gl + ext, ury * gl + ext, 0.0, yc, n_sect=10,
                                                  cap1=(0.0, yc, 1.098), gr=tgr, gs=tgs),
                      top_col if long_sl else skin, arm_mat)
            if not long_sl:  # short sleeve tube over the upper half of the upper arm
                sz = uz[:5].copy()
                sz[-1] = 1.27
                srx = np.interp(sz[::-1], uz[::-1], urx[::-1])[::-1] * gl + np.array([0.003, 0.006, 0.008, 0.010, 0.013])
                sry = np.interp(sz[::-1], uz[::-1], ury[::-1])[::-1] * gl + np.array([0.003, 0.006, 0.008, 0.010, 0.013])
                self._add(side + "_upperarm", _zloft(sz, srx, sry, 0.0, yc, n_sect=10, cap1=False,
                                                      gr=tgr, gs=tgs), top_col, "fabric")
            fext = np.array([0.0, 0.0, 0.0, 0.0, 0.004, 0.006]) if long_sl else 0.0
            self._add(side + "_forearm", _zloft(fz, frx * gl + ext + fext, fry * gl + ext + fext, 0.0, yc, n_sect=10,
                                                 cap1=(0.0, yc, 0.852), gr=tgr, gs=tgs),
                      top_col if long_sl else skin, arm_mat)
            self._add(side + "_hand", _zloft(hz, hrx * (0.95 + 0.1 * b), hry * (0.95 + 0.1 * b), 0.004, yc,
                                              n_sect=8, cap1=(0.006, yc, 0.668)), skin, "skin")

        # ---- legs
        tz = np.array([0.97, 0.90, 0.80, 0.70, 0.60, 0.53, 0.49])
        trx = np.array([0.066, 0.080, 0.078, 0.069, 0.059, 0.051, 0.046])
        try_ = np.array([0.078, 0.084, 0.076, 0.066, 0.056, 0.049, 0.044])
        tcx = np.array([-0.004, -0.002, 0.004, 0.006, 0.006, 0.004, 0.002])
        kz = np.array([0.535, 0.49, 0.40, 0.30, 0.20, 0.12, 0.08])
        krx = np.array([0.045, 0.049, 0.053, 0.047, 0.037, 0.031, 0.029])
        kry = np.array([0.044, 0.047, 0.050, 0.043, 0.035, 0.029, 0.030])
        kcx = np.array([0.004, 0.002, -0.010, -0.008, -0.003, -0.002, -0.004])
        tg = 0.90 + 0.34 * b  # thighs get a little heavier than other limbs
        for side, sg in (("l", 1.0), ("r", -1.0)):
            yc = sg * hy
            tcy = yc - sg * np.array([0.0, 0.0, 0.004, 0.008, 0.010, 0.010, 0.010])
            ext = 0.006 if trousers else 0.0
            self._add(side + "_thigh", _zloft(tz, trx * tg + ext, try_ * tg + ext, tcx, tcy, n_sect=12,
                                               cap1=(0.002, yc - sg * 0.01, 0.475)),
                      bottom if trousers else skin, "fabric" if trousers else "skin")
            if a.bottom_style == "shorts":
                sz = np.array([0.975, 0.90, 0.80, 0.70, 0.66])
                srx = np.interp(sz[::-1], tz[::-1], trx[::-1])[::-1] * tg + np.array([0.006, 0.008, 0.010, 0.013, 0.015])
                sry = np.interp(sz[::-1], tz[::-1], try_[::-1])[::-1] * tg + np.array([0.006, 0.008, 0.010, 0.013, 0.015])
                scy = np.interp(sz[::-1], tz[::-1], tcy[::-1])[::-1]
                scx = np.interp(sz[::-1], tz[::-1], tcx[::-1])[::-1]
                self._add(side + "_thigh", _zloft(sz, srx, sry, scx, scy, n_sect=12, cap1=False), bottom, "fabric")
            if trousers:
                hem = np.array([0.0, 0.0, 0.0, 0.002, 0.008, 0.014, 0.017])
                self._add(side + "_shin", _zloft(kz, krx * gl + 0.006 + hem, kry * gl + 0.006 + hem, kcx * 0.6, yc - sg * 0.01,
                                                  n_sect=12, cap1=(0.0, yc - sg * 0.01, 0.07)), bottom, "fabric")
            else:
                self._add(side + "_shin", _zloft(kz, krx * gl, kry * gl, kcx, yc - sg * 0.01, n_sect=12,
                                                  cap1=(-0.004, yc - sg * 0.01, 0.062)), skin, "skin")
            self._build_shoe(side, yc)


    # head ------------------------------------------------------------------
    _HEAD_AX = (0.100, 0.078, 0.118)  # half depth, half width, half height (ref m)

    def _head_centre(self) -> np.ndarray:
        return self._rest_ref[_B["head"]]

    def _build_head(self, skin: int) -> None:
        ax, ay, az = self._HEAD_AX
        hc = self._head_centre()
        n = 13
        theta = np.linspace(0.0, np.pi, n + 2)[1:-1]  # polar angle from the top
        zn = np.cos(theta)
        sinp = np.sin(theta)
        lower = np.clip(-zn, 0.0, 1.0)
        rx = ax * sinp * (1.0 - 0.12 * lower ** 2)
        ry = ay * sinp * (1.0 - 0.30 * lower ** 1.5)
        cx = 0.012 * lower - 0.008 * np.clip(zn, 0, 1)  # jaw forward, back of skull back
        n_sect = 14
        cu, su = _unit_ring(n_sect, 2.0)
        ring = np.empty((n, n_sect, 3))
        ring[..., 0] = hc[0] + cx[:, None] + rx[:, None] * cu[None, :]
        ring[..., 1] = hc[1] + ry[:, None] * su[None, :]
        ring[..., 2] = hc[2] + az * zn[:, None]
        # nose ridge on the front sector, brow ridge
        nose = np.exp(-((zn + 0.12) / 0.16) ** 2) * 0.016
        ring[:, 0, 0] += nose
        brow = np.exp(-((zn - 0.18) / 0.10) ** 2) * 0.006
        ring[:, [1, n_sect - 1], 0] += brow[:, None]
        top = hc + (0.0 - 0.008, 0.0, az)
        chin = hc + (0.012 + 0.004, 0.0, -az)
        verts, faces, band, cell = _rings_mesh(ring[::-1], chin, top)  # bottom -> top
        # colours: skin with darker eyes / lips on the face
        col = np.full(len(verts), skin, dtype=np.int64)
        rel = verts - hc
        front = rel[:, 0] > 0.6 * ax
        zr = rel[:, 2] / az
        eyes = front & (np.abs(zr - 0.05) < 0.08) & (np.abs(np.abs(rel[:, 1]) - 0.032) < 0.02)
        lips = front & (np.abs(zr + 0.48) < 0.07) & (np.abs(rel[:, 1]) < 0.025)
        col[eyes] = _SLOT_EYE
        col[lips] = _SLOT_LIP
        self._pieces.append(_Piece(_B["head"], verts, faces, col, "skin"))

    def _hair_shell(self, theta_end: np.ndarray, offset: np.ndarray, n_rings: int, hang: float, n_sect: int = 16):
        """Rings of a shell over the head from the crown down to ``theta_end(phi)``.

        Polar angles beyond 90 degrees hang straight down by ``hang`` * az
        per 90 degrees (long hair).  ``offset`` (n_rings,) is the thickness.
        """
        ax, ay, az = self._HEAD_AX
        hc = self._head_centre()
        t = np.linspace(0.0, 1.0, n_rings + 1)[1:]
        th = t[:, None] * theta_end[None, :]  # (R, S)
        phi = 2.0 * np.pi * np.arange(n_sect) / n_sect
        cp, sp = np.cos(phi)[None, :], np.sin(phi)[None, :]
        thc = np.minimum(th, np.pi / 2)
        st, ct = np.sin(thc), np.cos(thc)
        o = offset[:, None]
        x = (ax + o) * st * cp - 0.008 * ct
        y = (ay + o) * st * sp
        z = (az + o) * ct
        extra = np.maximum(th - np.pi / 2, 0.0) / (np.pi / 2)
        shrink = 1.0 - 0.12 * extra
        x = np.where(extra > 0, ((ax + o) * cp - 0.015 * extra) * shrink, x)
        y = np.where(extra > 0, (ay + o) * sp * shrink, y)
        z = np.where(extra > 0, -extra * hang * az, z)
        ring = np.stack([x + hc[0], y + hc[1], z + hc[2]], axis=-1)
        top = hc + (-0.008, 0.0, az + offset[0])
        return ring, top

    def _build_hair(self) -> None:
        a = self.appearance
        if a.hair_style == "bald":
            return
        hair = _SLOT_HAIR
        n_sect = 16
        aphi = np.abs(((2.0 * np.pi * np.arange(n_sect) / n_sect) + np.pi) % (2 * np.pi) - np.pi)  # 0 front, pi back
        deg = np.degrees(aphi)
        if a.hair_style == "long":
            theta_end = np.radians(np.interp(deg, [0, 40, 60, 80, 110, 180], [52, 58, 90, 150, 175, 182]))
            hang = 1.25
        else:
            theta_end = np.radians(np.interp(deg, [0, 40, 70, 100, 140, 180], [50, 58, 88, 100, 112, 118]))
            hang = 0.0
        n_rings = 7
        t = np.linspace(0.0, 1.0, n_rings + 1)[1:]
        offset = _HAIR_T * (1.0 - t ** 5) + 0.0015
        if a.hair_style == "long":
            offset = _HAIR_T * (1.0 - 0.5 * t ** 3) + 0.0015
        ring, top = self._hair_shell(theta_end, offset, n_rings, hang, n_sect)
        self._add("head", _rings_mesh(ring, top, None), hair, "matte")
        if a.hair_style == "ponytail":
            ax, ay, az = self._HEAD_AX
            hc = self._head_centre()
            start = hc + (-ax - 0.004, 0.0, 0.25 * az)
            end = hc + (-ax - 0.07, 0.0, -1.55 * az)
            u = np.linspace(0.0, 1.0, 6)
            centres = start[None, :] + u[:, None] * (end - start)[None, :]
            centres[:, 0] -= 0.03 * np.sin(np.pi * u)
            d = (end - start) / np.linalg.norm(end - start)
            a1 = np.cross((0.0, 1.0, 0.0), d)
            r = np.array([0.022, 0.026, 0.030, 0.027, 0.020, 0.010])
            self._add("head", _loft(centres, r, r * 0.8, a1, (0.0, 1.0, 0.0), n_sect=8), hair, "matte")

    def _build_cap(self) -> None:
        col = _SLOT_ACC
        n_sect = 16
        n_rings = 5
        offset = np.full(n_rings, _HAIR_T + 0.008)
        theta_end = np.full(n_sect, np.radians(76.0))
        ring, top = self._hair_shell(theta_end, offset, n_rings, 0.0, n_sect)
        self._add("head", _rings_mesh(ring, top, None), col, "matte")
        ax, ay, az = self._HEAD_AX
        hc = self._head_centre()
        zb = hc[2] + (az + offset[0]) * math.cos(np.radians(76.0)) + 0.004
        # visor: a flat, slightly tilted disc in front of the forehead
        vx = np.linspace(-0.5, 1.0, 6)
        half_w = 0.078 * np.sqrt(np.clip(1.0 - ((vx - 0.25) / 0.78) ** 2, 0.0, 1.0)) + 0.002
        centres = np.stack([hc[0] + ax * 0.78 + 0.075 * vx, np.zeros_like(vx), zb - 0.018 * np.clip(vx, 0, 1)], axis=1)
        self._add("head", _loft(centres, np.full(6, 0.005), half_w, (0.0, 0.0, 1.0), (0.0, 1.0, 0.0), n_sect=6,
                                p=3.0), col, "matte")

    # body surface helpers ---------------------------------------------------
    def _surface_ray(self, origin: np.ndarray, dirs: np.ndarray, clearance: float) -> np.ndarray:
        """Points where rays from ``origin`` leave the torso/pelvis, pushed out by ``clearance``."""
        lo = np.zeros(len(dirs))
        hi = np.full(len(dirs), 0.6)

        def inside(t):
            p = origin[None, :] + t[:, None] * dirs
            res = np.zeros(len(t), dtype=bool)
            for zs, rx, ry, cx, pw in (self._torso_prof, self._pelvis_prof):
                z = p[:, 2]
                ok = (z >= zs[0]) & (z <= zs[-1])
                rxz, ryz, cxz = np.interp(z, zs, rx), np.interp(z, zs, ry), np.interp(z, zs, cx)
                lev = np.abs((p[:, 0] - cxz) / rxz) ** pw + np.abs(p[:, 1] / ryz) ** pw
                res |= ok & (lev < 1.0)
            return res

        for _ in range(22):
            mid = 0.5 * (lo + hi)
            ins = inside(mid)
            lo = np.where(ins, mid, lo)
            hi = np.where(ins, hi, mid)
        return origin[None, :] + (lo + clearance)[:, None] * dirs

    def _strap(self, origin, plane_u, plane_w, psi_deg, width: float, col, bone: str = "spine") -> None:
        """A flat strap lying on the torso along the loop ``cos psi * u + sin psi * w`` from ``origin``."""
        psi = np.radians(np.asarray(psi_deg, dtype=float))
        u = np.asarray(plane_u, float)
        w = np.asarray(plane_w, float)
        dirs = np.cos(psi)[:, None] * u[None, :] + np.sin(psi)[:, None] * w[None, :]
        pts = self._surface_ray(np.asarray(origin, float), dirs, 0.007)
        normal = np.cross(u, w)
        normal = normal / np.linalg.norm(normal)
        self._add(bone, _loft(pts, np.full(len(pts), 0.004), np.full(len(pts), width), dirs, normal,
                              n_sect=4, p=2.0), col, "matte")

    def _build_backpack(self) -> None:
        col = _SLOT_ACC
        zs, rx, ry, cx, _ = self._torso_prof
        back = float(np.max(rx[(zs > 1.15) & (zs < 1.38)] - cx[(zs > 1.15) & (zs < 1.38)]))
        depth, half_w, z0, z1 = 0.062, 0.15 + 0.02 * self.build, 1.02, 1.44
        xc = -(back + depth - 0.01)
        z = np.linspace(z0, z1, 8)
        tz = (z - 0.5 * (z0 + z1)) / (0.5 * (z1 - z0))
        round_ = np.clip(1.0 - np.abs(tz) ** 6, 0.05, 1.0) ** (1 / 6)
        rxp = depth * round_ * (1.0 - 0.15 * (tz > 0) * tz)
        ryp = half_w * round_
        self._add("spine", _zloft(z, rxp, ryp, xc - 0.01 * tz, 0.0, n_sect=12, p=4.0), col, "matte")
        for sg in (1.0, -1.0):
            self._strap((0.0, sg * 0.095 * self.g, 1.24), (1.0, 0.0, 0.0), (0.0, 0.0, 1.0),
                        np.linspace(-40.0, 150.0, 11), 0.022, col)

    def _build_bag(self) -> None:
        col = _SLOT_ACC
        # crossbody bag at the front of the right hip, strap over the left shoulder
        yc = -0.10 * self.g
        zc = 0.95
        pt = self._surface_ray(np.array([0.0, yc, zc]), np.array([[1.0, 0.0, 0.0]]), 0.0)[0]
        depth = 0.032
        xc = pt[0] + depth - 0.004
        z = np.linspace(zc - 0.09, zc + 0.09, 6)
        tz = (z - zc) / 0.09
        round_ = np.clip(1.0 - np.abs(tz) ** 6, 0.05, 1.0) ** (1 / 6)
        self._add("spine", _zloft(z, depth * round_, 0.11 * round_, xc, yc, n_sect=10, p=4.0), col, "matte")
        beta = math.radians(32.0)
        w = np.array([0.0, math.sin(beta), math.cos(beta)])
        self._strap((0.0, 0.0, 1.18), (1.0, 0.0, 0.0), w, np.linspace(-76.0, 238.0, 17), 0.016, col)

    def _build_shoe(self, side: str, yc: float) -> None:
        col = _SLOT_SHOE
        fs = 1.0 + 0.04 * self.build
        # x (rel ankle), half width, top height above the sole
        prof = np.array([
            [-0.072, 0.028, 0.060],
            [-0.055, 0.038, 0.092],
            [-0.010, 0.044, 0.105],
            [0.040, 0.047, 0.088],
            [0.090, 0.049, 0.068],
            [0.140, 0.047, 0.054],
            [0.180, 0.040, 0.044],
            [0.202, 0.026, 0.034],
        ])
        x = prof[:, 0] * fs
        hw = prof[:, 1] * fs
        top = prof[:, 2]
        centres = np.stack([x, np.full_like(x, yc), 0.5 * top], axis=1)
        self._add(side + "_foot", _loft(centres, 0.5 * top, hw, (0.0, 0.0, 1.0), (0.0, 1.0, 0.0), n_sect=10, p=3.0,
                                        cap0=(-0.078 * fs, yc, 0.028), cap1=(0.210 * fs, yc, 0.016)), col, "matte")

    def assemble(self):
        """Concatenate the pieces per material, bone-sorted, in bone-local coordinates.

        Returns
        -------
        local : (V, 3) float64
            Vertex positions relative to their bone's rest origin (ref metres).
        slots : (V,) int64
        faces : list of (F_i, 3) int64, one per material
        sizes : list of int, vertices per material
        blocks : list of (start, stop, bone)
        """
        local, slots, faces, sizes, blocks = [np.zeros((0, 3))], [np.zeros(0, dtype=np.int64)], [], [], []
        start = 0
        for mat in PART_MATERIALS:
            pieces = sorted((pc for pc in self._pieces if pc.material == mat), key=lambda pc: pc.bone)
            off = 0
            fs = []
            for pc in pieces:
                local.append(pc.verts - self._rest_ref[pc.bone])
                slots.append(pc.colors)
                fs.append(pc.faces + off)
                n = len(pc.verts)
                if blocks and blocks[-1][2] == pc.bone and blocks[-1][1] == start + off:
                    blocks[-1] = (blocks[-1][0], start + off + n, pc.bone)
                else:
                    blocks.append((start + off, start + off + n, pc.bone))
                off += n
            faces.append(np.concatenate(fs).astype(np.int64) if fs else np.zeros((0, 3), dtype=np.int64))
            sizes.append(off)
            start += off
        return np.concatenate(local), np.concatenate(slots), faces, sizes, blocks


def _joint_table(style: _Style) -> tuple[np.ndarray, np.ndarray]:
    """(bone index, bone-local offset in reference metres) of every :data:`JOINT_NAMES` entry."""
    top = _HAIR_T + 0.001 if style.hair_style != "bald" else 0.0  # just inside the hair shell
    if "cap" in style.accessories:
        top = _HAIR_T + 0.008  # cap shell thickness, see _build_cap
    tab = {
        "head_top": ("head", (-0.008, 0.0, _Builder._HEAD_AX[2] + top)),
        "head": ("head", (0.0, 0.0, 0.0)),
        "neck": ("neck", (0.0, 0.0, 0.0)),
        "pelvis": ("pelvis", (0.0, 0.0, 0.0)),
    }
    for side, name in (("l", "left"), ("r", "right")):
        tab[name + "_shoulder"] = (side + "_upperarm", (0.0, 0.0, 0.0))
        tab[name + "_elbow"] = (side + "_forearm", (0.0, 0.0, 0.0))
        tab[name + "_wrist"] = (side + "_hand", (0.0, 0.0, 0.0))
        tab[name + "_hand"] = (side + "_hand", (0.004, 0.0, -0.09))
        tab[name + "_hip"] = (side + "_thigh", (0.0, 0.0, 0.0))
        tab[name + "_knee"] = (side + "_shin", (0.0, 0.0, 0.0))
        tab[name + "_ankle"] = (side + "_foot", (0.0, 0.0, 0.0))
        tab[name + "_toe"] = (side + "_foot", (0.185, 0.0, -0.055))
        tab[name + "_heel"] = (side + "_foot", (-0.06, 0.0, -0.055))
    bones = np.array([_B[tab[n][0]] for n in JOINT_NAMES])
    offs = np.array([tab[n][1] for n in JOINT_NAMES], dtype=float)
    return bones, offs


@dataclass
class _Template:
    """Appearance-independent-up-to-(height, build) rest geometry of one style.

    Bone-local vertices are ``s * (local0 + b * dlocal)`` for height scale
    ``s = height / 1.75`` and build ``b``.
    """

    local0: np.ndarray
    dlocal: np.ndarray
    rest0: np.ndarray
    drest: np.ndarray
    slots: np.ndarray
    faces: list[np.ndarray]
    sizes: list[int]
    blocks: list[tuple[int, int, int]]
    joint_bones: np.ndarray
    joint_offsets: np.ndarray


@lru_cache(maxsize=None)
def _component(style: _Style, component: str):
    """Assembled pieces of one component at build 0 and the per-unit-build slope."""
    b0, b1 = _Builder(style, 0.0, component), _Builder(style, 1.0, component)
    l0, slots, faces, sizes, blocks = b0.assemble()
    l1, _, faces1, sizes1, blocks1 = b1.assemble()
    if sizes != sizes1 or blocks != blocks1 or not all(np.array_equal(f0, f1) for f0, f1 in zip(faces, faces1)):
        raise RuntimeError("person topology depends on build")  # pragma: no cover - invariant
    return l0, l1 - l0, slots, faces, sizes, blocks, b0._rest_ref.copy(), b1._rest_ref - b0._rest_ref


@lru_cache(maxsize=192)
def _template(style: _Style) -> _Template:
    """Unit loft template of a style, concatenated from cached components.

    Components (body by clothing style, hair by hair style, each accessory)
    are lofted once at build 0 and 1; other builds interpolate linearly.
    """
    comps = [(_Style("bald", style.top_pattern, style.sleeves, style.bottom_style, ()), "body")]
    if style.hair_style != "bald":
        comps.append((_Style(style.hair_style, "plain", "short", "trousers", ()), "hair"))
    for acc in style.accessories:
        comps.append((_Style("bald", "plain", "short", "trousers", (acc,)), acc))
    built = [_component(st, name) for st, name in comps]
    rest0, drest = built[0][6], built[0][7]
    l0, dl, slots, blocks, faces, sizes = [], [], [], [], [], []
    start = 0
    for m in range(len(PART_MATERIALS)):
        fs, off = [], 0
        for c in built:
            c_l0, c_dl, c_slots, c_faces, c_sizes, c_blocks = c[:6]
            c_start = sum(c_sizes[:m])
            n = c_sizes[m]
            if n == 0:
                continue
            l0.append(c_l0[c_start:c_start + n])
            dl.append(c_dl[c_start:c_start + n])
            slots.append(c_slots[c_start:c_start + n])
            fs.append(c_faces[m] + off)
            for a, e, bone in c_blocks:
                if c_start <= a < c_start + n:
                    blocks.append((a - c_start + start + off, e - c_start + start + off, bone))
            off += n
        if off == 0:
            raise RuntimeError(f"person has no {PART_MATERIALS[m]} geometry")
        faces.append(np.concatenate(fs))
        sizes.append(off)
        start += off
    jb, jo = _joint_table(style)
    return _Template(np.concatenate(l0), np.concatenate(dl), rest0, drest, np.concatenate(slots), faces, sizes,
                     blocks, jb, jo)


class HumanRig:
    """Rest-pose geometry and skeleton of one :class:`Appearance`.

    Building the rig does all appearance-dependent work once (geometry comes
    from per-style unit loft templates, scaled by height and interpolated by
    build; colours from the appearance's palette); :meth:`pose_vertices`
    then only runs forward kinematics, so animating many frames of one
    person is cheap.

    Parameters
    ----------
    appearance : Appearance

    Attributes
    ----------
    appearance : Appearance
    faces : list of (F_i, 3) int64 arrays
        One per part in :data:`PART_MATERIALS` order (shared, do not modify).
    colors : list of (V_i, 4) uint8 arrays
        sRGBA vertex colours per part.
    n_vertices : list of int
        Vertex count per part.
    n_triangles : int
        Total triangle count.
    """

    def __init__(self, appearance: Appearance):
        self.appearance = a = appearance
        tpl = _template(_Style.of(appearance))
        self._tpl = tpl
        self.s = s = a.height / _REF_HEIGHT
        b = a.build
        self.abd_stand = _girth(b)["abd"]
        self._local = (tpl.local0 + b * tpl.dlocal) * s
        self.rest_origins = (tpl.rest0 + b * tpl.drest) * s
        self.offsets = self.rest_origins - np.where((_PARENT >= 0)[:, None], self.rest_origins[np.maximum(_PARENT, 0)], 0.0)
        skin = np.asarray(a.skin)
        palette = np.array([skin, a.top_color, a.top_pattern_color, a.bottom_color, a.hair_color, a.shoe_color,
                            a.accessory_color, skin * 0.45, skin * np.array([0.78, 0.60, 0.60])])
        rgba = np.empty((len(palette), 4), dtype=np.uint8)
        rgba[:, :3] = np.clip(np.round(palette * 255.0), 0, 255)
        rgba[:, 3] = 255
        self._split_idx = np.cumsum(tpl.sizes)[:-1]
        self.colors = np.split(rgba[tpl.slots], self._split_idx)
        self.faces = tpl.faces
        self.n_vertices = list(tpl.sizes)
        self.n_triangles = int(sum(len(f) for f in tpl.faces))
        self._joint_offsets = tpl.joint_offsets * s

    # ---------------------------------------------------------------- posing
    def _local_rotations(self, pose: Pose):
        """Local bone rotations (B, 3, 3), root translation (3,), and global foot rotations."""
        L = np.broadcast_to(np.eye(3), (len(_BONES), 3, 3)).copy()
        abd = self.abd_stand
        arm = {"l": dict(flex=3.0, abd=abd, elbow=12.0), "r": dict(flex=3.0, abd=abd, elbow=12.0)}
        leg = {"l": dict(flex=0.0, abd=2.0, knee=2.0, psi=0.0), "r": dict(flex=0.0, abd=2.0, knee=2.0, psi=0.0)}
        yaw = roll = lean = sway = 0.0
        if pose.kind == "walk":
            st = pose.stride
            for side, off in (("l", 0.0), ("r", 0.5)):
                u = (pose.phase + off) % 1.0
                c = math.cos(2 * math.pi * u)
                knee = 14.0 * _wrap_gauss(u, 0.14, 0.09) + 58.0 * _wrap_gauss(u, 0.72, 0.13)
                leg[side] = dict(flex=st * (4.0 + 22.0 * c), abd=2.0, knee=2.0 + st * knee,
                                 psi=st * float(np.interp(u, _FOOT_U, _FOOT_PSI)))
                arm[side] = dict(flex=3.0 - st * 17.0 * c, abd=abd + 2.0 * st,
                                 elbow=12.0 + st * (4.0 + 12.0 * max(0.0, -c)))
            c0 = math.cos(2 * math.pi * pose.phase)
            yaw = -math.radians(5.0) * st * c0
            roll = math.radians(2.5) * st * math.sin(2 * math.pi * pose.phase)
            sway = 0.012 * st * math.sin(2 * math.pi * pose.phase)
            lean = math.radians(4.0) * st
        elif pose.kind == "arms_raised":
            r = pose.arm_raise
            sides = ("l", "r") if pose.arms == "both" else (pose.arms[0],)
            for side in sides:
                arm[side] = dict(flex=3.0 + 9.0 * r, abd=abd + r * (138.0 - abd), elbow=12.0 + 13.0 * r, twist=30.0 * r)
        L[_B["pelvis"]] = _rz(yaw) @ _rx(roll)
        L[_B["spine"]] = _rz(-1.3 * yaw) @ _rx(-roll) @ _ry(lean)
        L[_B["neck"]] = _rz(0.8 * yaw) @ _ry(-0.5 * lean)
        L[_B["head"]] = _ry(-0.4 * lean)
        for side, sg in (("l", 1.0), ("r", -1.0)):
            ar = arm[side]
            L[_B[side + "_upperarm"]] = _rx(sg * math.radians(ar["abd"])) @ _flex(ar["flex"])
            L[_B[side + "_forearm"]] = _rx(sg * math.radians(ar.get("twist", 0.0))) @ _flex(ar["elbow"])
            L[_B[side + "_hand"]] = _flex(4.0) @ _rx(-sg * math.radians(3.0))
            lg = leg[side]
            L[_B[side + "_thigh"]] = _flex(lg["flex"]) @ _rx(sg * math.radians(lg["abd"]))
            L[_B[side + "_shin"]] = _flex(-lg["knee"])
        # feet: global orientation (pitch psi, toe-out follows the pelvis yaw)
        feet = {}
        for side, sg in (("l", 1.0), ("r", -1.0)):
            feet[side] = _rz(yaw + sg * math.radians(7.0)) @ _ry(-math.radians(leg[side]["psi"]))
        root = np.array([0.0, sway, 0.0]) * self.s + self.rest_origins[_B["pelvis"]]
        return L, root, feet

    def bone_transforms(self, pose: Pose) -> tuple[np.ndarray, np.ndarray]:
        """Forward kinematics (before the ground shift).

        Parameters
        ----------
        pose : Pose

        Returns
        -------
        R : (B, 3, 3) float64
            Global rotation of every bone (internal bone order).
        t : (B, 3) float64
            Global position of every bone origin (metres, person frame), with
            the pelvis at its rest height; :meth:`pose_vertices` and
            :meth:`build` then shift everything so the lowest vertex is at 0.
        """
        L, root, feet = self._local_rotations(pose)
        nb = len(_BONES)
        R = np.empty((nb, 3, 3))
        t = np.empty((nb, 3))
        for i in range(nb):
            p = _PARENT[i]
            if p < 0:
                R[i] = L[i]
                t[i] = root
                continue
            t[i] = t[p] + R[p] @ self.offsets[i]
            if i == _B["l_foot"]:
                R[i] = feet["l"]
            elif i == _B["r_foot"]:
                R[i] = feet["r"]
            else:
                R[i] = R[p] @ L[i]
        return R, t

    def _posed_flat(self, pose: Pose) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        R, t = self.bone_transforms(pose)
        local = self._local
        out = np.empty_like(local)
        for a, e, bone in self._tpl.blocks:
            np.matmul(local[a:e], R[bone].T, out=out[a:e])
            out[a:e] += t[bone]
        dz = -float(out[:, 2].min())
        out[:, 2] += dz
        t[:, 2] += dz
        return out, R, t

    def pose_vertices(self, pose: Pose) -> list[np.ndarray]:
        """Vertex positions of every part for ``pose``.

        Parameters
        ----------
        pose : Pose

        Returns
        -------
        list of (V_i, 3) float64 arrays
            One per part, in :data:`PART_MATERIALS` order; metres in the
            person-local frame, lowest vertex at ``z = 0``.  Sizes depend only
            on the appearance.
        """
        verts, _, _ = self._posed_flat(pose)
        return np.split(verts, self._split_idx)

    def joints(self, R: np.ndarray, t: np.ndarray) -> dict[str, np.ndarray]:
        """Joint positions ``{name: (3,) float64}`` from bone transforms ``R`` (B,3,3), ``t`` (B,3)."""
        bones = self._tpl.joint_bones
        pts = np.einsum("nij,nj->ni", R[bones], self._joint_offsets) + t[bones]
        return {name: pts[i] for i, name in enumerate(JOINT_NAMES)}

    def build(self, pose: Pose) -> "PersonMesh":
        """Posed :class:`PersonMesh` (see :func:`build_person`)."""
        verts, R, t = self._posed_flat(pose)
        parts = []
        for mat, v, f, c in zip(PART_MATERIALS, np.split(verts, self._split_idx), self.faces, self.colors):
            parts.append(MeshPart(_trimesh(v, f, c), "person", mat))
        radius = float(np.sqrt((verts[:, 0] ** 2 + verts[:, 1] ** 2).max()))
        return PersonMesh(parts, self.joints(R, t), radius)


def _trimesh(vertices: np.ndarray, faces: np.ndarray, colors: np.ndarray) -> trimesh.Trimesh:
    # faces are copied: templates are shared between people and must never be modified
    mesh = trimesh.Trimesh(vertices=vertices, faces=faces.copy(), process=False, validate=False)
    mesh.visual = trimesh.visual.ColorVisuals(mesh, vertex_colors=colors)
    return mesh


# --------------------------------------------------------------------------
# public API
# --------------------------------------------------------------------------


@dataclass
class PersonMesh:
    """A posed person.

    Attributes
    ----------
    parts : list of MeshPart
        Semantic ``"person"``; one part per material in
        :data:`PART_MATERIALS` order (``"skin"``, ``"fabric"``, ``"matte"`` --
        hair, shoes and accessories).  Vertex colours are ``(V, 4)`` uint8.
    joints : dict of str to (3,) float64
        :data:`JOINT_NAMES` -> position in metres, same frame as the mesh.
    footprint_radius : float
        Largest horizontal distance of any vertex from the person's vertical
        axis through the origin (metres).
    """

    parts: list[MeshPart]
    joints: dict[str, np.ndarray] = field(default_factory=dict)
    footprint_radius: float = 0.0


def make_rig(appearance: Appearance) -> HumanRig:
    """Build the reusable rest-pose rig of ``appearance`` (see :class:`HumanRig`)."""
    return HumanRig(appearance)


def build_person(appearance: Appearance, pose: Pose) -> PersonMesh:
    """Build a posed, coloured person mesh.

    Parameters
    ----------
    appearance : Appearance
        Body, clothing and accessories; alone determines vertex counts, faces
        and vertex colours.
    pose : Pose
        Determines vertex positions only.

    Returns
    -------
    PersonMesh
        In the person-local frame: metres, origin on the ground under the
        pelvis, ``z`` up, facing ``+x``, left side ``+y``; the lowest vertex
        is at ``z = 0`` (the planted foot).  About 2,000-3,500 triangles.
    """
    return HumanRig(appearance).build(pose)


def posed_vertices(appearance: Appearance, pose: Pose) -> list[np.ndarray]:
    """Only the vertex arrays of :func:`build_person` (same part order).

    For animation prefer ``rig = make_rig(appearance)`` once and
    ``rig.pose_vertices(pose)`` per frame.

    Returns
    -------
    list of (V_i, 3) float64 arrays
    """
    return HumanRig(appearance).pose_vertices(pose)


def person_to_world(person: PersonMesh, position_xy, heading_rad: float) -> PersonMesh:
    """Rotate ``person`` about z by ``heading_rad`` and move it to ``position_xy``.

    Parameters
    ----------
    person : PersonMesh
        In the person-local frame.
    position_xy : (2,) float
        World position of the local origin (metres); the ground stays at z=0.
    heading_rad : float
        Counter-clockwise rotation; 0 keeps the person facing ``+x``.

    Returns
    -------
    PersonMesh
        New object (input unchanged) with world-space parts and joints;
        ``footprint_radius`` is unchanged (it is about the person's axis).
    """
    c, s = math.cos(heading_rad), math.sin(heading_rad)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    xy = np.asarray(position_xy, dtype=float).reshape(-1)
    shift = np.array([xy[0], xy[1], 0.0])
    parts = []
    for part in person.parts:
        v = np.asarray(part.mesh.vertices) @ rot.T + shift
        parts.append(MeshPart(_trimesh(v, np.asarray(part.mesh.faces), vertex_colors(part.mesh)), part.semantic, part.material))
    joints = {k: rot @ np.asarray(v, dtype=float) + shift for k, v in person.joints.items()}
    return PersonMesh(parts, joints, person.footprint_radius)
