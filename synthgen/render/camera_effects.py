"""The CCTV camera model of ``--camera cctv``: every effect, numpy and OpenCV only.

A cheap CCTV camera does not deliver the renderer's pinhole image.  Per
sequence, :func:`sample_camera_effects` draws a :class:`CameraEffects` from the
preset's ``[camera_effects]`` ranges (:class:`synthgen.scene.schema.CameraEffectsRanges`)
with its own random stream, ``np.random.default_rng([sequence_seed, 7])``, so
the scene, the camera pose and ``K`` are the same as under ``--camera clean``.
:class:`CctvCamera` then turns each rendered frame into what the camera
records, in the order light takes through a camera:

1. **lens** (:mod:`synthgen.render.lens`): Brown–Conrady barrel and tangential
   distortion, resampled from a wider pinhole render; labels by nearest
   neighbour, RGB bilinearly in linear light, with lateral **chromatic
   aberration** (red scaled out, blue in);
2. **vignetting** (:func:`vignetting_map`): light falls off towards the corners;
3. **auto-exposure** (:func:`auto_exposure`): a gain that moves towards the
   target mean luminance by a share of the error each frame (so it lags behind
   a change of light across a sequence);
4. **sensor noise** (:func:`sensor_noise`): shot noise and read noise in
   electrons, at a sensor gain that grows as light falls (the sun's elevation,
   :func:`light_gain`, times the exposure gain): night frames are noisy;
5. **white balance** (:func:`white_balance`): a grey-world estimate that removes
   only part of the light's colour cast (sodium lamps stay warm at night),
   plus the camera's own tint, following the light with a lag;
6. sRGB encoding, then **resampling** (:func:`downscale`, :func:`upscale`) to a
   smaller stream and back, and **compression** around the small stream:
   H.264 at a constant quantiser for sequences (:class:`H264Stream`, PyAV's
   own FFmpeg/libx264), JPEG for single frames (:func:`jpeg_roundtrip`).

Before all of them, **motion blur**: with a backend that renders it (Cycles,
``renders_motion_blur``) and people that move (sequences of 2+ frames), the RGB
is integrated over the exposure ``shutter_s`` centred on the frame instant, each
vertex moving with its velocity at that instant (:func:`vertex_velocities`:
deformation blur, the limbs' swing included).  The labels are rendered sharp at
the shutter's mid-time, the frame instant, the same bytes as without blur.

Effects 2-6 and the blur touch only the RGB; the labels see only the lens.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from synthgen.core import lens as lensmath
from synthgen.core.camera import Camera
from synthgen.render.lens import DEFAULT_MAX_HFOV_DEG, LensWarp, corner_radius, render_size
from synthgen.scene.schema import CameraEffectsRanges, parse

#: The random stream of the camera effects: ``default_rng([sequence_seed, EFFECTS_STREAM])``;
#: per-frame noise uses ``default_rng([sequence_seed, EFFECTS_STREAM, 1, frame])``.
EFFECTS_STREAM = 7
#: Rec. 709 luminance weights of linear RGB.
LUMA = np.array([0.2126, 0.7152, 0.0722], dtype=np.float32)
#: Auto-exposure gain limits, log2.
EXPOSURE_LIMITS = (-3.0, 4.0)
#: White-balance gain limits, natural log.
WB_LIMIT = math.log(2.0)

_DECODE = np.where(np.arange(256) / 255.0 <= 0.04045, np.arange(256) / 255.0 / 12.92,
                   ((np.arange(256) / 255.0 + 0.055) / 1.055) ** 2.4).astype(np.float32)
_LEVELS = 4096
_ENCODE = np.round(255.0 * np.where(np.linspace(0, 1, _LEVELS + 1) <= 0.0031308,
                                    np.linspace(0, 1, _LEVELS + 1) * 12.92,
                                    1.055 * np.linspace(0, 1, _LEVELS + 1) ** (1 / 2.4) - 0.055)).astype(np.uint8)


# --------------------------------------------------------------------------- colour

def srgb_to_linear(rgb: np.ndarray) -> np.ndarray:
    """(..., 3) uint8 sRGB -> float32 linear light in [0, 1]."""
    return _DECODE[np.asarray(rgb, dtype=np.uint8)]


def linear_to_srgb(linear: np.ndarray) -> np.ndarray:
    """float linear light (clipped to [0, 1]) -> uint8 sRGB (4096-level table)."""
    idx = np.clip(np.asarray(linear, dtype=np.float32) * _LEVELS + 0.5, 0, _LEVELS).astype(np.intp)
    return _ENCODE[idx]


# --------------------------------------------------------------------------- the sampled parameters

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
        Exposure time, seconds: the RGB's motion blur where it is rendered (:data:`BLUR_KIND`).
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


def effect_ranges(preset: dict) -> CameraEffectsRanges:
    """The typed ``[camera_effects]`` table of a preset dict (defaults when absent)."""
    return parse(CameraEffectsRanges, preset.get("camera_effects", {}), f"preset {preset.get('name')}",
                 "camera_effects")


def max_hfov_deg(preset: dict) -> float:
    """Widest horizontal field of view a sequence of ``preset`` can draw, degrees."""
    hfov = (preset.get("camera") or {}).get("hfov_deg")
    return float(hfov[1]) if hfov else DEFAULT_MAX_HFOV_DEG


def dataset_render_size(preset: dict, width: int, height: int) -> tuple[int, int]:
    """The pinhole render size of every sequence of a ``--camera cctv`` dataset (see
    :func:`synthgen.render.lens.render_size`): one size, so one backend serves all sequences."""
    ranges = effect_ranges(preset)
    return render_size(width, height, ranges.barrel, ranges.tangential, max_hfov_deg(preset))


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


# --------------------------------------------------------------------------- motion blur

#: What the motion blur models, recorded as ``camera_effects.motion_blur_kind``: every vertex moves
#: along its own velocity (translation, turning and the limbs' swing), not the body as one rigid piece.
BLUR_KIND = "deformation"


def vertex_velocities(before: list, after: list, seconds: float) -> list[np.ndarray]:
    """Per-vertex world velocities (m/s) of each person at a frame instant, from the same people
    posed ``seconds`` apart around it (:class:`synthgen.scene.model.PersonGeometry` lists in the
    same order, same topology): ``(after - before) / seconds``, one (V, 3) float32 array each.

    ``before`` and ``after`` are frames ``f - 1`` and ``f + 1`` (a central difference, 2 frame
    intervals), or ``f`` and a neighbour at a sequence's ends (one interval).
    """
    if seconds <= 0:
        raise ValueError(f"seconds must be positive, got {seconds}")
    out = []
    for b, a in zip(before, after):
        if a.id != b.id or a.vertices.shape != b.vertices.shape:
            raise ValueError(f"person {a.id} changed topology between frames")
        out.append(((np.asarray(a.vertices, dtype=np.float64) - b.vertices) / seconds).astype(np.float32))
    return out


# --------------------------------------------------------------------------- the effects, one function each

def vignetting_map(width: int, height: int, K: np.ndarray, strength: float) -> np.ndarray:
    """(H, W) float32 light falloff ``1 - strength * (r / r_corner)^2`` about the principal point."""
    u, v = np.meshgrid(np.arange(width, dtype=np.float64), np.arange(height, dtype=np.float64))
    r2 = ((u - K[0, 2]) ** 2 + (v - K[1, 2]) ** 2) / (width * width / 4.0 + height * height / 4.0)
    return (1.0 - strength * r2).astype(np.float32)


def mean_luminance(linear: np.ndarray) -> float:
    """Mean Rec. 709 luminance of (H, W, 3) linear RGB (what the auto-exposure meters)."""
    return float(np.asarray(linear, dtype=np.float32).reshape(-1, 3).mean(axis=0) @ LUMA)


def auto_exposure(previous: float | None, meter: float, target: float, speed: float) -> float:
    """The next exposure, log2 gain: a share ``speed`` of the way to ``target / meter``.

    ``previous`` None (a sequence's first frame) starts converged.  Limited to
    :data:`EXPOSURE_LIMITS`.
    """
    goal = float(np.clip(math.log2(target / max(meter, 1e-5)), *EXPOSURE_LIMITS))
    return goal if previous is None else float(previous + speed * (goal - previous))


def white_balance(previous: tuple[float, float] | None, means: np.ndarray, strength: float, tint: float,
                  speed: float) -> tuple[float, float]:
    """The next white balance: natural-log gains (red, blue) relative to green.

    Grey world along the warm/cool axis only (as a camera moves along the
    colour temperature of light): the red/blue imbalance of the channel means
    is removed by the share ``strength`` (a camera removes only part of a
    cast, so sodium-lit night frames stay warm), and the camera's ``tint``
    added; a share ``speed`` of the way from ``previous`` (None: start
    converged).  Limited to +-log 2.
    """
    r, _, b = (max(float(m), 1e-6) for m in means)
    warm = 0.5 * math.log(r / b)
    goal = (float(np.clip(-strength * warm + tint, -WB_LIMIT, WB_LIMIT)),
            float(np.clip(strength * warm - tint, -WB_LIMIT, WB_LIMIT)))
    if previous is None:
        return goal
    return (previous[0] + speed * (goal[0] - previous[0]), previous[1] + speed * (goal[1] - previous[1]))


def sensor_noise(linear: np.ndarray, gain: float, full_well_e: float, read_noise_e: float,
                 rng: np.random.Generator) -> np.ndarray:
    """Shot and read noise on (H, W, 3) float32 linear RGB (full scale = 1) at sensor ``gain``.

    A value ``y`` collected ``y * full_well_e / gain`` electrons; Poisson shot
    noise and Gaussian read noise (``read_noise_e`` electrons rms) give, in
    output units, ``sigma^2 = y * gain / full_well_e + (read_noise_e * gain / full_well_e)^2``
    (Gaussian approximation).  The higher the gain (less light), the noisier.
    """
    linear = np.asarray(linear, dtype=np.float32)
    scale = np.float32(gain / full_well_e)
    sigma = np.sqrt(np.maximum(linear, 0.0) * scale + np.float32(read_noise_e * gain / full_well_e) ** 2)
    return linear + sigma * rng.standard_normal(linear.shape, dtype=np.float32)


def downscale(rgb: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """(H, W, 3) uint8 -> ``size`` (width, height) by area averaging (a smaller sensor or stream)."""
    import cv2

    if (rgb.shape[1], rgb.shape[0]) == tuple(size):
        return rgb
    return cv2.resize(rgb, tuple(size), interpolation=cv2.INTER_AREA)


def upscale(rgb: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """(h, w, 3) uint8 -> ``size`` (width, height), bilinear (what a cheap viewer or NVR does)."""
    import cv2

    if (rgb.shape[1], rgb.shape[0]) == tuple(size):
        return rgb
    return cv2.resize(rgb, tuple(size), interpolation=cv2.INTER_LINEAR)


def jpeg_roundtrip(rgb: np.ndarray, quality: int) -> np.ndarray:
    """(H, W, 3) uint8 RGB through a JPEG encode/decode at ``quality`` (1-100): 8x8 blocking, chroma loss."""
    import cv2

    ok, data = cv2.imencode(".jpg", np.ascontiguousarray(rgb[..., ::-1]), [cv2.IMWRITE_JPEG_QUALITY, int(quality)])
    if not ok:  # pragma: no cover - OpenCV always encodes JPEG
        raise RuntimeError("OpenCV could not encode a JPEG")
    return np.ascontiguousarray(cv2.imdecode(data, cv2.IMREAD_COLOR)[..., ::-1])


class H264Stream:
    """An H.264 encoder and decoder in lockstep: each frame goes in, its decoded picture comes out.

    libx264 (the FFmpeg that PyAV ships) at a constant quantiser ``qp``, no
    B-frames, zero latency, one thread, a keyframe every ``gop`` frames.  A
    constant quantiser (not CRF) carries no rate-control state across a
    keyframe, so a stream restarted at a keyframe decodes byte-identically to
    an uninterrupted one (what ``render --resume`` relies on).
    """

    def __init__(self, width: int, height: int, qp: int, gop: int, fps: float = 10.0) -> None:
        from fractions import Fraction

        try:
            import av
        except ImportError as exc:  # pragma: no cover - av is a dependency
            raise RuntimeError(f"H.264 compression needs PyAV (pip install av): {exc}") from exc
        self._av = av
        enc = av.CodecContext.create("libx264", "w")
        enc.width, enc.height = int(width), int(height)
        enc.pix_fmt = "yuv420p"
        rate = Fraction(fps).limit_denominator(1001)
        enc.time_base = 1 / rate
        enc.framerate = rate
        enc.gop_size = int(gop)
        enc.max_b_frames = 0
        enc.thread_count = 1
        enc.options = {"qp": str(int(qp)), "preset": "veryfast", "tune": "zerolatency",
                       "x264-params": f"keyint={gop}:min-keyint={gop}:scenecut=0:bframes=0:threads=1:"
                                      f"sliced-threads=0"}
        dec = av.CodecContext.create("h264", "r")
        dec.thread_count = 1
        self._enc, self._dec = enc, dec

    def roundtrip(self, rgb: np.ndarray, pts: int) -> tuple[np.ndarray, bool]:
        """Encode one (h, w, 3) uint8 RGB frame and decode it; returns (decoded RGB, keyframe)."""
        frame = self._av.VideoFrame.from_ndarray(np.ascontiguousarray(rgb), format="rgb24")
        frame.pts = int(pts)
        packets = self._enc.encode(frame)
        pictures = [p for packet in packets for p in self._dec.decode(packet)]
        if len(pictures) != 1:  # pragma: no cover - zero latency: one packet, one picture
            raise RuntimeError(f"H.264 stream returned {len(pictures)} pictures for one frame")
        keyframe = any(packet.is_keyframe for packet in packets)
        return np.ascontiguousarray(pictures[0].to_ndarray(format="rgb24")), keyframe

    def close(self) -> None:
        """Drop the codec contexts."""
        self._enc = self._dec = None


# --------------------------------------------------------------------------- the camera of one sequence

@dataclass
class EffectsState:
    """What carries from one frame to the next: exposure (log2 gain) and white balance (log gains r, b)."""

    exposure: float | None = None
    white_balance: tuple[float, float] | None = None

    @classmethod
    def from_meta(cls, meta: dict | None) -> "EffectsState":
        """The state after the frame whose ``meta`` this is (a fresh state for None)."""
        frame = ((meta or {}).get("camera_effects") or {}).get("frame") or {}
        exposure = (frame.get("exposure") or {}).get("log2_gain")
        wb = (frame.get("white_balance") or {}).get("log_gains")
        return cls(None if exposure is None else float(exposure), None if wb is None else (float(wb[0]), float(wb[1])))


@dataclass
class ProcessedFrame:
    """A frame through the camera: the passes the dataset stores and what ``meta`` records."""

    rgb: np.ndarray
    depth: np.ndarray
    instance: np.ndarray
    semantic: np.ndarray
    meta: dict[str, Any] = field(default_factory=dict)


class CctvCamera:
    """Applies one sequence's :class:`CameraEffects` frame by frame (see the module docstring).

    Frames must come in order within a compression group (``effects.gop``
    frames from a keyframe); :meth:`restart` begins a group at a keyframe with
    the exposure and white balance of the frame before it.
    """

    def __init__(self, effects: CameraEffects, camera: Camera, seed: int, fps: float = 10.0) -> None:
        self.effects = effects
        self.seed = int(seed)
        self.fps = float(fps)
        self.lens = LensWarp(camera, effects.dist, effects.render_size, effects.chromatic_aberration_px)
        self.vignette = vignetting_map(camera.width, camera.height, camera.K, effects.vignetting)[..., None]
        self.size = (camera.width, camera.height)
        self.state = EffectsState()
        self.next_frame: int | None = None
        self._stream: H264Stream | None = None
        self._params = effects.to_dict()

    def record_motion_blur(self, blurred: bool) -> None:
        """Record in every frame's ``meta`` whether the RGB is motion blurred over ``shutter_s``
        (``motion_blur``) and how (``motion_blur_kind``, only when blurred)."""
        self._params["motion_blur"] = bool(blurred)
        self._params.pop("motion_blur_kind", None)
        if blurred:
            self._params["motion_blur_kind"] = BLUR_KIND

    def gop_start(self, frame: int) -> int:
        """The keyframe that starts ``frame``'s compression group."""
        return frame - frame % self.effects.gop

    def restart(self, frame: int, state: EffectsState) -> None:
        """Begin a compression group at keyframe ``frame`` with exposure/white balance ``state``."""
        if frame % self.effects.gop:
            raise ValueError(f"frame {frame} is not a keyframe (every {self.effects.gop} frames)")
        self.close()
        self.state = EffectsState(state.exposure, state.white_balance)
        self.next_frame = frame

    def labels(self, depth: np.ndarray, instance: np.ndarray, semantic: np.ndarray):
        """The label passes through the lens (nearest neighbour): (depth, instance, semantic)."""
        return self.lens.warp_labels(depth), self.lens.warp_labels(instance), self.lens.warp_labels(semantic)

    def rgb(self, rgb: np.ndarray, frame: int) -> tuple[np.ndarray, dict[str, Any]]:
        """One rendered (H', W', 3) uint8 canvas RGB -> the recorded (H, W, 3) uint8 RGB and the frame's state."""
        if self.next_frame is None:
            self.restart(self.gop_start(frame), EffectsState())
        if frame != self.next_frame:
            raise ValueError(f"frame {frame} out of order: the camera expects frame {self.next_frame}")
        e = self.effects
        linear = self.lens.warp_rgb(srgb_to_linear(rgb)) * self.vignette
        meter = mean_luminance(linear)
        exposure = auto_exposure(self.state.exposure, meter, e.exposure_target, e.exposure_speed)
        linear = linear * np.float32(2.0 ** exposure)
        means = np.asarray(linear, dtype=np.float32).reshape(-1, 3).mean(axis=0)
        wb = white_balance(self.state.white_balance, means, e.white_balance_strength, e.white_balance_tint,
                           e.white_balance_speed)
        gain = e.light_gain * 2.0 ** exposure
        rng = np.random.default_rng([self.seed, EFFECTS_STREAM, 1, int(frame)])
        linear = sensor_noise(linear, gain, e.full_well_e, e.read_noise_e, rng)
        linear = linear * np.array([math.exp(wb[0]), 1.0, math.exp(wb[1])], dtype=np.float32)
        small = downscale(linear_to_srgb(linear), e.stream_size)
        if e.codec == "h264":
            if self._stream is None:
                self._stream = H264Stream(small.shape[1], small.shape[0], e.h264_qp, e.gop_frames, self.fps)
            small, keyframe = self._stream.roundtrip(small, frame)
        else:
            small, keyframe = jpeg_roundtrip(small, e.jpeg_quality), True
        out = upscale(small, self.size)
        self.state = EffectsState(exposure, wb)
        self.next_frame = frame + 1
        state = {"exposure": {"meter": meter, "log2_gain": exposure},
                 "white_balance": {"log_gains": [wb[0], wb[1]],
                                   "gains": [math.exp(wb[0]), 1.0, math.exp(wb[1])]},
                 "sensor": {"gain": gain},
                 "compression": {"keyframe": bool(keyframe)}}
        return out, state

    def process(self, result, frame: int) -> ProcessedFrame:
        """A backend's :class:`~synthgen.backends.RenderResult` of the wider canvas -> the recorded frame."""
        rgb, state = self.rgb(result.rgb, frame)
        depth, instance, semantic = self.labels(result.depth, result.instance, result.semantic)
        meta = {**self._params, "frame": state}
        return ProcessedFrame(rgb, depth, instance, semantic, meta)

    def close(self) -> None:
        """Free the video stream (a new group starts with a new one)."""
        if self._stream is not None:
            self._stream.close()
            self._stream = None
