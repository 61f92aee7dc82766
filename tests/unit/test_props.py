"""Tests for synthgen.assets.props (the prop registry, builders, scatter) and the scene presets that use it."""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest

from synthgen.assets.props import (
    INDOOR_KINDS,
    POINT_KINDS,
    PROP_KINDS,
    SEGMENT_KINDS,
    PropGeometry,
    build_prop,
    prop_kind,
    register_prop,
    scatter_specs,
    validate_prop,
    validate_scatter,
)
from synthgen.core.geometry import MATERIALS, LightSpec
from synthgen.core.labels import CLASS_NAMES
from synthgen.core.materials import GROUND_MATERIALS
from synthgen.core.polygons import points_in_polygon, polygon_area, polygons_intersect
from synthgen.errors import UsageError

SCENES = Path(__file__).resolve().parents[2] / "scenes"
PRESETS = ("festival_entrance", "plaza", "street", "station_square")

SPECS = {
    "crowd_barrier": {"kind": "crowd_barrier", "start": [0.0, 0.0], "end": [10.0, 3.0]},
    "fence": {"kind": "fence", "points": [[0.0, 0.0], [10.0, 0.0], [10.0, 8.0]], "scrim": True, "color": [0.1, 0.3, 0.2]},
    "kerb": {"kind": "kerb", "points": [[0.0, 0.0], [12.0, 0.0], [12.0, 6.0]], "height": 0.15},
    "sign": {"kind": "sign", "position": [2.0, 1.0], "yaw_deg": 20.0, "style": "board"},
    "gate": {"kind": "gate", "position": [3.0, -2.0], "yaw_deg": 30.0, "width": 8.0, "lanes": 5},
    "tent": {"kind": "tent", "position": [5.0, 5.0], "yaw_deg": 90.0, "size": [6.0, 4.0, 3.5]},
    "food_stall": {"kind": "food_stall", "position": [-4.0, 2.0], "yaw_deg": 45.0},
    "stage": {"kind": "stage", "position": [0.0, 40.0], "size": [16.0, 10.0, 9.0]},
    "lamp_post": {"kind": "lamp_post", "position": [1.0, 1.0], "height": 6.5},
    "tree": {"kind": "tree", "position": [-7.0, 3.0], "height": 9.0},
    "building": {"kind": "building", "position": [30.0, 30.0], "yaw_deg": 10.0, "size": [20.0, 12.0, 15.0]},
    "bin": {"kind": "bin", "position": [2.0, 2.0]},
    "bench": {"kind": "bench", "position": [2.0, -2.0], "yaw_deg": 200.0},
    "portable_toilet": {"kind": "portable_toilet", "position": [0.0, 0.0], "yaw_deg": 180.0},
    "flag": {"kind": "flag", "position": [0.0, 0.0], "height": 6.0},
}

TRIANGLE_LIMITS = {"tree": 3000, "stage": 10000, "gate": 12000, "bin": 500, "bench": 500,
                   "portable_toilet": 500, "lamp_post": 500, "flag": 600, "tent": 2000,
                   "food_stall": 1500, "building": 6000, "crowd_barrier": 2000, "fence": 2000, "kerb": 500,
                   "sign": 300}
#: Kinds at ground level that people step over: no footprint, lower than 0.5 m.
STEP_OVER = ("kerb",)


def _load(name: str) -> dict:
    with open(SCENES / f"{name}.toml", "rb") as f:
        return tomllib.load(f)


@pytest.fixture(scope="module", params=sorted(SPECS))
def built(request) -> tuple[str, PropGeometry]:
    kind = request.param
    return kind, build_prop(SPECS[kind], np.random.default_rng(7))


def test_spec_table_covers_every_kind():
    # outdoor kinds are checked by the generic tests below, indoor kinds (INDOOR_SPECS) at the end of the file
    assert not set(SPECS) & set(INDOOR_SPECS)
    assert set(SPECS) | set(INDOOR_SPECS) == set(PROP_KINDS)


def test_builds_with_valid_parts(built):
    kind, geo = built
    assert isinstance(geo, PropGeometry)
    assert 1 <= len(geo.parts) <= 8, f"{kind}: {len(geo.parts)} parts (should be merged)"
    keys = [(p.semantic, p.material) for p in geo.parts]
    assert len(keys) == len(set(keys)), f"{kind}: parts not merged per (semantic, material)"
    for part in geo.parts:
        assert part.semantic in CLASS_NAMES
        assert part.material in MATERIALS
        mesh = part.mesh
        assert len(mesh.faces) > 0
        colors = np.asarray(mesh.visual.vertex_colors)
        assert colors.dtype == np.uint8 and colors.shape == (len(mesh.vertices), 4)
        assert np.all(np.isfinite(mesh.vertices))
        assert mesh.faces.max() < len(mesh.vertices)
    tris = sum(len(p.mesh.faces) for p in geo.parts)
    assert tris <= TRIANGLE_LIMITS[kind], f"{kind}: {tris} triangles"
    zmin = min(np.asarray(p.mesh.vertices)[:, 2].min() for p in geo.parts)
    assert zmin >= -1e-6, f"{kind}: geometry below the ground"
    assert geo.height == pytest.approx(max(np.asarray(p.mesh.vertices)[:, 2].max() for p in geo.parts))
    assert geo.height > (0.05 if kind in STEP_OVER else 0.5)


