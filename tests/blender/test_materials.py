"""Procedural surface materials (synthgen.backends.cycles_materials): every name builds, shading
never changes a label, and the looks are drawn per sequence from the seed."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from synthgen.backends import RenderSettings, get_backend
from synthgen.core.camera import Camera
from synthgen.core.geometry import MeshPart
from synthgen.core.labels import CLASS_IDS
from synthgen.core.materials import MATERIALS, SURFACE_MATERIALS
from synthgen.scene.model import Environment
from synthgen.scene.weather import Weather
from synthgen.testing import bare_scene, box_person, quad

W, H = 64, 48
RAIN = Weather("rain", cloud_cover=1.0, fog_density=0.001, rain_rate=0.6, wetness=0.8, puddles=0.3)


def part(corners, semantic, material, color=(0.5, 0.45, 0.4)) -> MeshPart:
    p = quad(corners, semantic, color)
    return MeshPart(p.mesh, semantic, material)


def textured_parts(ground="asphalt") -> list[MeshPart]:
    """Ground, a facade, a tent canvas, a stage deck and a pole, each its own class and look."""
    return [part([[-80, -80, 0], [80, -80, 0], [80, 80, 0], [-80, 80, 0]], "ground", ground, (0.25, 0.25, 0.26)),
            part([[20, -30, 0], [20, -6, 0], [20, -6, 14], [20, -30, 14]], "building", "facade"),
            part([[18, -6, 0], [18, 2, 0], [18, 2, 9], [18, -6, 9]], "building", "matte"),   # -> plaster
            part([[14, 2, 0], [14, 8, 0], [14, 8, 4], [14, 2, 4]], "tent", "fabric"),        # -> canvas
            part([[12, 8, 0.0], [12, 14, 0.0], [12, 14, 1.2], [12, 8, 1.2]], "stage", "matte"),  # -> wood
            part([[10, -8, 0], [10, -7.8, 0], [10, -7.8, 6], [10, -8, 6]], "pole", "metal"),
            part([[16, 14, 0], [16, 24, 0], [16, 24, 8], [16, 14, 8]], "building", "brick")]


def camera() -> Camera:
    return Camera(W, H, 80.0, np.array([0.0, 0.0, 2.5]), yaw_deg=0.0, pitch_deg=8.0)


def render(parts, people=(), seed=0, weather=Weather(), textured=True, samples=2):
    backend = get_backend("cycles")(RenderSettings(W, H, samples))
    backend._textured = textured
    try:
        backend.build(replace(bare_scene(camera()), seed=seed, weather=weather), Environment(parts, [], []),
                      list(people))
        return backend.render(list(people))
    finally:
        backend.close()


def test_every_material_name_builds_a_principled_surface_without_displacement():
    import bpy

    from synthgen.backends.cycles_materials import MaterialLibrary

    for period in ("day", "night"):
        library = MaterialLibrary(5, period, RAIN)
        for name in MaterialLibrary.LOOKS:
            for static in (True, False):
                mat = library.get(name, static)
                nodes = mat.node_tree.nodes
                bsdf = nodes.get("Principled BSDF")
                assert bsdf is not None and bsdf.outputs[0].is_linked, name
                assert mat.displacement_method == "BUMP", name
                output = nodes.get("Material Output")
                assert not output.inputs["Displacement"].is_linked, name   # geometry never moves
                assert not bsdf.inputs["Alpha"].is_linked and bsdf.inputs["Alpha"].default_value == 1.0, name
                assert bsdf.inputs["Transmission Weight"].default_value == 0.0, name
    assert set(MATERIALS) <= set(MaterialLibrary.LOOKS)
    bpy.ops.wm.read_factory_settings(use_empty=True)


def test_surface_look_resolves_generic_props():
    from synthgen.backends.cycles_materials import surface_look

    assert surface_look("ground", "asphalt") == "asphalt"
    assert surface_look("building", "matte") == "plaster"
    assert surface_look("building", "glossy") == "glass"
    assert surface_look("tent", "fabric") == "canvas"
    assert surface_look("stage", "matte") == "wood"
    assert surface_look("person", "skin") == "skin"
    assert surface_look("prop", "no-such-name") == "matte"
    for name in SURFACE_MATERIALS:
        assert surface_look("prop", name) == name


@pytest.fixture(scope="module")
def textured_and_plain():
    people = [box_person(4, (9.0, 3.0, 0.9), (0.5, 0.6, 1.8))]
    parts = textured_parts()
    return parts, render(parts, people, weather=RAIN), render(parts, people, weather=RAIN, textured=False)


def test_semantic_pass_is_the_class_of_each_textured_part(textured_and_plain):
    parts, textured, plain = textured_and_plain
    expected = {CLASS_IDS[p.semantic] for p in parts} | {CLASS_IDS["person"], CLASS_IDS["sky"]}
    assert set(np.unique(textured.semantic)) == expected
    assert set(np.unique(textured.instance)) == {0, 4}
    assert (textured.semantic[textured.instance == 4] == CLASS_IDS["person"]).all()
    # the labels are the geometry's, whatever the shading: textures on or off give the same bytes
    np.testing.assert_array_equal(textured.semantic, plain.semantic)
    np.testing.assert_array_equal(textured.instance, plain.instance)
    np.testing.assert_array_equal(textured.depth, plain.depth)
    assert not np.array_equal(textured.rgb, plain.rgb)


def test_looks_are_drawn_per_sequence_from_the_seed():
    parts = textured_parts("paving")
    a = render(parts, seed=1, samples=1)
    b = render(parts, seed=1, samples=1)
    c = render(parts, seed=2, samples=1)
    np.testing.assert_array_equal(a.rgb, b.rgb)
    assert not np.array_equal(a.rgb, c.rgb)
    np.testing.assert_array_equal(a.depth, c.depth)
