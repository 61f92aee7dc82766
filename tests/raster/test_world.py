"""The far field in a rendered frame (raster backend): a level camera sees the sky and finite
depth beyond the 200 m ROI, so the sky and ROI masks differ."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from synthgen.core.camera import Camera
from synthgen.scene.model import people_geometry
from synthgen.scene.presets import load_preset
from synthgen.scene.sampling import sample_scene


@pytest.mark.parametrize("name, position, yaw", [
    ("festival_entrance", (0.0, -45.0, 3.0), 90.0),     # over the queue plaza towards the stage and the town
    ("station_square", (0.0, 0.0, 3.0), 270.0),         # across the bus lane to the open south
])
def test_level_camera_sees_far_field_beyond_the_roi(name, position, yaw):
    from synthgen.backends import RenderSettings, get_backend

    scene = sample_scene(load_preset(name), seed=4, crowd=10, hours=(12.0, 12.0), width=160, height=120)
    scene = dataclasses.replace(scene, camera=Camera(160, 120, 70.0, np.array(position), yaw, 2.0, 0.0, "pole"))
    people = people_geometry(scene, 0)
    backend = get_backend("raster")(RenderSettings(160, 120, 1))
    try:
        backend.build(scene, scene.geometry(), people)
        result = backend.render(people)
    finally:
        backend.close()
    depth = result.depth
    sky = ~np.isfinite(depth)
    far = np.isfinite(depth) & (depth > 200.0)
    assert sky.mean() >= 0.01 and far.mean() >= 0.01, (sky.mean(), far.mean())
    assert (result.semantic[sky] == 0).all() and (result.semantic[far] != 0).all()
    roi = np.isfinite(depth) & (depth <= 200.0)
    assert (roi != ~sky).any()          # the ROI mask is no longer just "not sky"
    assert depth[far].max() < 3000.0     # and the far field ends within its 2.5 km radius