def test_expected_semantics(built):
    kind, geo = built
    sems = {p.semantic for p in geo.parts}
    mats = {(p.semantic, p.material) for p in geo.parts}
    expected = {
        "crowd_barrier": {"fence"}, "fence": {"fence"}, "tent": {"tent"}, "stage": {"stage"},
        "lamp_post": {"pole"}, "tree": {"vegetation"}, "building": {"building"}, "gate": {"pole", "prop", "fence"},
        "food_stall": {"tent", "prop"}, "bin": {"prop"}, "bench": {"prop"}, "portable_toilet": {"prop"}, "flag": {"pole", "prop"},
        "kerb": {"ground"}, "sign": {"pole", "prop"},
    }[kind]
    assert expected <= sems, f"{kind}: semantics {sems}"
    if kind == "crowd_barrier":
        assert ("fence", "metal") in mats
    if kind == "tree":
        assert ("vegetation", "foliage") in mats
    if kind == "gate":
        assert ("prop", "fabric") in mats
    if kind in ("lamp_post", "food_stall"):
        assert any(p.material == "emissive" for p in geo.parts)


def test_lights(built):
    kind, geo = built
    for li in geo.lights:
        assert isinstance(li, LightSpec)
        assert li.kind in ("point", "spot", "area")
        assert li.night_only
        assert np.asarray(li.position).shape == (3,) and np.all(np.isfinite(li.position))
        assert np.linalg.norm(li.direction) == pytest.approx(1.0, abs=1e-6)
        assert 0 < li.power_w <= 5000
        assert 0.0 < li.position[2] <= geo.height + 0.5
    if kind == "lamp_post":
        assert len(geo.lights) >= 1
        li = geo.lights[0]
        assert 300 <= li.power_w <= 1500
        assert li.position[2] > 4.0
        assert li.color[0] >= li.color[2]  # warm
    if kind == "food_stall":
        assert any(li.kind == "area" for li in geo.lights)
    if kind == "stage":
        assert len(geo.lights) >= 2 and all(li.kind == "spot" for li in geo.lights)


def _convex_ccw(poly: np.ndarray) -> bool:
    p = np.asarray(poly, float)
    e = np.roll(p, -1, axis=0) - p
    cross = e[:, 0] * np.roll(e, -1, axis=0)[:, 1] - e[:, 1] * np.roll(e, -1, axis=0)[:, 0]
    return bool(np.all(cross > -1e-9)) and polygon_area(p, signed=True) > 0


def _assert_footprints_cover_base(kind, geo):
    """Footprints are CCW convex polygons, and every vertex touching the ground lies in one."""
    assert geo.footprints
    for fp in geo.footprints:
        assert fp.ndim == 2 and fp.shape[1] == 2 and len(fp) >= 3
        assert _convex_ccw(fp), f"{kind}: footprint not CCW convex: {fp}"
    base = np.concatenate([np.asarray(p.mesh.vertices) for p in geo.parts])
    base = base[base[:, 2] < 0.05][:, :2]
    assert len(base) > 0, f"{kind}: nothing touches the ground"
    inside = np.zeros(len(base), bool)
    for fp in geo.footprints:
        c = fp.mean(0)
        inside |= points_in_polygon(base, c + (fp - c) + np.sign(fp - c) * 0.02)  # 2 cm tolerance
    assert inside.all(), f"{kind}: {np.count_nonzero(~inside)} ground vertices outside footprints, e.g. {base[~inside][:3]}"


def test_footprints_ccw_convex_and_cover_base(built):
    kind, geo = built
    if kind in STEP_OVER:
        assert geo.footprints == []   # people step over a kerb: it blocks nobody
        return
    _assert_footprints_cover_base(kind, geo)


def test_point_prop_footprint_contains_position():
    for kind, spec in SPECS.items():
        if "position" not in spec or kind == "gate":  # the gate's centre is the open passage
            continue
        geo = build_prop(spec, np.random.default_rng(0))
        assert any(points_in_polygon(spec["position"], fp)[0] for fp in geo.footprints), kind


@pytest.mark.parametrize("kind", sorted(SPECS))
def test_deterministic(kind):
    a = build_prop(SPECS[kind], np.random.default_rng(3))
    b = build_prop(SPECS[kind], np.random.default_rng(3))
    assert len(a.parts) == len(b.parts)
    for pa, pb in zip(a.parts, b.parts):
        assert (pa.semantic, pa.material) == (pb.semantic, pb.material)
        np.testing.assert_array_equal(pa.mesh.vertices, pb.mesh.vertices)
        np.testing.assert_array_equal(pa.mesh.faces, pb.mesh.faces)
        np.testing.assert_array_equal(pa.mesh.visual.vertex_colors, pb.mesh.visual.vertex_colors)
    assert len(a.lights) == len(b.lights)
    for fa, fb in zip(a.footprints, b.footprints):
        np.testing.assert_array_equal(fa, fb)


def test_random_trees_differ_between_seeds():
    spec = {"kind": "tree", "position": [0.0, 0.0]}
    a = build_prop(spec, np.random.default_rng(1))
    b = build_prop(spec, np.random.default_rng(2))
    va = np.concatenate([p.mesh.vertices for p in a.parts])
    vb = np.concatenate([p.mesh.vertices for p in b.parts])
    assert va.shape != vb.shape or not np.allclose(va, vb)


