"""``--views``: moving the camera of a built scene gives what building the scene with that camera
gives, and a ``--views`` render holds one sequence per view with ``build`` and ``view`` in meta."""

from __future__ import annotations

import numpy as np

from synthgen import open_dataset
from synthgen.backends import RenderSettings, get_backend
from synthgen.dataset.verify import verify_dataset
from synthgen.render.config import RenderConfig
from synthgen.render.pipeline import render_dataset
from synthgen.scene.model import people_geometry
from synthgen.scene.presets import load_scene
from synthgen.scene.sampling import sample_scene
from synthgen.scene.views import build_views


def test_set_camera_renders_what_a_fresh_build_renders():
    preset = load_scene("plaza")[0]["plaza"]
    scene = sample_scene(preset, seed=2, crowd=15, hours=(12.0, 12.0), width=96, height=72)
    views = build_views(scene, 3, build=0)
    people = people_geometry(scene, 0)
    backend = get_backend("raster")(RenderSettings(96, 72))
    try:
        backend.build(views[0], scene.geometry(), people)
        backend.render(people)
        moved = []
        for view in views[1:]:
            backend.set_camera(view)
            moved.append(backend.render(people))
        for view, got in zip(views[1:], moved):
            backend.build(view, scene.geometry(), people)
            fresh = backend.render(people)
            for name in ("rgb", "depth", "instance", "semantic"):
                np.testing.assert_array_equal(getattr(got, name), getattr(fresh, name), err_msg=name)
    finally:
        backend.close()


def test_views_render_one_sequence_per_view(tmp_path):
    out = tmp_path / "ds"
    config = RenderConfig(backend="raster", scene="plaza", crowd=12, sequences=2, views=3, frames=2,
                          resolution=(64, 48), seed=3, out=str(out))
    summary = render_dataset(config, progress=False)
    assert summary.rendered == 12
    ds = open_dataset(out)
    assert ds.sequences == list(range(6))
    metas = {(f.sequence, f.index): f.meta for f in ds.frames()}
    for (seq, frame), meta in metas.items():
        assert (meta["build"], meta["view"]) == (seq // 3, seq % 3)
    for build in range(2):
        cams = [metas[(3 * build + v, 0)]["camera"] for v in range(3)]
        assert len({(tuple(c["position"]), c["yaw_deg"]) for c in cams}) == 3
        times = {metas[(3 * build + v, 1)]["time_of_day"] for v in range(3)}
        assert len(times) == 1   # the same instant
        # the crowd at the same instant: every view has the same people at the same places
        places = {tuple(tuple(p["position"]) for p in metas[(3 * build + v, 1)]["people"]) for v in range(3)}
        assert len(places) == 1
    assert verify_dataset(out, workers=1, progress=False).ok
