"""Drawing one sequence's CCTV camera from the preset's ``[camera_effects]`` ranges.

Per sequence, :func:`sample_camera_effects` draws a :class:`CameraEffects` from the
preset's ranges (:class:`synthgen.scene.schema.CameraEffectsRanges`) with its own random
stream, ``np.random.default_rng([sequence_seed, EFFECTS_STREAM])``, so the scene, the
camera pose and ``K`` are the same as under ``--camera clean``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from synthgen.core import lens as lensmath
from synthgen.core.camera import Camera
from synthgen.render.cameras.lens import DEFAULT_MAX_HFOV_DEG, corner_radius, render_size
from synthgen.scene.schema import CameraEffectsRanges, Preset

#: The random stream of the camera effects: ``default_rng([sequence_seed, EFFECTS_STREAM])``;
#: per-frame noise uses ``default_rng([sequence_seed, EFFECTS_STREAM, 1, frame])``.
EFFECTS_STREAM = 7


@dataclass(frozen=True)
class CameraEffects:
    """One sequence's camera, drawn by :func:`sample_camera_effects` (units per field).

    Attributes
    ----------
    barrel : float
        Fraction the image corner is pulled in by radial distortion (< 0: pincushion).
    dist : (5,) tuple of float
        ``[k1, k2, p1, p2, k3]`` (OpenCV) of the output ``K``: ``k1`` from ``barrel``, ``k2 = k3 = 0``.
    render_size : (int, int)
        Width, height of the wider pinhole render the lens is resampled from.
    chromatic_aberration_px : float
        Red/blue radial offset at the image corner, output pixels.
    vignetting : float
        Fraction of light lost at the image corner (falloff ``1 - v (r / r_corner)^2``).
    full_well_e, read_noise_e : float
        Electrons at full scale and unit gain; read noise, electrons rms.
    light_gain : float
        Sensor gain the light level asks for (:func:`light_gain`), before auto-exposure.
    exposure_target, exposure_speed : float
        Mean linear luminance aimed for; share of the log-exposure error corrected per frame.
    white_balance_strength, white_balance_speed, white_balance_tint : float
        Share of the grey-world cast removed; share of the error corrected per frame;
        the camera's red (+) / blue (-) bias as a log gain.
    downscale : float
        Stream size / output size.
    stream_size : (int, int)
        Width, height the image is compressed at before being upscaled back.
    codec : str
        ``"h264"`` or ``"jpeg"``.
    jpeg_quality, h264_qp, gop_frames : int
        JPEG quality (1-100); H.264 constant quantiser (0-51) and keyframe interval (frames).
    shutter_s : float
        Exposure time, seconds: the RGB's motion blur where it is rendered (:data:`synthgen.render.cameras.motion_blur.BLUR_KIND`).
    """

    barrel: float
    dist: tuple[float, float, float, float, float]
    render_size: tuple[int, int]
    chromatic_aberration_px: float
    vignetting: float
    full_well_e: float
    read_noise_e: float
    light_gain: float
    exposure_target: float
    exposure_speed: float
    white_balance_strength: float
    white_balance_speed: float
    white_balance_tint: float
    downscale: float
    stream_size: tuple[int, int]
    codec: str
    jpeg_quality: int
    h264_qp: int
    gop_frames: int
    shutter_s: float

    @property
    def gop(self) -> int:
        """Frames from one compression restart to the next (1 for JPEG: every frame stands alone)."""
        return self.gop_frames if self.codec == "h264" else 1

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe parameters, grouped by effect (what ``meta["camera_effects"]`` holds, less ``frame``)."""
        compression: dict[str, Any] = {"codec": self.codec}
        if self.codec == "h264":
            compression.update(qp=self.h264_qp, gop_frames=self.gop_frames, encoder="libx264 (PyAV)")
        else:
            compression.update(quality=self.jpeg_quality, encoder="OpenCV imencode")
        return {
            "model": "cctv",
            "lens": {"model": "brown-conrady (OpenCV)", "barrel": self.barrel, "dist": list(self.dist),
                     "render_size": list(self.render_size)},
            "chromatic_aberration_px": self.chromatic_aberration_px,
            "vignetting": self.vignetting,
            "sensor": {"full_well_e": self.full_well_e, "read_noise_e": self.read_noise_e,
                       "light_gain": self.light_gain},
            "exposure": {"target": self.exposure_target, "speed": self.exposure_speed},
            "white_balance": {"strength": self.white_balance_strength, "speed": self.white_balance_speed,
                              "tint": self.white_balance_tint},
            "resample": {"downscale": self.downscale, "stream_size": list(self.stream_size)},
            "compression": compression,
            "shutter_s": self.shutter_s,
            "motion_blur": False,   # CctvCamera.record_motion_blur sets it where the backend blurs
        }