def test_yaw_rotates_front():
    # the food stall's canopy light sits in front (local -y): yaw 90 puts it at +x
    geo = build_prop({"kind": "food_stall", "position": [0.0, 0.0], "yaw_deg": 90.0, "style": "stall"}, np.random.default_rng(0))
    assert geo.lights[0].position[0] > 0.5 and abs(geo.lights[0].position[1]) < 0.5


def test_gate_lanes_extend_towards_minus_y():
    geo = build_prop({"kind": "gate", "position": [0.0, 0.0], "width": 8.0, "lanes": 4, "lane_length": 10.0}, np.random.default_rng(0))
    fence = [p for p in geo.parts if p.semantic == "fence"][0]
    y = np.asarray(fence.mesh.vertices)[:, 1]
    assert y.min() < -9.5 and y.max() < 0.5
    # lanes + 1 separators, 2 towers, 3 podiums
    assert len(geo.footprints) == 5 + 2 + 3


@pytest.mark.parametrize(
    "spec, match",
    [
        ({"kind": "spaceship", "position": [0, 0]}, r"props\[4\] \(spaceship\).*unknown prop kind"),
        ({"position": [0, 0]}, r"missing required key 'kind'"),
        ({"kind": "tent"}, r"props\[4\] \(tent\).*missing required key 'position'"),
        ({"kind": "tent", "position": [0, 0], "size": [3, 3]}, r"props\[4\] \(tent\)\.size must be a list of 3 numbers, got \[3, 3\]"),
        ({"kind": "tent", "position": [0, 0], "size": [3, -3, 3]}, r"\(tent\)\.size\[1\] must be >= 1\.0, got -3"),
        ({"kind": "tree", "position": [0, "a"]}, r"\(tree\)\.position\[1\] must be a number, got 'a'"),
        ({"kind": "crowd_barrier", "start": [0, 0]}, r"missing required key 'end'"),
        ({"kind": "fence", "points": [[0, 0]]}, r"\.points must be a list of at least 2"),
        ({"kind": "fence", "start": [0, 0], "end": [0, 0.1]}, r"shorter than"),
        ({"kind": "gate", "position": [0, 0]}, r"missing required key 'width'"),
        ({"kind": "gate", "position": [0, 0], "width": 8, "lanes": 2.5}, r"\(gate\)\.lanes must be an integer in 1\.\.20, got 2\.5"),
        ({"kind": "lamp_post", "position": [0, 0], "color": [2, 0, 0]}, r"\(lamp_post\)\.color\[0\] must be <= 1\.0, got 2"),
        ({"kind": "food_stall", "position": [0, 0], "style": "boat"}, r"\(food_stall\)\.style must be one of truck, stall, got 'boat'"),
        ({"kind": "tree", "position": [0, 0], "height": float("nan")}, r"\(tree\)\.height must be finite"),
    ],
)
def test_bad_specs_raise(spec, match):
    with pytest.raises(UsageError, match=match) as info:
        build_prop(spec, np.random.default_rng(0), index=4)
    assert "\n" not in str(info.value)


def test_scatter_specs():
    region = [[0.0, 0.0], [30.0, 0.0], [30.0, 20.0], [0.0, 20.0]]
    sc = {"kind": "tree", "count": 10, "region": region, "min_spacing": 4.0, "height": [5.0, 9.0], "style": "conifer"}
    a = scatter_specs(sc, np.random.default_rng(5))
    b = scatter_specs(sc, np.random.default_rng(5))
    assert a == b and len(a) == 10
    pos = np.array([s["position"] for s in a])
    assert points_in_polygon(pos, region).all()
    d = np.linalg.norm(pos[:, None] - pos[None], axis=-1) + np.eye(len(pos)) * 1e9
    assert d.min() >= 4.0
    for s in a:
        assert 5.0 <= s["height"] <= 9.0 and s["style"] == "conifer"
        build_prop(s, np.random.default_rng(0))
    sized = scatter_specs({"kind": "building", "count": 2, "region": [[0, 0], [100, 0], [100, 100], [0, 100]],
                           "size": [[10, 20], [8, 12], [6, 30]]}, np.random.default_rng(0))
    for s in sized:
        assert 10 <= s["size"][0] <= 20 and 6 <= s["size"][2] <= 30
    with pytest.raises(UsageError, match="region"):
        scatter_specs({"kind": "tree", "count": 3, "region": [[0, 0], [1, 1]]}, np.random.default_rng(0))
    with pytest.raises(UsageError, match="point prop"):
        scatter_specs({"kind": "fence", "count": 3, "region": region}, np.random.default_rng(0))
    with pytest.raises(UsageError, match="count"):
        scatter_specs({"kind": "tree", "region": region}, np.random.default_rng(0))


def test_polygon_helpers():
    sq = np.array([[0, 0], [2, 0], [2, 2], [0, 2]], float)
    assert polygon_area(sq) == 4.0 and polygon_area(sq[::-1], signed=True) == -4.0
    assert polygons_intersect(sq, sq + 1)
    assert polygons_intersect(sq, sq * 0.25 + 0.5)      # contained
    assert polygons_intersect(sq * 0.25 + 0.5, sq)      # containing
    assert not polygons_intersect(sq, sq + [2, 0])      # touching edge
    assert not polygons_intersect(sq, sq + [5, 5])
    cross = np.array([[-1, 0.5], [3, 0.5], [3, 1.5], [-1, 1.5]], float)  # no vertex inside
    assert polygons_intersect(sq, cross)


