"""The ``normal`` pass: Cycles (world-space normal AOV rotated into the camera) and the raster
backend agree on a festival_entrance scene; unit vectors facing the camera, 0 for sky."""

from __future__ import annotations

import numpy as np
import pytest

from synthgen.backends import RenderSettings, get_backend
from synthgen.scene.model import person_geometry
from synthgen.scene.presets import load_preset
from synthgen.scene.sampling import sample_scene, sequence_seed

pytest.importorskip("bpy", reason="the normal agreement test renders with Cycles (pip install bpy==5.0.1)")

W, H = 160, 120


def _render(name: str, scene, environment, people):
    backend = get_backend(name)(RenderSettings(W, H, samples=1, passes=frozenset({"normal"})))
    try:
        backend.build(scene, environment, people)
        return backend.render(people)
    finally:
        backend.close()


def test_cycles_and_raster_agree_on_normals():
    scene = sample_scene(load_preset("festival_entrance"), seed=sequence_seed(0, 8), crowd=30, hours=(11.0, 13.0),
                         width=W, height=H)
    environment = scene.geometry()
    people = [person_geometry(p, s) for p, s in zip(scene.people, scene.frames[0])]
    cycles, raster = (_render(n, scene, environment, people) for n in ("cycles", "raster"))
    for name, result in (("cycles", cycles), ("raster", raster)):
        n = result.extra["normal"]
        assert n.shape == (H, W, 3) and n.dtype == np.float32
        hit = np.isfinite(result.depth)
        assert np.all(n[~hit] == 0)
        np.testing.assert_allclose(np.linalg.norm(n[hit], axis=-1), 1.0, atol=1e-4)
        # facing the camera: the normal points against the viewing ray
        v, u = np.nonzero(hit)
        rays = np.linalg.solve(scene.camera.K, np.stack([u, v, np.ones_like(u)]).astype(float)).T
        facing = np.einsum("ij,ij->i", rays, n[hit]) < 1e-6
        assert facing.mean() > 0.99, (facing.mean(), name)
    both = np.isfinite(cycles.depth) & np.isfinite(raster.depth) & (cycles.instance == raster.instance)
    cos = np.einsum("ijk,ijk->ij", cycles.extra["normal"].astype(np.float64), raster.extra["normal"])[both]
    angle = np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))
    people_px = (cycles.instance > 0)[both]
    assert np.median(angle) <= 1.0, np.median(angle)
    assert people_px.sum() > 100 and np.median(angle[people_px]) <= 1.0   # the smooth-shaded bodies too
    assert np.mean(angle <= 5.0) > 0.95