def max_hfov_deg(preset: Preset) -> float:
    """Widest horizontal field of view a sequence of ``preset`` can draw, degrees."""
    hfov = preset.camera.hfov_deg
    return float(hfov[1]) if hfov else DEFAULT_MAX_HFOV_DEG


def dataset_render_size(presets: Sequence[Preset], width: int, height: int) -> tuple[int, int]:
    """The pinhole render size of every sequence of a ``--camera cctv`` dataset drawn from ``presets``
    (see :func:`synthgen.render.cameras.lens.render_size`): the widest canvas any of their
    ``[camera_effects]`` lenses needs, so one backend serves all sequences (and a whole mix)."""
    sizes = [render_size(width, height, p.camera_effects.barrel, p.camera_effects.tangential, max_hfov_deg(p))
             for p in presets]
    return max(w for w, _ in sizes), max(h for _, h in sizes)


def light_gain(sun_elevation: float, indoor: bool = False) -> float:
    """Sensor gain the light level asks for, on top of the renderer's exposure (1 in daylight).

    Log-interpolated over the sun's elevation (degrees): 1 above 10 deg, 2 at
    2 deg, 5 at -4 deg (twilight), 12 below -12 deg (night under lamps).
    Indoor presets are lit by lamps: 3.
    """
    if indoor:
        return 3.0
    return float(np.exp(np.interp(sun_elevation, [-12.0, -4.0, 2.0, 10.0], np.log([12.0, 5.0, 2.0, 1.0]))))


def _stream_size(width: int, height: int, scale: float, even: bool) -> tuple[int, int]:
    def side(n: int) -> int:
        s = max(16, int(round(n * scale)))
        s = min(s, n)
        return s - (s % 2) if even else s
    return side(width), side(height)


def sample_camera_effects(ranges: CameraEffectsRanges, camera: Camera, *, seed: int, sun_elevation: float,
                          indoor: bool, frames: int, canvas: tuple[int, int]) -> CameraEffects:
    """Draw one sequence's camera effects from its own stream ``default_rng([seed, 7])``.

    Parameters
    ----------
    ranges : CameraEffectsRanges
        The preset's ``[camera_effects]``.
    camera : Camera
        The sequence's (output) camera: ``k1`` depends on its field of view.
    seed : int
        The sequence seed.
    sun_elevation : float
        Degrees; sets :func:`light_gain`.
    indoor : bool
        The preset's ``indoor``.
    frames : int
        Frames per sequence (``codec = "auto"``: H.264 for 2 or more).
    canvas : (int, int)
        The dataset's pinhole render size (:func:`dataset_render_size`).
    """
    rng = np.random.default_rng([int(seed), EFFECTS_STREAM])

    def draw(name: str) -> float:
        lo, hi = getattr(ranges, name)
        return float(rng.uniform(lo, hi))

    # every value is drawn, in this order, whatever the codec: the stream never shifts
    barrel = draw("barrel")
    p1, p2 = draw("tangential"), draw("tangential")
    values = {name: draw(name) for name in (
        "chromatic_aberration_px", "vignetting", "full_well_e", "read_noise_e", "exposure_target",
        "exposure_speed", "white_balance_strength", "white_balance_speed", "white_balance_tint", "downscale",
        "jpeg_quality", "h264_qp", "gop_frames", "shutter_s")}
    codec = ranges.codec if ranges.codec != "auto" else ("h264" if frames > 1 else "jpeg")
    k1 = lensmath.k1_for_barrel(barrel, corner_radius(camera.width, camera.height, camera.focal_px)) if barrel else 0.0
    return CameraEffects(
        barrel=barrel, dist=(k1, 0.0, p1, p2, 0.0), render_size=(int(canvas[0]), int(canvas[1])),
        chromatic_aberration_px=values["chromatic_aberration_px"], vignetting=values["vignetting"],
        full_well_e=values["full_well_e"], read_noise_e=values["read_noise_e"],
        light_gain=light_gain(sun_elevation, indoor),
        exposure_target=values["exposure_target"], exposure_speed=values["exposure_speed"],
        white_balance_strength=values["white_balance_strength"], white_balance_speed=values["white_balance_speed"],
        white_balance_tint=values["white_balance_tint"], downscale=values["downscale"],
        stream_size=_stream_size(camera.width, camera.height, values["downscale"], even=codec == "h264"),
        codec=codec, jpeg_quality=int(round(values["jpeg_quality"])), h264_qp=int(round(values["h264_qp"])),
        gop_frames=max(1, int(round(values["gop_frames"]))), shutter_s=values["shutter_s"])