# ---------------------------------------------------------------- presets
@pytest.fixture(scope="module", params=PRESETS)
def preset(request):
    cfg = _load(request.param)
    props = [build_prop(spec, np.random.default_rng(i), index=i) for i, spec in enumerate(cfg.get("props", []))]
    return request.param, cfg, props


def test_preset_schema(preset):
    name, cfg, props = preset
    assert cfg["name"] == name and isinstance(cfg["description"], str)
    g = cfg["ground"]
    assert len(g["size"]) == 2 and g["material"] in GROUND_MATERIALS
    for path in g.get("paths", []):
        assert path["material"] in GROUND_MATERIALS and len(path["polygon"]) >= 3
    assert cfg["walkable"]
    for w in cfg["walkable"]:
        assert len(w["polygon"]) >= 3 and w["weight"] > 0
    for goal in cfg["goals"]:
        assert goal["kind"] in ("gate", "stage", "stall", "exit")
        assert len(goal["position"]) == 2 and 0.0 <= goal["queue_direction_deg"] < 360.0
    cam = cfg["camera"]
    for key in ("height_m", "pitch_deg", "hfov_deg", "roll_deg", "azimuth_deg"):
        assert len(cam[key]) == 2 and cam[key][0] <= cam[key][1], key
    assert cam["height_m"][0] >= 3.0 and cam["height_m"][1] <= 25.0   # CCTV masts: 3-25 m (docs/presets.md)
    assert 0 < cam["pitch_deg"][0] and cam["pitch_deg"][1] < 90
    crowd = cfg["crowd"]
    assert crowd["default"] > 0 and 0 <= crowd["queue_fraction"] + crowd["cluster_fraction"] <= 1
    assert props, "every preset has props"


def test_preset_walkable_area(preset):
    name, cfg, _ = preset
    total = sum(polygon_area(w["polygon"]) for w in cfg["walkable"])
    assert total > 2000.0, f"{name}: walkable area {total:.0f} m^2"


def test_preset_camera_target_inside_walkable(preset):
    name, cfg, _ = preset
    target = np.asarray(cfg["camera"]["target"], float)
    for p in np.vstack([target, target.mean(0)]):
        assert any(points_in_polygon(p, w["polygon"])[0] for w in cfg["walkable"]), f"{name}: target point {p} not walkable"


def test_preset_goals_on_ground(preset):
    name, cfg, _ = preset
    half = np.asarray(cfg["ground"]["size"], float) / 2
    for goal in cfg["goals"]:
        assert np.all(np.abs(goal["position"]) < half)


def _all_footprints(cfg: dict, props: list[PropGeometry], seed: int) -> list[tuple[str, np.ndarray]]:
    out = [(f"props[{i}] ({spec['kind']})", fp) for i, (spec, geo) in enumerate(zip(cfg.get("props", []), props)) for fp in geo.footprints]
    rng = np.random.default_rng(seed)
    for j, sc in enumerate(cfg.get("scatter", [])):
        for spec in scatter_specs(sc, rng, index=j):
            for fp in build_prop(spec, rng).footprints:
                out.append((f"scatter[{j}] ({spec['kind']})", fp))
    return out


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_preset_walkable_clear_of_footprints(preset, seed):
    name, cfg, props = preset
    for label, fp in _all_footprints(cfg, props, seed):
        for k, w in enumerate(cfg["walkable"]):
            assert not polygons_intersect(np.asarray(w["polygon"], float), fp), f"{name}: walkable[{k}] intersects {label}"


def test_festival_has_expected_content():
    cfg = _load("festival_entrance")
    kinds = [p["kind"] for p in cfg["props"]] + [s["kind"] for s in cfg.get("scatter", [])]
    for kind in ("gate", "fence", "crowd_barrier", "food_stall", "tent", "stage", "lamp_post", "portable_toilet", "bin", "tree", "building"):
        assert kind in kinds, kind
    gate_goals = [g for g in cfg["goals"] if g["kind"] == "gate"]
    assert gate_goals and 4 <= gate_goals[0]["lanes"] <= 6
    total = sum(polygon_area(w["polygon"]) for w in cfg["walkable"])
    assert total / 0.7 ** 2 > 1000  # room for 1000 people at 0.7 m spacing


# ---------------------------------------------------------------- indoor props
INDOOR_SPECS = {
    "room": {"kind": "room", "position": [1.0, -2.0], "yaw_deg": 20.0, "size": [6.0, 5.0, 2.8], "door_wall": "front",
             "windows": [{"wall": "back", "offset": -1.0, "width": 1.2, "curtains": True},
                         {"wall": "left", "offset": 0.5, "width": 1.0}]},
    "table": {"kind": "table", "position": [1.0, 1.0], "yaw_deg": 15.0, "size": [1.6, 0.9, 0.75], "items": True},
    "chair": {"kind": "chair", "position": [0.5, -0.5], "yaw_deg": 180.0},
    "sofa": {"kind": "sofa", "position": [-1.0, 2.0], "yaw_deg": 270.0, "size": [2.2, 0.92, 0.85]},
    "bed": {"kind": "bed", "position": [2.0, 2.0], "yaw_deg": 90.0, "size": [1.6, 2.0, 0.55]},
    "shelf": {"kind": "shelf", "position": [0.0, 3.0], "size": [1.0, 0.32, 1.9]},
    "cabinet": {"kind": "cabinet", "position": [-2.0, -1.0], "yaw_deg": 180.0, "style": "kitchen", "size": [2.4, 0.6, 0.9]},
    "desk": {"kind": "desk", "position": [2.5, -2.0], "yaw_deg": 10.0, "monitors": 2},
    "floor_lamp": {"kind": "floor_lamp", "position": [-2.5, 2.5], "height": 1.6},
    "rug": {"kind": "rug", "position": [0.0, 0.0], "yaw_deg": 30.0, "size": [2.0, 1.4]},
    "tv": {"kind": "tv", "position": [-3.0, 0.0], "yaw_deg": 90.0, "screen_in": 55.0},
    "plant": {"kind": "plant", "position": [3.0, 3.0], "style": "bush", "height": 0.9},
}
INDOOR_STYLES = {"table": ("rect", "round"), "chair": ("wood", "metal", "upholstered", "office"),
                 "cabinet": ("sideboard", "wardrobe", "kitchen"), "plant": ("bush", "tall", "leaves")}


