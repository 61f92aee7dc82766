"""Time of day: parsing ``--hours`` and the sun's position from hour, date and place.

Solar geometry comes from the maintained ``astral`` package (NOAA algorithms),
not hand-written astronomy.
"""

from __future__ import annotations

import datetime as dt
import re
from dataclasses import dataclass
from zoneinfo import ZoneInfo

from synthgen.errors import UsageError

import numpy as np

#: Named ranges of local hours (sampled uniformly per sequence).  For the
#: default site in early April: sunrise ~07:05, sunset ~20:15 CEST.
NAMED_HOURS: dict[str, tuple[float, float]] = {
    "day": (9.5, 17.5),
    "dawn": (6.4, 7.6),
    "dusk": (19.9, 21.0),
    "night": (21.7, 23.9),
}


class HoursError(UsageError):
    """``--hours`` did not parse."""


@dataclass(frozen=True)
class Site:
    """Where and when the scene is, for the sun.

    Attributes
    ----------
    latitude, longitude : float
        Degrees (north, east positive).  Default: the Paaspop festival site near
        Schijndel, NL.
    date : str
        ISO date, default early April (Paaspop is held around Easter).
    timezone : str
        IANA zone in which the hours are local time.
    """

    latitude: float = 51.6206
    longitude: float = 5.4352
    date: str = "2026-04-04"
    timezone: str = "Europe/Amsterdam"


def parse_hours(text: str) -> tuple[float, float]:
    """Parse ``day|dawn|dusk|night|H|H1-H2`` into a (lo, hi) range of local hours.

    ``H`` may be fractional (``20.5``) or ``HH:MM``.  ``H1 > H2`` wraps past
    midnight (``22-2``).  Raises :class:`HoursError` with a one-line message.
    """
    text = str(text).strip().lower()
    if text in NAMED_HOURS:
        return NAMED_HOURS[text]
    parts = re.fullmatch(r"([0-9:.]+)\s*(?:-\s*([0-9:.]+))?", text)
    if not parts:
        raise HoursError(f"--hours {text!r}: expected day, dawn, dusk, night, an hour like 20.5 or 20:30, "
                         f"or a range like 6-9")
    lo = _parse_hour(parts.group(1), text)
    hi = _parse_hour(parts.group(2), text) if parts.group(2) else lo
    return lo, hi


def _parse_hour(token: str, text: str) -> float:
    try:
        if ":" in token:
            hh, mm = token.split(":")
            if not (mm.isdigit() and int(mm) < 60):
                raise ValueError
            value = int(hh) + int(mm) / 60.0
        else:
            value = float(token)
    except ValueError:
        raise HoursError(f"--hours {text!r}: {token!r} is not an hour") from None
    if not 0.0 <= value <= 24.0:
        raise HoursError(f"--hours {text!r}: hours must lie in 0-24, got {value:g}")
    return value % 24.0 if value == 24.0 else value


def sample_hour(hours: tuple[float, float], rng: np.random.Generator) -> float:
    """Draw a local hour uniformly from ``hours`` (wrapping midnight if lo > hi)."""
    lo, hi = hours
    span = (hi - lo) % 24.0 if hi != lo else 0.0
    return float((lo + rng.uniform(0.0, span)) % 24.0) if span else float(lo)


def sun_position(hour: float, site: Site = Site()) -> tuple[float, float]:
    """Sun (elevation, azimuth) in degrees at local ``hour`` on ``site.date``.

    Azimuth is the compass bearing (0 = north, 90 = east); elevation is above
    the horizon, negative at night (refraction-corrected, as astral reports).
    """
    from astral import Observer
    from astral.sun import azimuth, elevation

    day = dt.date.fromisoformat(site.date)
    seconds = int(round(hour * 3600.0)) % 86400
    when = dt.datetime.combine(day, dt.time(seconds // 3600, (seconds // 60) % 60, seconds % 60),
                               tzinfo=ZoneInfo(site.timezone))
    observer = Observer(latitude=site.latitude, longitude=site.longitude)
    return float(elevation(observer, when)), float(azimuth(observer, when))


def period(sun_elevation_deg: float) -> str:
    """``day`` / ``twilight`` / ``night`` from the sun's elevation (civil twilight ends at -6 deg)."""
    if sun_elevation_deg > 6.0:
        return "day"
    if sun_elevation_deg > -6.0:
        return "twilight"
    return "night"


def sun_direction_world(elevation_deg: float, azimuth_deg: float) -> np.ndarray:
    """Unit vector from the scene towards the sun, in world axes (x east, y north, z up)."""
    el, az = np.radians(elevation_deg), np.radians(azimuth_deg)
    return np.array([np.cos(el) * np.sin(az), np.cos(el) * np.cos(az), np.sin(el)])
