"""The indoor (NYU Depth v2-like) preset: scenes/indoor_room.toml."""

from __future__ import annotations

import numpy as np
import pytest

import synthgen.core.camera
from synthgen.core.polygons import points_in_polygon, polygon_area, polygons_intersect
from synthgen.scene.presets import load_preset
from synthgen.assets.props import build_prop
from synthgen.scene.model import GROUND_COLORS, build_environment
from synthgen.scene.sampling import expand_preset

NAME = "indoor_room"
SEEDS = (0, 1, 2)


@pytest.fixture(scope="module")
def preset() -> dict:
    return load_preset(NAME)


@pytest.fixture(scope="module")
def room(preset) -> dict:
    rooms = [p for p in preset["props"] if p["kind"] == "room"]
    assert len(rooms) == 1
    return rooms[0]


@pytest.fixture(scope="module", params=SEEDS)
def environment(request, preset):
    seed = request.param
    return seed, build_environment(expand_preset(preset, np.random.default_rng(seed)), seed)


def _interior(room: dict, inset: float = 0.0) -> np.ndarray:
    """The room's interior outline (axis-aligned in this preset), shrunk by ``inset``."""
    assert room.get("yaw_deg", 0.0) == 0.0
    (x, y), (w, d, _) = room["position"], room["size"]
    hw, hd = w / 2 - inset, d / 2 - inset
    return np.array([[x - hw, y - hd], [x + hw, y - hd], [x + hw, y + hd], [x - hw, y + hd]], dtype=float)


def test_preset_parses(preset, room):
    assert preset["name"] == NAME and isinstance(preset["description"], str)
    ground = preset["ground"]
    assert ground["size"] == [12.0, 12.0] and ground["material"] == "wood"
    for material in ("wood", "carpet", "tiles"):
        rgb = GROUND_COLORS[material]
        assert len(rgb) == 3 and all(0.0 <= c <= 1.0 for c in rgb)
    r, g, b = GROUND_COLORS["wood"]
    assert r > g > b   # warm brown
    assert room["position"] == [0.0, 0.0]
    w, d, h = room["size"]
    assert 4.0 <= w <= 8.0 and 4.0 <= d <= 8.0 and 2.5 <= h <= 3.2
    crowd = preset["crowd"]
    assert crowd == {"default": 6, "queue_fraction": 0.0, "cluster_fraction": 0.5, "max": 8,
                     "packed_fraction": 0.0}   # the schema default, filled in
    for goal in preset["goals"]:
        assert goal["kind"] in ("stall", "exit") and 0.0 <= goal["queue_direction_deg"] < 360.0
        assert points_in_polygon(np.array([goal["position"]]), _interior(room))[0]


def test_preset_has_furniture(preset):
    kinds = [p["kind"] for p in preset["props"]]
    for kind in ("room", "sofa", "table", "chair", "shelf", "cabinet", "desk", "tv", "rug", "plant", "floor_lamp"):
        assert kind in kinds, kind
    assert kinds.count("chair") >= 4 and kinds.count("plant") >= 2


@pytest.mark.parametrize("seed", SEEDS)
def test_every_prop_builds_inside_the_room(preset, room, seed):
    for i, spec in enumerate(preset["props"]):
        geo = build_prop(spec, np.random.default_rng([seed, 3, i]), index=i)   # the generator build_environment uses
        assert geo.parts
        if spec["kind"] == "room":
            assert len(geo.lights) >= 1 and all(not li.night_only for li in geo.lights)
            continue
        v = np.concatenate([np.asarray(p.mesh.vertices) for p in geo.parts])
        # furniture stays inside the walls (1 mm tolerance) and under the ceiling
        assert np.all(points_in_polygon(v[:, :2], _interior(room, -0.001))), f"props[{i}] ({spec['kind']}) pokes into a wall"
        assert v[:, 2].max() < room["size"][2] - 0.05
        for fp in geo.footprints:
            assert np.all(points_in_polygon(fp, _interior(room, -0.05))), f"props[{i}] footprint outside the room"


def test_camera_table(preset):
    cam = preset["camera"]
    assert cam["mode"] == "handheld"
    assert cam["height_m"] == [1.3, 1.8]
    assert cam["pitch_deg"] == [-5.0, 25.0]
    assert cam["hfov_deg"] == [55.0, 65.0]
    assert cam["roll_deg"] == [-4.0, 4.0]
    for key in ("region", "target"):
        poly = np.asarray(cam[key], dtype=float)
        assert poly.ndim == 2 and poly.shape[1] == 2 and len(poly) >= 3 and polygon_area(poly) > 0.5, key


def test_camera_region_inside_room_and_clear(preset, room, environment):
    _, env = environment
    region = np.asarray(preset["camera"]["region"], dtype=float)
    # >= 0.6 m from every wall: inside the interior shrunk by 0.6 m
    assert np.all(points_in_polygon(region, _interior(room, 0.6 - 1e-9)))
    for fp in env.footprints:
        assert not polygons_intersect(region, fp), f"camera region intersects a footprint {fp.round(2).tolist()}"
    target = np.asarray(preset["camera"]["target"], dtype=float)
    assert np.all(points_in_polygon(target, _interior(room, 0.05)))