def _indoor_variants():
    """Every indoor spec, plus every style of the styled kinds, plus unspecified (random) variants."""
    out = [(kind, spec) for kind, spec in sorted(INDOOR_SPECS.items())]
    for kind, styles in sorted(INDOOR_STYLES.items()):
        out += [(f"{kind}-{style}", {"kind": kind, "position": [0.5, 0.5], "style": style}) for style in styles]
    out += [(f"{kind}-random", {"kind": kind, "position": [0.0, 0.0], "yaw_deg": 45.0}) for kind in sorted(INDOOR_SPECS)]
    return out


INDOOR_VARIANTS = _indoor_variants()


@pytest.fixture(scope="module", params=INDOOR_VARIANTS, ids=[name for name, _ in INDOOR_VARIANTS])
def indoor(request) -> tuple[str, dict, list[PropGeometry]]:
    name, spec = request.param
    return spec["kind"], spec, [build_prop(spec, np.random.default_rng(seed)) for seed in range(4)]


def test_indoor_kinds_registered():
    assert set(INDOOR_KINDS) == set(INDOOR_SPECS) and set(INDOOR_KINDS) <= set(POINT_KINDS)


def test_indoor_builds_with_valid_parts(indoor):
    kind, spec, geos = indoor
    for geo in geos:
        assert 1 <= len(geo.parts) <= 8
        keys = [(p.semantic, p.material) for p in geo.parts]
        assert len(keys) == len(set(keys)), f"{kind}: parts not merged per (semantic, material)"
        for part in geo.parts:
            assert part.semantic in CLASS_NAMES and part.material in MATERIALS
            colors = np.asarray(part.mesh.visual.vertex_colors)
            assert colors.dtype == np.uint8 and colors.shape == (len(part.mesh.vertices), 4)
            assert len(part.mesh.faces) > 0 and part.mesh.faces.max() < len(part.mesh.vertices)
            assert np.all(np.isfinite(part.mesh.vertices))
        assert geo.triangle_count < 2000, f"{kind}: {geo.triangle_count} triangles"
        zmin = min(np.asarray(p.mesh.vertices)[:, 2].min() for p in geo.parts)
        assert zmin >= -1e-6, f"{kind}: geometry below the floor ({zmin})"
        assert geo.height == pytest.approx(max(np.asarray(p.mesh.vertices)[:, 2].max() for p in geo.parts))


def test_indoor_semantics_and_materials(indoor):
    kind, spec, geos = indoor
    for geo in geos:
        sems = {p.semantic for p in geo.parts}
        mats = {(p.semantic, p.material) for p in geo.parts}
        if kind == "room":
            assert "building" in sems and sems <= {"building", "prop"}
            assert ("building", "matte") in mats                 # walls and ceiling
            assert ("prop", "emissive") in mats                  # the ceiling fixtures glow
        elif kind == "plant":
            assert sems == {"vegetation"} and ("vegetation", "foliage") in mats
        else:
            assert sems == {"prop"}, f"{kind}: {sems}"
        if kind == "sofa":
            assert ("prop", "fabric") in mats
        if kind == "rug":
            assert mats == {("prop", "fabric")} and geo.height <= 0.02
        if kind == "floor_lamp":
            assert ("prop", "emissive") in mats and ("prop", "fabric") in mats
        if kind == "desk" and spec.get("monitors", 1):
            assert ("prop", "glossy") in mats or ("prop", "emissive") in mats   # the screen


def test_indoor_proportions():
    rng = np.random.default_rng(0)
    expect = {"table": (0.7, 0.8), "chair": (0.8, 1.15), "sofa": (0.75, 0.95), "bed": (0.9, 1.4), "shelf": (1.6, 2.05),
              "desk": (0.95, 1.5), "floor_lamp": (1.35, 1.75), "tv": (0.9, 1.8), "rug": (0.01, 0.013)}
    for kind, (lo, hi) in expect.items():
        for seed in range(5):
            geo = build_prop({"kind": kind, "position": [0.0, 0.0], **({"style": "rect", "items": False} if kind == "table" else {})},
                             np.random.default_rng([seed, 9]))
            assert lo <= geo.height <= hi, f"{kind}: height {geo.height:.2f} not in [{lo}, {hi}]"
    room = build_prop({"kind": "room", "position": [0.0, 0.0]}, rng)
    assert 2.5 <= room.height - 0.1 <= 3.2


