"""Raster backend against geometry computed by hand (fast: no Cycles)."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import trimesh

from synthgen.backends import RenderSettings, get_backend
from synthgen.core.camera import Camera, pixel_index, project
from synthgen.core.labels import CLASS_IDS
from synthgen.core.geometry import color_mesh
from synthgen.scene.model import Environment, PersonGeometry
from synthgen.testing import bare_scene, box_person, ground, quad, render_once

W, H = 96, 72


def render(camera, parts, people, **kwargs):
    return render_once("raster", camera, parts, people, **kwargs)


def test_import_synthgen_does_not_import_pyrender():
    code = ("import sys, synthgen, synthgen.backends, synthgen.render.pipeline, synthgen.scene.model; "
            "bad = [m for m in ('pyrender', 'OpenGL') if m in sys.modules]; assert not bad, bad")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_plane_depth_is_exact():
    # camera looking along +x at a wall 10 m away: planar depth is 10 everywhere
    camera = Camera(W, H, 60.0, np.array([0.0, 0.0, 1.5]), yaw_deg=0.0, pitch_deg=0.0)
    r = render(camera, [quad([[10, -50, -50], [10, 50, -50], [10, 50, 50], [10, -50, 50]])], [])
    assert r.depth.dtype == np.float32 and r.depth.shape == (H, W)
    np.testing.assert_allclose(r.depth, 10.0, rtol=2e-6)
    assert (r.semantic == CLASS_IDS["building"]).all() and (r.instance == 0).all()


def test_ground_depth_matches_rays_and_sky_is_inf():
    # a tilted, rolled CCTV camera over the ground: per-pixel analytic depth, sky above the horizon
    camera = Camera(W, H, 70.0, np.array([1.0, -2.0, 6.0]), yaw_deg=30.0, pitch_deg=12.0, roll_deg=2.0)
    r = render(camera, [ground(4000.0)], [])
    u, v = np.meshgrid(np.arange(W), np.arange(H))
    rays = np.linalg.solve(camera.K, np.stack([u.ravel(), v.ravel(), np.ones(u.size)]))   # z = 1
    dz = (camera.rotation.T @ rays)[2]
    with np.errstate(divide="ignore"):
        t = np.where(dz < 0, -camera.position[2] / dz, np.inf).reshape(H, W)   # planar depth (ray z = 1)
    inside = np.isfinite(t) & (t < 1500)          # the ground's edge is 2 km away
    assert inside.sum() > W * H / 3 and (~np.isfinite(t)).sum() > W * H / 10
    np.testing.assert_allclose(r.depth[inside], t[inside], rtol=3e-5)
    sky = ~np.isfinite(t)
    assert np.isposinf(r.depth[sky]).all() and (r.semantic[sky] == CLASS_IDS["sky"]).all()
    assert (r.semantic[inside] == CLASS_IDS["ground"]).all()


def test_point_projects_to_the_expected_pixel():
    # small spheres at off-centre points land where synthgen.core.camera.project puts them (cx, cy, y-down)
    camera = Camera(320, 240, 60.0, np.array([0.0, 0.0, 2.0]), yaw_deg=0.0, pitch_deg=5.0, roll_deg=3.0)
    points = np.array([[12.0, 3.0, 3.0], [12.0, -2.5, 0.2], [15.0, 4.0, -0.5], [9.0, -1.0, 2.4]])
    people = []
    for k, p in enumerate(points):
        ball = trimesh.creation.icosphere(subdivisions=3, radius=0.15)
        ball.apply_translation(p)
        color_mesh(ball, (0.8, 0.2, 0.2))
        people.append(PersonGeometry(k + 1, np.asarray(ball.vertices), np.asarray(ball.faces),
                                     np.asarray(ball.visual.vertex_colors), np.zeros(len(ball.faces), dtype=np.int64),
                                     ["matte"], {}))
    r = render(camera, [], people)
    uv, _ = project(points, camera.K, camera.world_to_camera)
    for k, (u, v) in enumerate(uv):
        rows, cols = np.nonzero(r.instance == k + 1)
        assert len(rows) >= 20, f"ball {k + 1} not rendered"
        # the mask is centred on the projected point to well under half a pixel
        assert abs(cols.mean() - u) < 0.2 and abs(rows.mean() - v) < 0.2, (k, cols.mean(), rows.mean(), u, v)
        cu, cv = pixel_index(np.array([u, v]))
        assert r.instance[cv, cu] == k + 1


def test_ids_are_never_blended_and_boxes_face_outwards():
    camera = Camera(W, H, 50.0, np.array([0.0, 0.0, 1.0]), yaw_deg=0.0, pitch_deg=3.0)
    ids = [7, 300, 65535]
    people = [box_person(7, (6.0, 0.0, 1.0), (0.5, 1.0, 2.0)),        # front face at x = 5.75
              box_person(300, (8.0, 0.6, 0.8), (0.5, 1.0, 1.6)),
              box_person(65535, (10.0, -0.7, 1.0), (0.5, 1.5, 2.0))]
    r = render(camera, [ground()], people)
    assert set(np.unique(r.instance)) == {0, *ids}
    assert set(np.unique(r.semantic)) == {CLASS_IDS["sky"], CLASS_IDS["ground"], CLASS_IDS["person"]}
    np.testing.assert_array_equal(r.instance > 0, r.semantic == CLASS_IDS["person"])
    np.testing.assert_array_equal(np.isinf(r.depth), r.semantic == CLASS_IDS["sky"])
    assert np.isposinf(r.depth[r.semantic == 0]).all()
    # the nearest box's visible face is its front (x = 5.75), not its culled back (x = 6.25)
    rows, cols = np.nonzero(r.instance == 7)
    front = np.array([[5.75, 0.0, 1.0]]) @ camera.world_to_camera[:3, :3].T + camera.world_to_camera[:3, 3]
    assert np.allclose(r.depth[rows, cols], front[0, 2], rtol=0.02)   # the face spans z 0..2: +-1 %
    assert r.rgb.dtype == np.uint8 and r.rgb.flags["C_CONTIGUOUS"] and r.rgb.shape == (H, W, 3)
    assert (r.rgb[r.semantic == 0] == r.rgb[0, 0]).all(), "flat sky colour"


def test_people_move_between_frames_and_culling_changes_nothing():
    camera = Camera(W, H, 60.0, np.array([0.0, 0.0, 3.0]), yaw_deg=0.0, pitch_deg=15.0)
    people = [box_person(k + 1, (6.0 + k, -3.0 + 1.5 * k, 0.9), (0.4, 0.4, 1.8)) for k in range(5)]
    people.append(box_person(99, (-20.0, 0.0, 0.9), (0.4, 0.4, 1.8)))   # behind the camera
    backend = get_backend("raster")(RenderSettings(W, H))
    flat = get_backend("raster")(RenderSettings(W, H), cull=False)
    try:
        for b in (backend, flat):
            b.build(bare_scene(camera), Environment([ground()], [], []), people)
        first = backend.render(people)
        moved = [PersonGeometry(p.id, p.vertices + [0.0, 1.0, 0.0], p.faces, p.colors, p.face_materials,
                                p.materials, {}) for p in people]
        second = backend.render(moved)
        reference = flat.render(moved)
    finally:
        backend.close()
        flat.close()
    for pid in range(1, 6):
        c1 = np.nonzero(first.instance == pid)[1].mean()
        c2 = np.nonzero(second.instance == pid)[1].mean()
        assert c2 < c1 - 1, "moving +y (left in this view) moves the mask left"
    np.testing.assert_array_equal(second.instance, reference.instance)
    np.testing.assert_array_equal(second.depth, reference.depth)


def test_night_preview_is_darker_but_ground_truth_is_unchanged():
    camera = Camera(W, H, 60.0, np.array([0.0, 0.0, 5.0]), yaw_deg=0.0, pitch_deg=20.0)
    outs = {}
    for elevation in (40.0, -20.0):
        backend = get_backend("raster")(RenderSettings(W, H))
        try:
            backend.build(bare_scene(camera, elevation), Environment([ground()], [], []), [])
            outs[elevation] = backend.render([])
        finally:
            backend.close()
    assert outs[-20.0].rgb.mean() < 0.5 * outs[40.0].rgb.mean()
    np.testing.assert_array_equal(outs[-20.0].depth, outs[40.0].depth)


def test_pipeline_writes_the_dataset_layout(tmp_path):
    from synthgen.dataset import format as fmt
    from synthgen import open_dataset
    from synthgen.render.config import RenderConfig
    from synthgen.render.pipeline import render_dataset

    out = tmp_path / "ds"
    summary = render_dataset(RenderConfig(out=str(out), backend="raster", crowd=5, frames=2, sequences=1,
                                          resolution=(160, 120), seed=3), progress=False)
    assert summary.rendered == 2
    dataset = open_dataset(out)
    for frame in dataset.frames():
        for name in (*fmt.PASSES, "meta"):
            assert frame.path(name).is_file(), frame.path(name)
        assert frame.rgb.shape == (120, 160, 3) and frame.depth.dtype == np.float32
        np.testing.assert_array_equal(frame.sky == 255, ~np.isfinite(frame.depth))
        assert (frame.semantic[frame.instance > 0] == CLASS_IDS["person"]).all()
