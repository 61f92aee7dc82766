"""The body component: trunk, neck, head, arms and legs with the clothes on them, and the shoes.

Clothing is realised as colour slots on the lofted rings: a top covers the torso
and upper arms (and forearms with long sleeves), bottoms cover the pelvis and
legs (trousers), the thighs (shorts) or hang from the hips (skirt).  Garments
worn over skin (short sleeves, shorts, skirt) are separate, slightly wider
open tubes.  Positions are rest-pose reference metres.
"""

from __future__ import annotations

import numpy as np

from .head import add_head
from .loft import loft, zloft
from .pieces import SLOT_BOTTOM, SLOT_SHOE, SLOT_SKIN, SLOT_TOP, SLOT_TOP2, PieceList, SlotSpec
from .proportions import Proportions
from .styles import Style

_SIDES = (("l", 1.0), ("r", -1.0))  # side prefix and the sign of its y coordinate


def top_colours(style: Style) -> tuple[SlotSpec, tuple[int, int]]:
    """Colour slots of the top and its colour cell size ``(ring steps, sectors)`` for the loft.

    Stripes alternate consecutive ring bands, checks use the parity of band plus sector;
    cells of size 1 duplicate vertices on their borders so that colours stay crisp.
    """
    c0, c1 = SLOT_TOP, SLOT_TOP2
    if style.top_pattern == "plain":
        return c0, (0, 0)
    if style.top_pattern == "stripes":
        return (lambda band, cell: np.where(band % 2 == 0, c0, c1)), (1, 0)
    return (lambda band, cell: np.where((band + cell) % 2 == 0, c0, c1)), (1, 1)


def add_body(pieces: PieceList, style: Style, pr: Proportions) -> None:
    """Add the body of a bald person of ``style`` (hair and accessories are other components)."""
    top_col, cells = top_colours(style)
    _add_trunk(pieces, style, pr, top_col, cells)
    _add_neck(pieces, pr)
    add_head(pieces, pr)
    _add_arms(pieces, style, pr, top_col, cells)
    _add_legs(pieces, style, pr)


def _add_trunk(pieces: PieceList, style: Style, pr: Proportions, top_col: SlotSpec, cells: tuple[int, int]) -> None:
    tgr, tgs = cells
    g = pr.g
    bottom = SLOT_BOTTOM
    zs, rx, ry, cx, _ = pr.torso
    pieces.add("spine", zloft(zs, rx, ry, cx, n_sect=16, p=2.4, cap0=True, cap1=(cx[-1], 0.0, 1.495),
                              gr=tgr, gs=tgs), top_col, "fabric")
    pz, prx, pry, pcx, _ = pr.pelvis
    pieces.add("pelvis", zloft(pz[::-1], prx[::-1], pry[::-1], pcx[::-1], n_sect=16, p=2.4,
                               cap0=True, cap1=(-0.006, 0.0, 0.795)), bottom, "fabric")
    if style.bottom_style == "skirt":
        sk = np.array([
            [1.05, 0.098, 0.134],
            [1.00, 0.124, 0.178],
            [0.92, 0.134, 0.198],
            [0.80, 0.155, 0.218],
            [0.68, 0.177, 0.236],
            [0.60, 0.190, 0.247],
        ])
        pieces.add("pelvis", zloft(sk[:, 0], sk[:, 1] * g, sk[:, 2] * g, -0.008, n_sect=16, p=2.2,
                                   cap0=True, cap1=False), bottom, "fabric")


def _add_neck(pieces: PieceList, pr: Proportions) -> None:
    b = pr.build
    nz = np.array([1.42, 1.47, 1.52, 1.57])
    pieces.add("neck", zloft(nz, np.array([0.054, 0.050, 0.048, 0.047]) * (0.93 + 0.2 * b),
                             np.array([0.060, 0.054, 0.051, 0.050]) * (0.93 + 0.2 * b),
                             np.array([-0.004, 0.0, 0.006, 0.010]), n_sect=10), SLOT_SKIN, "skin")


