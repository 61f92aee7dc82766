"""``--camera cctv``: the CCTV camera model, frame by frame.

A cheap CCTV camera does not deliver the renderer's pinhole image.  Per sequence the
camera's parameters are drawn from the preset's ``[camera_effects]`` ranges
(:mod:`synthgen.render.cameras.sampling`); :class:`CctvCamera` then turns each rendered
frame into what the camera records, in the order light takes through a camera:

1. **lens** (:mod:`synthgen.render.cameras.lens`): Brown–Conrady barrel and tangential
   distortion, resampled from a wider pinhole render; labels by nearest neighbour, RGB
   bilinearly in linear light, with lateral **chromatic aberration** (red scaled out, blue in);
2. **vignetting**, 3. **auto-exposure** (lags behind a change of light), 4. **sensor noise**
   (grows as light falls), 5. **white balance** (removes only part of a cast), 6. sRGB
   encoding and **resampling** to a smaller stream and back
   (:mod:`synthgen.render.cameras.effects`), with **compression** around the small stream:
   H.264 for sequences, JPEG for single frames (:mod:`synthgen.render.cameras.compression`).

Before all of them, **motion blur** over the exposure ``shutter_s``, built into the scene
(:mod:`synthgen.render.cameras.motion_blur`).  Effects 2-6 and the blur touch only the
RGB; the labels see only the lens.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from synthgen.core.camera import Camera
from synthgen.render.cameras.base import MetaReader, ProcessedFrame, SequenceCamera
from synthgen.render.cameras.compression import H264Stream, jpeg_roundtrip
from synthgen.render.cameras.effects import (auto_exposure, downscale, linear_to_srgb, mean_luminance, sensor_noise,
                                             srgb_to_linear, upscale, vignetting_map, white_balance)
from synthgen.render.cameras.lens import LensWarp
from synthgen.render.cameras.motion_blur import BLUR_KIND
from synthgen.render.cameras.sampling import EFFECTS_STREAM, CameraEffects, dataset_render_size, sample_camera_effects


class CctvModel:
    """The ``cctv`` camera model: a wider pinhole canvas, and one :class:`CctvCamera` per sequence."""

    def canvas(self, presets: Sequence, width: int, height: int) -> tuple[int, int]:
        return dataset_render_size(presets, width, height)

    def sequence(self, scene, canvas: tuple[int, int], frames: int) -> "CctvCamera":
        # each view of a build has its own camera (scene.camera_seed is scene.seed for view 0)
        effects = sample_camera_effects(scene.preset.camera_effects, scene.camera, seed=scene.camera_seed,
                                        sun_elevation=scene.sun_elevation, indoor=scene.preset.indoor,
                                        frames=frames, canvas=canvas)
        camera = CctvCamera(effects, scene.camera, scene.camera_seed, scene.fps)
        camera.restart(0, EffectsState())
        return camera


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


class CctvCamera(SequenceCamera):
    """Applies one sequence's :class:`CameraEffects` frame by frame (see the module docstring).

    Frames must come in order within a compression group (``effects.gop``
    frames from a keyframe); :meth:`restart` begins a group at a keyframe with
    the exposure and white balance of the frame before it.
    """

    stateful = True

    def __init__(self, effects: CameraEffects, camera: Camera, seed: int, fps: float = 10.0) -> None:
        self.effects = effects
        self.seed = int(seed)
        self.fps = float(fps)
        self.shutter_s = effects.shutter_s
        self.lens = LensWarp(camera, effects.dist, effects.render_size, effects.chromatic_aberration_px)
        self.vignette = vignetting_map(camera.width, camera.height, camera.K, effects.vignetting)[..., None]
        self.size = (camera.width, camera.height)
        self.state = EffectsState()
        self.next_frame: int | None = None
        self._stream: H264Stream | None = None
        self._params = effects.to_dict()

    def render_camera(self, camera: Camera) -> Camera:
        """The wider pinhole view the lens is resampled from."""
        return self.lens.render_camera(camera)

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

    def frames_before(self, frame: int, read_meta: MetaReader) -> list[int]:
        """Bring the camera to ``frame`` when frames before it were written by an earlier run (``--resume``).

        Exposure, white balance and the video stream carry state from frame to frame.  The
        stream restarts at ``frame``'s keyframe with the exposure and white balance recorded
        in the metadata of the frame before it; the frames from the keyframe to ``frame`` are
        to be rendered again and fed through the camera unwritten (:meth:`feed`), so the
        result is byte-identical to an uninterrupted render.
        """
        if self.next_frame == frame:
            return []
        start = self.gop_start(frame)
        if self.next_frame is not None and start <= self.next_frame < frame:
            start = self.next_frame     # this run already holds the state part of the way
        else:
            self.restart(start, EffectsState.from_meta(read_meta(start - 1) if start > 0 else None))
        return list(range(start, frame))

    def feed(self, rgb: np.ndarray, frame: int) -> None:
        self.rgb(rgb, frame)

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
        pinhole = self.lens.crop_pinhole(result.rgb) if frame == 0 else None
        rgb, state = self.rgb(result.rgb, frame)
        depth, instance, semantic = self.labels(result.depth, result.instance, result.semantic)
        meta = {**self._params, "frame": state}
        extra = {name: self.lens.warp_labels(image) for name, image in getattr(result, "extra", {}).items()}
        return ProcessedFrame(rgb, depth, instance, semantic, meta=meta, dist=self.effects.dist,
                              lens=None if self.lens.identity else self.lens, pinhole=pinhole, extra=extra)

    def close(self) -> None:
        """Free the video stream (a new group starts with a new one)."""
        if self._stream is not None:
            self._stream.close()
            self._stream = None
