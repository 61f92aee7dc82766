"""Cycles ground truth against geometry computed by hand."""

from __future__ import annotations

import numpy as np
import trimesh

from synthgen.backends import RenderSettings, get_backend
from synthgen.camera import Camera, project
from synthgen.geometry import MeshPart, color_mesh
from synthgen.scene import Environment, PersonGeometry, Scene
from synthgen.timeofday import Site

W, H = 64, 48


def _scene(camera: Camera) -> Scene:
    return Scene(preset={"name": "test"}, seed=0, camera=camera, hour=12.0, sun_elevation=40.0,
                 sun_azimuth=180.0, site=Site(), people=[], frames=[[]])


def _box_person(pid: int, centre, size) -> PersonGeometry:
    box = trimesh.creation.box(extents=size)
    box.apply_translation(centre)
    color_mesh(box, (0.8, 0.2, 0.2))
    return PersonGeometry(pid, np.asarray(box.vertices), np.asarray(box.faces),
                          np.asarray(box.visual.vertex_colors), np.zeros(len(box.faces), dtype=np.int64),
                          ["matte"], {})


def _wall(x: float) -> MeshPart:
    wall = trimesh.Trimesh([[x, -50, -50], [x, 50, -50], [x, 50, 50], [x, -50, 50]], [[0, 1, 2], [0, 2, 3]],
                           process=False)
    return MeshPart(color_mesh(wall, (0.5, 0.5, 0.5)), "building", "matte")


def render(camera, parts, people):
    backend = get_backend("cycles")(RenderSettings(W, H, samples=1))
    try:
        backend.build(_scene(camera), Environment(parts, [], []), people)
        return backend.render(people)
    finally:
        backend.close()


def test_wall_gives_exact_planar_depth_and_box_instance():
    # camera at the origin, 1.5 m up, looking along +x, level: a wall at x = 10 is at depth 10 everywhere
    camera = Camera(W, H, 60.0, np.array([0.0, 0.0, 1.5]), yaw_deg=0.0, pitch_deg=0.0)
    person = _box_person(3, centre=(5.0, 0.0, 1.5), size=(0.4, 1.0, 1.0))
    result = render(camera, [_wall(10.0)], [person])
    assert result.depth.dtype == np.float32 and result.depth.shape == (H, W)
    wall = result.semantic == 3
    assert wall.mean() > 0.5
    np.testing.assert_allclose(result.depth[wall], 10.0, rtol=1e-4)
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
    ground = trimesh.Trimesh([[-500, -500, 0], [500, -500, 0], [500, 500, 0], [-500, 500, 0]],
                             [[0, 1, 2], [0, 2, 3]], process=False)
    result = render(camera, [MeshPart(color_mesh(ground, (0.3, 0.4, 0.2)), "ground", "ground")], [])
    sky = ~np.isfinite(result.depth)
    assert sky.any() and (~sky).any()
    assert (result.semantic[sky] == 0).all() and (result.semantic[~sky] == 1).all()
    # unproject every ground pixel: it must land on z = 0
    from synthgen.camera import unproject

    v, u = np.nonzero(~sky)
    points = unproject(np.stack([u, v], 1), result.depth[v, u], camera.K, camera.world_to_camera)
    # float32 depth: relative precision ~1e-6, far ground pixels are hundreds of metres away
    assert (np.abs(points[:, 2]) <= 1e-3 + 2e-5 * result.depth[v, u]).all()
    # and the horizon: rows above it are sky
    assert np.all(np.isfinite(result.depth[-1]))


def test_rgb_is_rendered():
    camera = Camera(W, H, 60.0, np.array([0.0, 0.0, 1.5]), yaw_deg=0.0, pitch_deg=0.0)
    result = render(camera, [_wall(10.0)], [])
    assert result.rgb.shape == (H, W, 3) and result.rgb.dtype == np.uint8
    assert result.rgb.mean() > 5