def test_indoor_lights(indoor):
    kind, spec, geos = indoor
    for geo in geos:
        for li in geo.lights:
            assert isinstance(li, LightSpec) and not li.night_only, f"{kind}: indoor lights are on day and night"
            assert np.asarray(li.position).shape == (3,) and np.all(np.isfinite(li.position))
            assert np.linalg.norm(li.direction) == pytest.approx(1.0, abs=1e-6)
            assert 0.0 < li.position[2] <= geo.height
        if kind == "room":
            assert 1 <= len(geo.lights) <= 3
            for li in geo.lights:
                assert li.kind == "area" and np.allclose(li.direction, [0.0, 0.0, -1.0])
                assert 150.0 <= li.power_w <= 400.0
                assert li.position[2] > geo.height - 0.3   # just under the ceiling
        elif kind == "floor_lamp":
            assert len(geo.lights) == 1 and geo.lights[0].kind == "point"
            assert 10.0 <= geo.lights[0].power_w <= 150.0 and 1.0 < geo.lights[0].position[2] < geo.height
        else:
            assert geo.lights == []


def test_indoor_footprints(indoor):
    kind, spec, geos = indoor
    for geo in geos:
        if kind == "rug":
            assert geo.footprints == []
            continue
        _assert_footprints_cover_base(kind, geo)
        if kind != "room":
            assert any(points_in_polygon(spec["position"], fp)[0] for fp in geo.footprints), kind


def test_room_footprints_are_wall_strips():
    spec = INDOOR_SPECS["room"]
    geo = build_prop(spec, np.random.default_rng(0))
    assert len(geo.footprints) == 4
    yaw = np.radians(spec["yaw_deg"])
    rot = np.array([[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]])
    w, d, _ = spec["size"]
    for fp in geo.footprints:
        local = (fp - spec["position"]) @ rot            # world -> room frame
        ext = np.sort(local.max(0) - local.min(0))
        assert 0.12 <= ext[0] <= 0.2, f"wall strip {ext[0]:.3f} m wide"
    # the interior (minus the 4 cm trim band) is free floor
    inner = np.array([[-w / 2 + 0.05, -d / 2 + 0.05], [w / 2 - 0.05, -d / 2 + 0.05],
                      [w / 2 - 0.05, d / 2 - 0.05], [-w / 2 + 0.05, d / 2 - 0.05]]) @ rot.T + spec["position"]
    assert not any(polygons_intersect(inner, fp) for fp in geo.footprints)
    assert not any(points_in_polygon(spec["position"], fp)[0] for fp in geo.footprints)
    # closed: the shell covers the interior outline from the floor to the ceiling
    walls = [p for p in geo.parts if (p.semantic, p.material) == ("building", "matte")][0]
    v = (np.asarray(walls.mesh.vertices)[:, :2] - spec["position"]) @ rot
    assert v[:, 0].min() <= -w / 2 - 0.1 and v[:, 0].max() >= w / 2 + 0.1
    assert v[:, 1].min() <= -d / 2 - 0.1 and v[:, 1].max() >= d / 2 + 0.1
    assert geo.height >= spec["size"][2]


@pytest.mark.parametrize("kind", sorted(INDOOR_SPECS))
def test_indoor_deterministic(kind):
    a = build_prop(INDOOR_SPECS[kind], np.random.default_rng(3))
    b = build_prop(INDOOR_SPECS[kind], np.random.default_rng(3))
    assert [(p.semantic, p.material) for p in a.parts] == [(p.semantic, p.material) for p in b.parts]
    for pa, pb in zip(a.parts, b.parts):
        np.testing.assert_array_equal(pa.mesh.vertices, pb.mesh.vertices)
        np.testing.assert_array_equal(pa.mesh.faces, pb.mesh.faces)
        np.testing.assert_array_equal(pa.mesh.visual.vertex_colors, pb.mesh.visual.vertex_colors)
    assert [(li.kind, li.power_w) for li in a.lights] == [(li.kind, li.power_w) for li in b.lights]
    assert len(a.footprints) == len(b.footprints)
    for fa, fb in zip(a.footprints, b.footprints):
        np.testing.assert_array_equal(fa, fb)


def test_indoor_yaw_puts_back_on_the_wall():
    # a shelf with yaw 270 stands against a wall at +x: its back panel is its largest-x geometry
    geo = build_prop({"kind": "shelf", "position": [3.0, 0.0], "yaw_deg": 270.0, "size": [1.0, 0.3, 1.8]}, np.random.default_rng(0))
    v = np.concatenate([np.asarray(p.mesh.vertices) for p in geo.parts])
    assert v[:, 0].max() == pytest.approx(3.15, abs=1e-6) and v[:, 0].min() == pytest.approx(2.85, abs=1e-6)
    assert np.ptp(v[:, 1]) == pytest.approx(1.0, abs=1e-6)