def _add_arms(pieces: PieceList, style: Style, pr: Proportions, top_col: SlotSpec, cells: tuple[int, int]) -> None:
    tgr, tgs = cells
    gl, sy, b = pr.gl, pr.sy, pr.build
    skin = SLOT_SKIN
    uz = np.array([1.434, 1.424, 1.39, 1.33, 1.25, 1.17, 1.12])
    urx = np.array([0.022, 0.040, 0.049, 0.047, 0.042, 0.039, 0.035])
    ury = np.array([0.022, 0.040, 0.049, 0.046, 0.041, 0.038, 0.035])
    fz = np.array([1.135, 1.11, 1.05, 0.97, 0.90, 0.865])
    frx = np.array([0.032, 0.038, 0.041, 0.034, 0.028, 0.026])
    fry = np.array([0.031, 0.036, 0.038, 0.030, 0.022, 0.020])
    hz = np.array([0.875, 0.85, 0.80, 0.75, 0.72, 0.69, 0.676])
    hrx = np.array([0.022, 0.032, 0.045, 0.046, 0.042, 0.036, 0.025])
    hry = np.array([0.017, 0.018, 0.017, 0.015, 0.012, 0.010, 0.008])
    long_sl = style.sleeves == "long"
    ext = 0.006 if long_sl else 0.0  # cloth thickness
    for side, sg in _SIDES:
        yc = sg * sy
        arm_mat = "fabric" if long_sl else "skin"
        pieces.add(side + "_upperarm", zloft(uz, urx * gl + ext, ury * gl + ext, 0.0, yc, n_sect=10,
                                             cap1=(0.0, yc, 1.098), gr=tgr, gs=tgs),
                   top_col if long_sl else skin, arm_mat)
        if not long_sl:  # short sleeve tube over the upper half of the upper arm
            sz = uz[:5].copy()
            sz[-1] = 1.27
            srx = np.interp(sz[::-1], uz[::-1], urx[::-1])[::-1] * gl + np.array([0.003, 0.006, 0.008, 0.010, 0.013])
            sry = np.interp(sz[::-1], uz[::-1], ury[::-1])[::-1] * gl + np.array([0.003, 0.006, 0.008, 0.010, 0.013])
            pieces.add(side + "_upperarm", zloft(sz, srx, sry, 0.0, yc, n_sect=10, cap1=False,
                                                 gr=tgr, gs=tgs), top_col, "fabric")
        fext = np.array([0.0, 0.0, 0.0, 0.0, 0.004, 0.006]) if long_sl else 0.0  # slightly wider cuffs
        pieces.add(side + "_forearm", zloft(fz, frx * gl + ext + fext, fry * gl + ext + fext, 0.0, yc, n_sect=10,
                                            cap1=(0.0, yc, 0.852), gr=tgr, gs=tgs),
                   top_col if long_sl else skin, arm_mat)
        pieces.add(side + "_hand", zloft(hz, hrx * (0.95 + 0.1 * b), hry * (0.95 + 0.1 * b), 0.004, yc,
                                         n_sect=8, cap1=(0.006, yc, 0.668)), skin, "skin")


def _add_legs(pieces: PieceList, style: Style, pr: Proportions) -> None:
    gl, hy, b = pr.gl, pr.hy, pr.build
    skin, bottom = SLOT_SKIN, SLOT_BOTTOM
    trousers = style.bottom_style == "trousers"
    tz = np.array([0.97, 0.90, 0.80, 0.70, 0.60, 0.53, 0.49])
    trx = np.array([0.066, 0.080, 0.078, 0.069, 0.059, 0.051, 0.046])
    try_ = np.array([0.078, 0.084, 0.076, 0.066, 0.056, 0.049, 0.044])
    tcx = np.array([-0.004, -0.002, 0.004, 0.006, 0.006, 0.004, 0.002])
    kz = np.array([0.535, 0.49, 0.40, 0.30, 0.20, 0.12, 0.08])
    krx = np.array([0.045, 0.049, 0.053, 0.047, 0.037, 0.031, 0.029])
    kry = np.array([0.044, 0.047, 0.050, 0.043, 0.035, 0.029, 0.030])
    kcx = np.array([0.004, 0.002, -0.010, -0.008, -0.003, -0.002, -0.004])
    tg = 0.90 + 0.34 * b  # thighs get a little heavier than other limbs
    for side, sg in _SIDES:
        yc = sg * hy
        tcy = yc - sg * np.array([0.0, 0.0, 0.004, 0.008, 0.010, 0.010, 0.010])  # knees slightly inward
        ext = 0.006 if trousers else 0.0
        pieces.add(side + "_thigh", zloft(tz, trx * tg + ext, try_ * tg + ext, tcx, tcy, n_sect=12,
                                          cap1=(0.002, yc - sg * 0.01, 0.475)),
                   bottom if trousers else skin, "fabric" if trousers else "skin")
        if style.bottom_style == "shorts":
            sz = np.array([0.975, 0.90, 0.80, 0.70, 0.66])
            srx = np.interp(sz[::-1], tz[::-1], trx[::-1])[::-1] * tg + np.array([0.006, 0.008, 0.010, 0.013, 0.015])
            sry = np.interp(sz[::-1], tz[::-1], try_[::-1])[::-1] * tg + np.array([0.006, 0.008, 0.010, 0.013, 0.015])
            scy = np.interp(sz[::-1], tz[::-1], tcy[::-1])[::-1]
            scx = np.interp(sz[::-1], tz[::-1], tcx[::-1])[::-1]
            pieces.add(side + "_thigh", zloft(sz, srx, sry, scx, scy, n_sect=12, cap1=False), bottom, "fabric")
        if trousers:
            hem = np.array([0.0, 0.0, 0.0, 0.002, 0.008, 0.014, 0.017])  # flared above the shoe
            pieces.add(side + "_shin", zloft(kz, krx * gl + 0.006 + hem, kry * gl + 0.006 + hem, kcx * 0.6,
                                             yc - sg * 0.01, n_sect=12, cap1=(0.0, yc - sg * 0.01, 0.07)),
                       bottom, "fabric")
        else:
            pieces.add(side + "_shin", zloft(kz, krx * gl, kry * gl, kcx, yc - sg * 0.01, n_sect=12,
                                             cap1=(-0.004, yc - sg * 0.01, 0.062)), skin, "skin")
        _add_shoe(pieces, pr, side, yc)


def _add_shoe(pieces: PieceList, pr: Proportions, side: str, yc: float) -> None:
    fs = 1.0 + 0.04 * pr.build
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
    pieces.add(side + "_foot", loft(centres, 0.5 * top, hw, (0.0, 0.0, 1.0), (0.0, 1.0, 0.0), n_sect=10, p=3.0,
                                    cap0=(-0.078 * fs, yc, 0.028), cap1=(0.210 * fs, yc, 0.016)), SLOT_SHOE, "matte")
