"""A new camera model is one class: a toy grayscale camera, declared in this file only, renders
through the whole pipeline (config, job, executor, writer, verify) beside ``--camera clean``."""

from __future__ import annotations

import numpy as np
import pytest

from synthgen import open_dataset
from synthgen.dataset.verify import verify_dataset
from synthgen.render import cameras
from synthgen.render.cameras.base import ProcessedFrame, SequenceCamera
from synthgen.render.config import RenderConfig
from synthgen.render.pipeline import render_dataset

CONFIG = dict(crowd=20, hours="day", frames=2, sequences=1, resolution=(96, 72), seed=4, backend="raster",
              people="primitive")


class GrayscaleSequence(SequenceCamera):
    """A monochrome sensor: the pinhole image as Rec. 601 luma in all three channels."""

    def process(self, result, frame: int) -> ProcessedFrame:
        luma = result.rgb.astype(np.float32) @ np.array([0.299, 0.587, 0.114], dtype=np.float32)
        gray = np.repeat(np.clip(np.round(luma), 0, 255).astype(np.uint8)[..., None], 3, axis=2)
        return ProcessedFrame(gray, result.depth, result.instance, result.semantic,
                              meta={"model": "grayscale", "frame": frame})


class GrayscaleCamera:
    """The toy model: renders at the output size, one :class:`GrayscaleSequence` per sequence."""

    def canvas(self, presets, width: int, height: int) -> tuple[int, int]:
        return width, height

    def sequence(self, scene, canvas, frames: int) -> SequenceCamera:
        return GrayscaleSequence()


@pytest.fixture
def grayscale():
    cameras.register_camera("grayscale", GrayscaleCamera)
    yield "grayscale"
    del cameras.CAMERAS["grayscale"]


def test_a_toy_camera_renders_through_the_pipeline(tmp_path, grayscale):
    assert grayscale in cameras.camera_names()
    render_dataset(RenderConfig(out=str(tmp_path / "clean"), **CONFIG), progress=False)
    render_dataset(RenderConfig(out=str(tmp_path / "gray"), camera=grayscale, **CONFIG), progress=False)
    clean, gray = open_dataset(tmp_path / "clean"), open_dataset(tmp_path / "gray")
    assert verify_dataset(tmp_path / "gray", workers=1).ok
    assert gray.header["config"]["camera"] == "grayscale"
    for a, b in zip(clean.frames(), gray.frames()):
        rgb = b.rgb
        assert np.array_equal(rgb[..., 0], rgb[..., 1]) and np.array_equal(rgb[..., 1], rgb[..., 2])
        assert not np.array_equal(a.rgb[..., 0], a.rgb[..., 2])          # the clean frame has colour
        for name in ("depth", "instance", "semantic"):
            assert np.array_equal(getattr(a, name), getattr(b, name)), name   # labels untouched
        assert b.meta["camera_effects"] == {"model": "grayscale", "frame": b.index}
        assert "dist" not in b.meta and "camera_effects" not in a.meta


def test_an_unknown_camera_names_the_registered_ones(tmp_path, grayscale):
    from synthgen.errors import UsageError

    with pytest.raises(UsageError, match="--camera 'fisheye': must be one of clean, cctv, grayscale"):
        RenderConfig(out=str(tmp_path / "x"), camera="fisheye", **CONFIG).validate()