@pytest.mark.parametrize(
    "spec, match",
    [
        ({"kind": "room", "position": [0, 0], "size": [5, 4]}, r"\(room\)\.size must be a list of 3"),
        ({"kind": "room", "position": [0, 0], "size": [4, 4, 7]}, r"\(room\)\.size\[2\] must be <= 6\.0"),
        ({"kind": "room", "position": [0, 0], "door_wall": "ceiling"}, r"\(room\)\.door_wall must be one of"),
        ({"kind": "room", "position": [0, 0], "size": [4, 4, 2.8], "door_offset": 3.0}, r"door_offset"),
        ({"kind": "room", "position": [0, 0], "size": [4, 4, 2.8], "windows": [{"wall": "back", "offset": 1.9}]}, r"does not fit"),
        ({"kind": "room", "position": [0, 0], "windows": [{"wall": "roof", "offset": 0.0}]}, r"\(room\)\.windows\[0\]\.wall must be one of front, right, back, left"),
        ({"kind": "room", "position": [0, 0], "lights": 9}, r"\(room\)\.lights must be an integer in 0\.\.6, got 9"),
        ({"kind": "room", "position": [0, 0], "size": [4, 4, 2.8], "door_wall": "back", "door_offset": 0.0,
          "windows": [{"wall": "back", "offset": 0.3}]}, r"overlaps the door"),
        ({"kind": "chair", "position": [0, 0], "style": "throne"}, r"\(chair\)\.style must be one of"),
        ({"kind": "sofa", "position": [0, 0], "seats": 7}, r"\(sofa\)\.seats must be an integer in 1\.\.4"),
        ({"kind": "desk", "position": [0, 0], "monitors": 3}, r"\(desk\)\.monitors must be an integer in 0\.\.2"),
        ({"kind": "table", "position": [0, 0], "items": "yes"}, r"\(table\)\.items must be true or false, got 'yes'"),
        ({"kind": "rug", "position": [0, 0], "size": [2.0, 1.0, 0.1]}, r"\(rug\)\.size must be a list of 2"),
        ({"kind": "plant"}, r"missing required key 'position'"),
    ],
)
def test_indoor_bad_specs_raise(spec, match):
    with pytest.raises(UsageError, match=match) as info:
        build_prop(spec, np.random.default_rng(0), index=2)
    assert "\n" not in str(info.value)


def test_indoor_scatter():
    region = [[-2.0, -2.0], [2.0, -2.0], [2.0, 2.0], [-2.0, 2.0]]
    specs = scatter_specs({"kind": "plant", "count": 4, "region": region, "height": [0.5, 1.2]}, np.random.default_rng(1))
    assert len(specs) == 4
    for s in specs:
        assert 0.5 <= s["height"] <= 1.2
        geo = build_prop(s, np.random.default_rng(0))
        assert {p.semantic for p in geo.parts} == {"vegetation"}


# ---------------------------------------------------------------- registry and strict parameters
ALL_PRESETS = sorted(p.stem for p in SCENES.glob("*.toml"))
WHERE = "preset scenes/x.toml: props[3]"


def test_kinds_are_derived_from_the_registry():
    assert len(set(PROP_KINDS)) == len(PROP_KINDS), "a kind is registered once"
    assert PROP_KINDS == SEGMENT_KINDS + POINT_KINDS
    assert set(SEGMENT_KINDS) == {"crowd_barrier", "fence", "kerb"}
    assert set(INDOOR_KINDS) <= set(POINT_KINDS)
    for kind in PROP_KINDS:
        entry = prop_kind(kind)
        assert entry.name == kind
        assert entry.placement == ("segment" if kind in SEGMENT_KINDS else "point")
        assert entry.indoor == (kind in INDOOR_KINDS)
        assert "kind" not in entry.params and all(p.doc for p in entry.params.values()), kind
        common = ("start", "end", "points") if kind in SEGMENT_KINDS else ("position", "yaw_deg")
        assert set(common) <= set(entry.params), kind


def test_a_kind_cannot_be_registered_twice():
    with pytest.raises(ValueError, match="registered twice"):
        register_prop("tent", placement="point")(lambda spec, rng, ctx: None)
    with pytest.raises(ValueError, match="placement"):
        register_prop("hovercraft", placement="air")
    assert PROP_KINDS.count("tent") == 1


@pytest.mark.parametrize("name", ALL_PRESETS)
def test_every_preset_table_validates(name):
    cfg = _load(name)
    for i, spec in enumerate(cfg.get("props", [])):
        assert spec["kind"] in PROP_KINDS
        validate_prop(spec, f"preset scenes/{name}.toml: props[{i}]")
    for j, sc in enumerate(cfg.get("scatter", [])):
        assert sc["kind"] in POINT_KINDS
        validate_scatter(sc, f"preset scenes/{name}.toml: scatter[{j}]")


def test_unknown_key_names_the_key_and_the_known_ones():
    spec = {"kind": "tent", "position": [0.0, 0.0], "colour": [1.0, 0.0, 0.0]}
    with pytest.raises(UsageError) as info:
        validate_prop(spec, WHERE)
    msg = str(info.value)
    assert msg.startswith("preset scenes/x.toml: props[3] (tent): unknown key 'colour' (known: ")
    assert "color" in msg and "stripe_color" in msg and "position" in msg and "\n" not in msg
    with pytest.raises(UsageError, match=r"props\[3\] \(tent\): unknown key 'colour'"):
        build_prop(spec, np.random.default_rng(0), index=3)


