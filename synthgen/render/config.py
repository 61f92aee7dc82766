"""The render configuration: one flat, validated dataclass.

Every field is documented; :meth:`RenderConfig.validate` turns bad input
into a one-line :class:`~synthgen.errors.UsageError` before anything is
rendered or written.  It checks everything the command line checks, so
library callers get the same protection.
"""

from __future__ import annotations

import dataclasses
import datetime as dt
import math
import os
import re
from dataclasses import dataclass, field
from typing import Any

from synthgen.assets.bodies import DEFAULT_BODY_MODEL, check_body_model
from synthgen.backends import BACKENDS, check_device
from synthgen.backends.quality import DEFAULT_QUALITY, Quality, get_quality
from synthgen.core.timeofday import Site, parse_hours
from synthgen.render.cameras import DEFAULT_CAMERA, check_camera
from synthgen.dataset.paths import check_output_path
from synthgen.render.passes import check_passes
from synthgen.errors import UsageError
from synthgen.scene.catalog import scene_mix
from synthgen.scene.weather import check_weather_mode

MAX_CROWD = 5000
MAX_PIXELS = 4096 * 4096
MAX_SEED = 2**63 - 1   # numpy's SeedSequence takes any non-negative int; JSON and MOT tools need int64

#: The range of every numeric render flag: (low, high), both inclusive.  One rule for all of
#: them (:func:`check_number`): a finite number of the right kind within its range.
LIMITS: dict[str, tuple[float, float]] = {
    "--crowd": (0, MAX_CROWD),
    "--sequences": (1, 100_000),
    "--views": (1, 256),
    "--frames": (1, 100_000),
    "--fps": (0.01, 1000.0),
    "--samples": (1, 65_536),
    "--seed": (0, MAX_SEED),
    "--roi-max-depth": (0.01, 100_000.0),
    "--workers": (1, 256),
    "--latitude": (-90.0, 90.0),
    "--longitude": (-180.0, 180.0),
}
#: Caps on the derived totals, checked once the preset's crowd is known
#: (:func:`check_totals`): frames of the whole dataset, pixels of all of them, and the people
#: of one sequence times its frames (the walking simulation holds every person's every frame).
MAX_TOTAL_FRAMES = 1_000_000
MAX_TOTAL_PIXELS = 10**12
MAX_PERSON_FRAMES = 1_000_000