def test_camera_region_keeps_clear_of_people(preset):
    # people stand on the walkable patches; their bodies (<= 0.35 m) must stay out of the operator's region
    region = np.asarray(preset["camera"]["region"], dtype=float)
    lo, hi = region.min(0) - 0.35, region.max(0) + 0.35
    grown = np.array([[lo[0], lo[1]], [hi[0], lo[1]], [hi[0], hi[1]], [lo[0], hi[1]]])
    for k, w in enumerate(preset["walkable"]):
        assert not polygons_intersect(grown, np.asarray(w["polygon"], float)), f"walkable[{k}] too close to the camera"


def test_walkable_clear_of_footprints(preset, room, environment):
    seed, env = environment
    inner = _interior(room, 0.05)
    total = 0.0
    for k, w in enumerate(preset["walkable"]):
        poly = np.asarray(w["polygon"], dtype=float)
        assert w["weight"] > 0 and np.all(points_in_polygon(poly, inner)), f"walkable[{k}] outside the room"
        for fp in env.footprints:
            assert not polygons_intersect(poly, fp), f"seed {seed}: walkable[{k}] intersects footprint {fp.round(2).tolist()}"
        total += polygon_area(poly)
    assert 3.0 <= total <= 15.0, f"walkable area {total:.1f} m^2"


def test_build_environment(preset, environment):
    seed, env = environment
    sems = {p.semantic for p in env.parts}
    assert {"ground", "building", "prop", "vegetation"} <= sems
    for part in env.parts:
        assert np.asarray(part.mesh.visual.vertex_colors).dtype == np.uint8
    kinds = sorted(li.kind for li in env.lights)
    assert kinds.count("area") >= 1 and "point" in kinds
    assert all(not li.night_only for li in env.lights)          # lit in the day too: the ceiling blocks the sun
    again = build_environment(expand_preset(preset, np.random.default_rng(seed)), seed)
    for a, b in zip(env.parts, again.parts):
        np.testing.assert_array_equal(a.mesh.vertices, b.mesh.vertices)


def _exit_distance(origin: np.ndarray, dirs: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Distance along each unit ray from ``origin`` (inside the box) to the box [lo, hi]."""
    with np.errstate(divide="ignore"):
        t = np.where(dirs > 0, (hi - origin) / dirs, np.where(dirs < 0, (lo - origin) / dirs, np.inf))
    return t.min(axis=1)


def test_handheld_views_see_nyu_depths(preset, room):
    """From the camera region, every image ray leaves the room box between 0.5 and 10 m."""
    cam = preset["camera"]
    region, target = (np.asarray(cam[k], dtype=float) for k in ("region", "target"))
    (w, d, h) = room["size"]
    lo, hi = np.array([-w / 2, -d / 2, 0.0]), np.array([w / 2, d / 2, h])
    rng = np.random.default_rng(0)
    W, H = 64, 48
    for _ in range(60):
        xy = region.min(0) + rng.uniform(size=2) * np.ptp(region, axis=0)
        look = target.min(0) + rng.uniform(size=2) * np.ptp(target, axis=0)
        yaw = np.degrees(np.arctan2(*(look - xy)[::-1])) + rng.normal(0, 8.0)
        camera = synthgen.core.camera.Camera(W, H, rng.uniform(*cam["hfov_deg"]), np.array([*xy, rng.uniform(*cam["height_m"])]),
                                        yaw, rng.uniform(*cam["pitch_deg"]), rng.uniform(*cam["roll_deg"]))
        u, v = np.meshgrid([0, W - 1, (W - 1) / 2], [0, H - 1, (H - 1) / 2])
        rays = np.linalg.solve(camera.K, np.stack([u.ravel(), v.ravel(), np.ones(u.size)])).T @ camera.rotation
        rays /= np.linalg.norm(rays, axis=1, keepdims=True)
        dist = _exit_distance(camera.position, rays, lo, hi)
        assert np.all(dist >= 0.5) and np.all(dist <= 10.0), dist


def test_sample_scene_with_handheld_camera(preset, room):
    if not hasattr(synthgen.core.camera, "sample_handheld_camera"):
        pytest.skip("the handheld camera sampler is not implemented yet")
    from synthgen.scene.sampling import sample_scene

    region = np.asarray(preset["camera"]["region"], dtype=float)
    walkable = [np.asarray(w["polygon"], dtype=float) for w in preset["walkable"]]
    for seed in SEEDS:
        scene = sample_scene(preset, seed=seed, crowd=preset["crowd"]["default"], hours=(10.0, 16.0), width=64, height=48)
        cam = scene.camera
        assert points_in_polygon(cam.position[None, :2], region)[0]
        assert 1.3 <= cam.position[2] <= 1.8 and 55.0 <= cam.hfov_deg <= 65.0 and -5.0 <= cam.pitch_deg <= 25.0
        assert len(scene.people) == 6
        for state in scene.frames[0]:
            assert any(points_in_polygon(state.position[None, :], poly)[0] for poly in walkable)
            assert np.hypot(*(state.position - cam.position[:2])) > 0.5
