"""Weather: what a sequence's sky and air are like, drawn per sequence.

Weather changes only the image.  It is drawn from its own random stream
(``[seed, 41, sequence]``), so the camera, the crowd and every label pass are
the same under any weather for the same seed; backends apply it to shading,
the sky and the air only (never to geometry).

Parameters (all recorded in each frame's meta under ``weather``):

``kind``
    ``clear``, ``overcast``, ``fog`` or ``rain``.
``cloud_cover``
    Fraction of the sky covered by cloud, 0..1.
``fog_density``
    Extinction coefficient of the air in 1/m (0: none).  Meteorological
    visibility is ``3.912 / fog_density`` (Koschmieder).
``rain_rate``
    Rain intensity 0..1 (0: dry); drives the streak density in the image.
``wetness``
    How wet surfaces are, 0..1: darker albedo, lower roughness.
``puddles``
    Fraction of the ground under standing water, 0..1 (reflective).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any, Mapping

import numpy as np

from synthgen.errors import UsageError

#: Weather kinds a sequence can have.
WEATHER_KINDS: tuple[str, ...] = ("clear", "overcast", "fog", "rain")
#: Values of ``--weather``: a kind for every sequence, or ``mix`` (drawn per sequence).
WEATHER_MODES: tuple[str, ...] = WEATHER_KINDS + ("mix",)
#: Default mix weights (``--weather mix``).
MIX_WEIGHTS: dict[str, float] = {"clear": 0.4, "overcast": 0.25, "fog": 0.15, "rain": 0.2}


@dataclass(frozen=True)
class Weather:
    """One sequence's weather (see the module docstring for the fields and units)."""

    kind: str = "clear"
    cloud_cover: float = 0.1
    fog_density: float = 0.0
    rain_rate: float = 0.0
    wetness: float = 0.0
    puddles: float = 0.0

    @property
    def visibility_m(self) -> float:
        """Meteorological visibility in metres (inf without fog)."""
        return float("inf") if self.fog_density <= 0 else 3.912 / self.fog_density

    def to_dict(self) -> dict[str, Any]:
        return {k: (round(v, 6) if isinstance(v, float) else v) for k, v in asdict(self).items()}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any] | None) -> "Weather":
        """Inverse of :meth:`to_dict`; ``None`` (datasets before weather existed) is clear."""
        if not data:
            return cls()
        return cls(**{k: data[k] for k in cls.__dataclass_fields__ if k in data})


def check_weather_mode(value: str, flag: str = "--weather") -> str:
    """Return ``value`` if it is a weather mode, else raise :class:`UsageError` naming ``flag``."""
    if value not in WEATHER_MODES:
        raise UsageError(f"{flag} {value!r}: must be one of {', '.join(WEATHER_MODES)}")
    return value


def sample_weather(mode: str, seed: int, sequence: int, *, indoor: bool = False,
                   weights: Mapping[str, float] | None = None) -> Weather:
    """Draw sequence ``sequence``'s weather under ``--weather mode``.

    Parameters
    ----------
    mode : str
        One of :data:`WEATHER_MODES`.
    seed, sequence : int
        The dataset seed and sequence index; the draw uses its own stream so it
        never shifts any other random choice.
    indoor : bool
        Indoor presets have no weather: always ``clear`` with no cloud.
    weights : mapping, optional
        Kind -> weight for ``mix`` (default :data:`MIX_WEIGHTS`).
    """
    check_weather_mode(mode)
    if indoor:
        return Weather("clear", cloud_cover=0.0)
    rng = np.random.default_rng([seed, 41, sequence])
    if mode == "mix":
        table = dict(MIX_WEIGHTS if weights is None else weights)
        kinds = [k for k in WEATHER_KINDS if table.get(k, 0.0) > 0]
        p = np.array([table[k] for k in kinds], dtype=float)
        kind = kinds[int(rng.choice(len(kinds), p=p / p.sum()))]
    else:
        kind = mode
    u = rng.uniform(size=6)   # always six draws: the parameters never depend on which kind came first
    if kind == "clear":
        return Weather(kind, cloud_cover=float(0.35 * u[0]))
    if kind == "overcast":
        return Weather(kind, cloud_cover=float(0.85 + 0.15 * u[0]), wetness=float(0.15 * u[1]))
    if kind == "fog":
        visibility = float(np.exp(np.log(60.0) + u[2] * (np.log(600.0) - np.log(60.0))))   # 60-600 m
        return Weather(kind, cloud_cover=1.0, fog_density=3.912 / visibility, wetness=float(0.3 * u[1]))
    rate = float(0.3 + 0.7 * u[3])
    return Weather(kind, cloud_cover=float(0.9 + 0.1 * u[0]), fog_density=float(3.912 / (1500.0 + 2500.0 * u[2])),
                   rain_rate=rate, wetness=float(0.6 + 0.4 * u[4]), puddles=float(0.05 + 0.3 * u[5] * rate))
