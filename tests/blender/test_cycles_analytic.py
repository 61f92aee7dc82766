"""Cycles ground truth against geometry computed by hand."""

from __future__ import annotations

import numpy as np

from synthgen.core.camera import Camera, project
from synthgen.testing import box_person, ground, render_once, wall

W, H = 64, 48


def render(camera, parts, people):
    return render_once("cycles", camera, parts, people)


def test_wall_gives_exact_planar_depth_and_box_instance():
    # camera at the origin, 1.5 m up, looking along +x, level: a wall at x = 10 is at depth 10 everywhere
    camera = Camera(W, H, 60.0, np.array([0.0, 0.0, 1.5]), yaw_deg=0.0, pitch_deg=0.0)
    person = box_person(3, centre=(5.0, 0.0, 1.5), size=(0.4, 1.0, 1.0))
    result = render(camera, [wall(10.0)], [person])
    assert result.depth.dtype == np.float32 and result.depth.shape == (H, W)
    on_wall = result.semantic == 3
    assert on_wall.mean() > 0.5
    np.testing.assert_allclose(result.depth[on_wall], 10.0, rtol=1e-4)
    box = result.instance == 3
    np.testing.assert_allclose(result.depth[box], 5.0 - 0.2, rtol=1e-4)   # the box's front face
    assert (result.semantic[box] == 2).all() and (result.instance[~box] == 0).all()
    # the box's front face projects exactly onto the instance mask (pixel centres)
    corners = np.array([[4.8, 0.5, 2.0], [4.8, -0.5, 1.0]])
    uv, z = project(corners, camera.K, camera.world_to_camera)
    x0, x1 = sorted(uv[:, 0])
    y0, y1 = sorted(uv[:, 1])
    cols = np.nonzero(box.any(axis=0))[0]
    rows = np.nonzero(box.any(axis=1))[0]
    assert cols.min() == int(np.ceil(x0)) and cols.max() == int(np.floor(x1))
    assert rows.min() == int(np.ceil(y0)) and rows.max() == int(np.floor(y1))


def test_sky_is_infinite_and_ground_depth_matches_projection():
    camera = Camera(W, H, 70.0, np.array([0.0, 0.0, 6.0]), yaw_deg=30.0, pitch_deg=10.0, roll_deg=2.0)
    result = render(camera, [ground(1000.0)], [])
    sky = ~np.isfinite(result.depth)
    assert sky.any() and (~sky).any()
    assert (result.semantic[sky] == 0).all() and (result.semantic[~sky] == 1).all()
    # unproject every ground pixel: it must land on z = 0
    from synthgen.core.camera import unproject

    v, u = np.nonzero(~sky)
    points = unproject(np.stack([u, v], 1), result.depth[v, u], camera.K, camera.world_to_camera)
    # float32 depth: relative precision ~1e-6, far ground pixels are hundreds of metres away
    assert (np.abs(points[:, 2]) <= 1e-3 + 2e-5 * result.depth[v, u]).all()
    # and the horizon: rows above it are sky
    assert np.all(np.isfinite(result.depth[-1]))


def test_rgb_is_rendered():
    camera = Camera(W, H, 60.0, np.array([0.0, 0.0, 1.5]), yaw_deg=0.0, pitch_deg=0.0)
    result = render(camera, [wall(10.0)], [])
    assert result.rgb.shape == (H, W, 3) and result.rgb.dtype == np.uint8
    assert result.rgb.mean() > 5