@dataclass
class RenderConfig:
    """What ``synthgen render`` renders.

    Attributes
    ----------
    crowd : int or None
        People per sequence; None takes the preset's default.  0..5000.
    hours : str
        ``day``, ``dawn``, ``dusk``, ``night``, an hour (``20.5``, ``20:30``) or a
        range (``6-9``); the hour is sampled per sequence.
    scene : str
        Preset name (a file ``scenes/NAME.toml``) or a path to a preset file; or a mix drawn
        per sequence: ``mix`` (every shipped preset) or ``NAME:W,NAME:W`` (relative weights),
        see :func:`synthgen.scene.catalog.scene_mix`.
    sequences : int
        Number of scene builds (each with its own crowd, hour and weather; with ``views``
        1, one sequence each).
    views : int
        Cameras per build, 1..256 (:mod:`synthgen.scene.views`): each view is stored as its own
        sequence, so the dataset holds ``sequences x views`` sequences; the build is sampled and
        built once for all of them.  ``views`` joins the derived totals (:func:`check_totals`).
    frames : int
        Frames per sequence.
    fps : float
        Frame rate of sequences, frames per second.
    resolution : tuple[int, int]
        (width, height) in pixels.
    samples : int or None
        Cycles path-tracing samples for RGB; None takes the ``quality``'s (ground
        truth always uses 1 unfiltered sample per pixel).
    seed : int
        Dataset seed; each sequence's seed derives from (seed, sequence).
    out : str
        Output folder.
    roi_max_depth : float
        Metres; the ROI pass marks finite depth at or below it.
    backend : str
        Renderer, by name: ``cycles``.
    site : Site
        Latitude/longitude/date/timezone that set the sun.
    overwrite : bool
        Replace a different dataset already in ``out``.
    resume : bool
        Continue the dataset in ``out``, rendering only frames missing from its manifest.
    workers : int
        Worker processes, each with its own Blender; sequences are the work units.
        The output does not depend on it.
    ray : str or None
        Ray cluster address (``auto`` = the running cluster, ``local`` = start one on
        this machine).
    camera : str
        ``clean`` (a perfect pinhole image) or ``cctv`` (lens distortion, sensor noise,
        exposure, white balance and compression, drawn per sequence from the preset's
        ``[camera_effects]``; see :mod:`synthgen.render.cameras`).
    quality : str
        ``draft``, ``standard`` or ``final``: the Cycles RGB samples, denoising, bounces
        and adaptive threshold, from the one table :data:`synthgen.backends.quality.QUALITIES`.
    device : str or None
        Cycles compute device: ``auto`` (OptiX > CUDA > HIP > oneAPI > CPU), ``cpu``,
        ``optix``, ``cuda``, ``hip`` or ``oneapi`` (:mod:`synthgen.backends.devices`).
        :func:`~synthgen.render.pipeline.render_dataset` replaces it by the kind it resolved
        to (None for a backend without Cycles) before recording the config, so
        ``dataset.json`` names the device kind, never ``auto``.
    people : str
        Body model (:mod:`synthgen.assets.bodies`): ``primitive`` (rigid lofted parts) or
        ``anny`` (skinned MakeHuman bodies; needs anny's cache, see ``scripts/setup.sh``).
    weather : str
        ``clear``, ``overcast``, ``fog``, ``rain`` or ``mix`` (drawn per sequence);
        :func:`synthgen.scene.weather.sample_weather`.  It changes only the image.
    passes : tuple of str
        Extra passes (``--passes``, :mod:`synthgen.render.passes`): ``normal``, ``flow``.
    """

    crowd: int | None = None
    hours: str = "day"
    scene: str = "festival_entrance"
    sequences: int = 2
    views: int = 1
    frames: int = 1
    fps: float = 10.0
    resolution: tuple[int, int] = (320, 240)
    samples: int | None = None
    seed: int = 0
    out: str = "out/synthgen"
    roi_max_depth: float = 200.0
    backend: str = "cycles"
    site: Site = field(default_factory=Site)
    overwrite: bool = False
    resume: bool = False
    workers: int = 1
    ray: str | None = None
    camera: str = DEFAULT_CAMERA
    quality: str = DEFAULT_QUALITY
    device: str | None = "auto"
    people: str = DEFAULT_BODY_MODEL
    weather: str = "clear"
    passes: tuple[str, ...] = ()

    def hour_range(self) -> tuple[float, float]:
        """Parsed ``hours``."""
        return parse_hours(self.hours)

    def validate(self) -> None:
        """Raise :class:`UsageError` for the first invalid field (writes nothing)."""
        for flag, value in (("--crowd", self.crowd), ("--sequences", self.sequences), ("--views", self.views),
                            ("--frames", self.frames),
                            ("--samples", self.samples), ("--seed", self.seed), ("--workers", self.workers)):
            if value is not None:
                check_number(flag, value, integer=True)
        for flag, value in (("--fps", self.fps), ("--roi-max-depth", self.roi_max_depth)):
            check_number(flag, value)
        self.hour_range()
        w, h = self.resolution
        if w <= 0 or h <= 0:
            raise UsageError(f"--resolution {w}x{h}: width and height must be positive")
        if w * h > MAX_PIXELS:
            raise UsageError(f"--resolution {w}x{h}: larger than 4096x4096")
        check_totals(self)
        if self.overwrite and self.resume:
            raise UsageError("--overwrite and --resume exclude each other")
        check_camera(self.camera)
        check_site(self.site)
        check_body_model(self.people)
        if self.backend not in BACKENDS:
            raise UsageError(f"--backend {self.backend!r}: unknown backend (known: {', '.join(BACKENDS)})")
        scene_mix(self.scene)
        check_weather_mode(self.weather)
        check_passes(self.passes, self.frames)
        self.rgb_quality()
        check_device(self.backend, self.device, probe=not self.ray)
        check_output_dir(self.out)

    def rgb_quality(self) -> Quality:
        """The Cycles RGB settings: ``quality``'s, with ``samples`` when given."""
        return get_quality(self.quality, self.samples)

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe resolved config (what ``dataset.json`` records)."""
        d = dataclasses.asdict(self)
        d["resolution"] = list(self.resolution)
        for transient in ("overwrite", "resume", "out", "workers", "ray"):
            d.pop(transient)
        d["samples"] = self.rgb_quality().samples   # what the quality resolved to
        if d.get("camera") == DEFAULT_CAMERA:
            d.pop("camera")   # clean datasets keep the dataset.json they always had
        if d.get("people") == "primitive":
            d.pop("people")   # and so do primitive-people datasets (the default before anny)
        if d.get("weather") == "clear":
            d.pop("weather")   # and clear-weather ones
        if d.get("passes"):
            d["passes"] = list(self.passes)
        else:
            d.pop("passes")    # and those without --passes
        if d.get("views") == 1:
            d.pop("views")   # and single-view ones
        return d


def parse_resolution(text: str) -> tuple[int, int]:
    """``"320x240"`` -> (320, 240); raises :class:`UsageError`."""
    match = re.fullmatch(r"\s*(-?\d+)\s*[xX]\s*(-?\d+)\s*", str(text))
    if not match:
        raise UsageError(f"--resolution {text!r}: expected WIDTHxHEIGHT, e.g. 320x240")
    w, h = int(match.group(1)), int(match.group(2))
    if w <= 0 or h <= 0:
        raise UsageError(f"--resolution {text}: width and height must be positive")
    return w, h


def check_number(flag: str, value: Any, lo: float | None = None, hi: float | None = None,
                 integer: bool = False) -> None:
    """The one rule for a numeric option: finite, an integer where ``integer``, within [lo, hi].

    ``lo`` and ``hi`` default to :data:`LIMITS` ``[flag]``.  Raises :class:`UsageError` naming
    the flag, the value and the range (the CLI prints it as one line, exit 2).
    """
    if lo is None or hi is None:
        lo, hi = LIMITS[flag]
    kind = "an integer" if integer else "a number"
    span = "..".join(str(b) if isinstance(b, int) else f"{b:g}" for b in (lo, hi))
    if isinstance(value, bool) or not isinstance(value, (int, float)) \
            or (integer and isinstance(value, float) and not value.is_integer()):
        raise UsageError(f"{flag} {value!r}: must be {kind} in {span}")
    # an int is compared as an int: Python's ints are unbounded, float() of a huge one overflows
    if (isinstance(value, float) and not math.isfinite(value)) or not lo <= value <= hi:
        digits = len(str(abs(value))) if isinstance(value, int) else 0
        shown = f"{str(value)[:12]}... ({digits} digits)" if digits > 30 else value
        raise UsageError(f"{flag} {shown}: must be {kind} in {span}")


def check_totals(config: "RenderConfig", crowd: int | None = None) -> None:
    """Cap the derived totals (:data:`MAX_TOTAL_FRAMES`, :data:`MAX_TOTAL_PIXELS`,
    :data:`MAX_PERSON_FRAMES`), naming the flags that make them; ``crowd`` is the people per
    sequence once known (the preset's default when ``--crowd`` is not given)."""
    frames = int(config.sequences) * int(config.views) * int(config.frames)
    named = f"--sequences {config.sequences} x " + (f"--views {config.views} x " if config.views != 1 else "") \
        + f"--frames {config.frames}"
    if frames > MAX_TOTAL_FRAMES:
        raise UsageError(f"{named} = {frames} frames: at most {MAX_TOTAL_FRAMES} frames per dataset")
    w, h = config.resolution
    pixels = frames * int(w) * int(h)
    if pixels > MAX_TOTAL_PIXELS:
        raise UsageError(f"{named} x --resolution {w}x{h} = "
                         f"{pixels:.3g} pixels: at most {MAX_TOTAL_PIXELS:.0e} per dataset")
    people = config.crowd if crowd is None else crowd
    if people is not None and int(people) * int(config.frames) > MAX_PERSON_FRAMES:
        flag = "--crowd" if config.crowd is not None else "the preset's crowd"
        raise UsageError(f"{flag} {people} x --frames {config.frames} = {int(people) * int(config.frames)} "
                         f"person-frames per sequence: at most {MAX_PERSON_FRAMES}")


def check_site(site: Site) -> None:
    """Refuse a latitude, longitude, date or timezone the sun model cannot use."""
    check_number("--latitude", site.latitude)
    check_number("--longitude", site.longitude)
    try:
        dt.date.fromisoformat(str(site.date))
    except ValueError:
        raise UsageError(f"--date {site.date!r}: expected YYYY-MM-DD") from None
    from zoneinfo import ZoneInfo, ZoneInfoNotFoundError

    try:
        ZoneInfo(str(site.timezone))
    except (ZoneInfoNotFoundError, ValueError):
        raise UsageError(f"--timezone {site.timezone!r}: unknown IANA timezone") from None


def check_output_dir(out: str | os.PathLike) -> None:
    """Refuse an output path that is a file or cannot be created/written
    (:func:`synthgen.dataset.paths.check_output_path`, shared by every subcommand's ``--out``)."""
    check_output_path(out, "--out")