def test_wrong_type_is_caught_by_validation():
    with pytest.raises(UsageError) as info:
        validate_prop({"kind": "tent", "position": [0.0, 0.0], "size": "big"}, WHERE)
    assert str(info.value) == "preset scenes/x.toml: props[3] (tent).size must be a list of 3 numbers, got 'big'"
    with pytest.raises(UsageError, match=r"\(tent\)\.striped must be true or false, got 'yes'"):
        validate_prop({"kind": "tent", "position": [0.0, 0.0], "striped": "yes"}, WHERE)
    with pytest.raises(UsageError, match=r"\(lamp_post\)\.arms must be an integer in 1\.\.2, got 1\.0"):
        validate_prop({"kind": "lamp_post", "position": [0.0, 0.0], "arms": 1.0}, WHERE)
    with pytest.raises(UsageError, match=r"\(fence\)\.points\[1\] must be a list of 2 numbers"):
        validate_prop({"kind": "fence", "points": [[0.0, 0.0], "x"]}, WHERE)
    with pytest.raises(UsageError, match=r"\(room\)\.windows\[0\]: unknown key 'colour'"):
        validate_prop({"kind": "room", "position": [0.0, 0.0], "windows": [{"wall": "back", "colour": 1}]}, WHERE)
    with pytest.raises(UsageError, match=r"\(room\)\.windows must be an integer in 0\.\.12 or a list"):
        validate_prop({"kind": "room", "position": [0.0, 0.0], "windows": "many"}, WHERE)
    assert validate_prop({"kind": "tent", "position": [0.0, 0.0], "size": [3, 3, 3]}, WHERE) is None


def test_unknown_kind_names_the_known_ones():
    with pytest.raises(UsageError) as info:
        validate_prop({"kind": "spaceship", "position": [0.0, 0.0]}, WHERE)
    msg = str(info.value)
    assert msg.startswith("preset scenes/x.toml: props[3] (spaceship): unknown prop kind 'spaceship' (known: ")
    assert all(kind in msg for kind in PROP_KINDS)
    with pytest.raises(UsageError, match="a prop must be a table"):
        validate_prop(["tent"], WHERE)
    with pytest.raises(UsageError, match="unknown prop kind"):
        prop_kind("spaceship")


def test_segment_props_need_one_line():
    with pytest.raises(UsageError, match="either 'points' or 'start' and 'end'"):
        validate_prop({"kind": "fence", "points": [[0, 0], [5, 0]], "start": [0, 0]}, WHERE)
    with pytest.raises(UsageError, match=r"\(crowd_barrier\): unknown key 'yaw_deg'"):
        validate_prop({"kind": "crowd_barrier", "start": [0, 0], "end": [5, 0], "yaw_deg": 10.0}, WHERE)


def test_builder_value_errors_are_usage_errors():
    spec = {"kind": "room", "position": [0, 0], "size": [4, 4, 2.8], "door_offset": 3.0}
    validate_prop(spec, WHERE)   # the fit depends on the size and the door: found when building
    with pytest.raises(UsageError, match=r"props\[3\] \(room\): 'door_offset' 3\.0 puts the door outside"):
        build_prop(spec, np.random.default_rng(0), where=WHERE)


def test_validate_scatter():
    region = [[0.0, 0.0], [30.0, 0.0], [30.0, 20.0], [0.0, 20.0]]
    where = "preset scenes/x.toml: scatter[0]"
    validate_scatter({"kind": "tree", "count": 3, "region": region, "height": [5.0, 9.0], "style": "conifer"}, where)
    validate_scatter({"kind": "gate", "count": 1, "region": region, "width": [6.0, 8.0]}, where)
    with pytest.raises(UsageError, match=r"scatter\[0\] \(tree\): unknown key 'colour' \(known: "):
        validate_scatter({"kind": "tree", "count": 3, "region": region, "colour": [0.1, 0.5, 0.1]}, where)
    with pytest.raises(UsageError, match=r"\(tree\): unknown key 'position'"):
        validate_scatter({"kind": "tree", "count": 3, "region": region, "position": [1.0, 1.0]}, where)
    with pytest.raises(UsageError, match=r"\(tree\)\.height\[1\] must be <= 30\.0, got 90"):
        validate_scatter({"kind": "tree", "count": 3, "region": region, "height": [5, 90]}, where)
    with pytest.raises(UsageError, match=r"\(gate\)\.lanes: a \[lo, hi\] range is sampled to one number"):
        validate_scatter({"kind": "gate", "count": 1, "region": region, "width": 8.0, "lanes": [3, 5]}, where)
    with pytest.raises(UsageError, match=r"\(rug\)\.size: a \[lo, hi\] range"):
        validate_scatter({"kind": "rug", "count": 1, "region": region, "size": [2.0, 1.4]}, where)
    validate_scatter({"kind": "rug", "count": 1, "region": region, "size": [[2.0, 2.5], [1.4, 1.6]]}, where)
    with pytest.raises(UsageError, match=r"\(gate\): missing required key 'width'"):
        validate_scatter({"kind": "gate", "count": 1, "region": region}, where)
    with pytest.raises(UsageError, match=r"\(tree\)\.count must be an integer"):
        validate_scatter({"kind": "tree", "count": "ten", "region": region}, where)
    with pytest.raises(UsageError, match=r"\(tree\)\.region must be a polygon .* positive area"):
        validate_scatter({"kind": "tree", "count": 1, "region": [[0, 0], [1, 1], [2, 2]]}, where)
    with pytest.raises(UsageError, match=r"scatter\[0\] \(fence\): scatter kind must be a point prop"):
        validate_scatter({"kind": "fence", "count": 1, "region": region}, where)
    for spec in scatter_specs({"kind": "rug", "count": 2, "region": region, "size": [[2.0, 2.5], [1.4, 1.6]]},
                              np.random.default_rng(0)):
        validate_prop(spec, where)
