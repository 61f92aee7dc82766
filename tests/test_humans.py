"""Tests for synthgen.assets.humans (pure numpy, fast)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from synthgen.core.geometry import vertex_colors
from synthgen.assets.humans import (
    JOINT_NAMES,
    PART_MATERIALS,
    Appearance,
    Pose,
    _Builder,
    _Style,
    _template,
    build_person,
    make_rig,
    person_to_world,
    posed_vertices,
    sample_appearance,
    sample_pose,
)

REQUIRED_JOINTS = (
    "head_top", "head", "neck", "left_shoulder", "right_shoulder", "left_elbow", "right_elbow",
    "left_wrist", "right_wrist", "left_hip", "right_hip", "left_knee", "right_knee", "left_ankle",
    "right_ankle", "pelvis", "left_toe", "right_toe",
)

POSES = [Pose("stand")] + [Pose("walk", phase=float(p), stride=1.0) for p in np.linspace(0, 1, 8, endpoint=False)] + [
    Pose("walk", phase=0.3, stride=0.4),
    Pose("arms_raised"),
    Pose("arms_raised", arm_raise=0.5, arms="left"),
    Pose("arms_raised", arm_raise=0.8, arms="right"),
]


def _all_vertices(person) -> np.ndarray:
    return np.concatenate([np.asarray(p.mesh.vertices) for p in person.parts])


def _appearances(n: int = 12, seed: int = 7) -> list[Appearance]:
    rng = np.random.default_rng(seed)
    apps = [sample_appearance(rng) for _ in range(n)]
    # make sure every discrete option is exercised
    apps.append(Appearance(hair_style="bald", top_pattern="checks", sleeves="long", bottom_style="skirt",
                           accessories=("cap", "backpack", "bag"), height=1.5, build=1.0))
    apps.append(Appearance(hair_style="ponytail", top_pattern="stripes", sleeves="short", bottom_style="shorts",
                           accessories=("bag",), height=2.0, build=0.0))
    apps.append(Appearance(hair_style="long", top_pattern="plain", sleeves="long", bottom_style="trousers",
                           accessories=("backpack",), height=1.75, build=0.5))
    return apps


APPS = _appearances()


def test_joint_names_order():
    assert JOINT_NAMES[: len(REQUIRED_JOINTS)] == REQUIRED_JOINTS
    assert len(set(JOINT_NAMES)) == len(JOINT_NAMES)


@pytest.mark.parametrize("app", APPS[::3] + APPS[-3:])
def test_topology_independent_of_pose(app):
    ref = build_person(app, Pose("stand"))
    assert [p.material for p in ref.parts] == list(PART_MATERIALS)
    for pose in POSES:
        person = build_person(app, pose)
        assert len(person.parts) == len(ref.parts)
        for a, b in zip(ref.parts, person.parts):
            assert a.semantic == b.semantic == "person"
            assert a.material == b.material
            assert len(a.mesh.vertices) == len(b.mesh.vertices)
            np.testing.assert_array_equal(np.asarray(a.mesh.faces), np.asarray(b.mesh.faces))
            np.testing.assert_array_equal(vertex_colors(a.mesh), vertex_colors(b.mesh))
        # the fast path agrees with the full build
        fast = posed_vertices(app, pose)
        for part, v in zip(person.parts, fast):
            np.testing.assert_allclose(np.asarray(part.mesh.vertices), v)


def test_triangle_budget_and_colours():
    for app in APPS:
        rig = make_rig(app)
        assert 1500 <= rig.n_triangles <= 4600
        person = build_person(app, Pose("stand"))
        for part in person.parts:
            col = vertex_colors(part.mesh)
            assert col.shape == (len(part.mesh.vertices), 4) and col.dtype == np.uint8
            faces = np.asarray(part.mesh.faces)
            assert faces.min() >= 0 and faces.max() < len(part.mesh.vertices)
    # skin colour is on the skin part, top colour on the fabric part
    app = Appearance(skin=(0.3, 0.2, 0.1), top_color=(1.0, 0.0, 0.0))
    person = build_person(app, Pose("stand"))
    skin = vertex_colors(person.parts[0].mesh)[:, :3]
    fabric = vertex_colors(person.parts[1].mesh)[:, :3]
    assert (np.all(skin == [76, 51, 26], axis=1)).mean() > 0.8
    assert np.any(np.all(fabric == [255, 0, 0], axis=1))


def test_patterns_use_two_colours():
    for pattern in ("stripes", "checks"):
        app = Appearance(top_pattern=pattern, top_color=(1.0, 0.0, 0.0), top_pattern_color=(0.0, 0.0, 1.0))
        fabric = vertex_colors(build_person(app, Pose("stand")).parts[1].mesh)[:, :3]
        red = np.all(fabric == [255, 0, 0], axis=1).sum()
        blue = np.all(fabric == [0, 0, 255], axis=1).sum()
        assert red > 50 and blue > 50


@pytest.mark.parametrize("app", APPS)
def test_height_and_ground_contact(app):
    stand = build_person(app, Pose("stand"))
    v = _all_vertices(stand)
    assert abs(v[:, 2].min()) < 1e-9
    top = stand.joints["head_top"][2]
    assert abs(top - app.height) <= 0.02 * app.height
    # the mesh top (without raised arms) is the head
    assert abs(v[:, 2].max() - app.height) <= 0.025 * app.height
    for phase in np.linspace(0.0, 1.0, 8):
        w = _all_vertices(build_person(app, Pose("walk", phase=float(phase))))
        assert w[:, 2].min() >= -1e-6
        assert w[:, 2].min() < 1e-6


@pytest.mark.parametrize("pose", POSES)
def test_joints_present_finite_and_inside(pose):
    for app in APPS[:4]:
        person = build_person(app, pose)
        assert set(REQUIRED_JOINTS) <= set(person.joints)
        v = _all_vertices(person)
        lo, hi = v.min(axis=0) - 1e-6, v.max(axis=0) + 1e-6
        for name, p in person.joints.items():
            p = np.asarray(p)
            assert p.shape == (3,) and p.dtype == np.float64 and np.all(np.isfinite(p)), name
            assert np.all(p >= lo) and np.all(p <= hi), name


def test_joint_ordering_standing():
    for app in APPS:
        j = build_person(app, Pose("stand")).joints
        z = {k: v[2] for k, v in j.items()}
        assert z["head_top"] > z["head"] > z["neck"] > z["pelvis"]
        for side in ("left", "right"):
            assert z["pelvis"] > z[side + "_knee"] > z[side + "_ankle"] > 0.0
            assert z[side + "_shoulder"] > z[side + "_elbow"] > z[side + "_wrist"]
            assert z[side + "_hip"] > z[side + "_knee"]
            assert j[side + "_toe"][0] > j[side + "_ankle"][0]  # feet point forward (+x)
        for part in ("shoulder", "elbow", "wrist", "hip", "knee", "ankle", "toe"):
            assert j["left_" + part][1] > j["right_" + part][1], part
        # ankles near the ground, head centre ~ 0.93 of the height
        assert 0.03 < z["left_ankle"] / app.height < 0.07
        assert 0.88 < z["head"] / app.height < 0.96
        # shoulders wider than hips (skeleton), both plausible
        sw = j["left_shoulder"][1] - j["right_shoulder"][1]
        assert 0.17 < sw / app.height < 0.25


def test_walk_phase_swaps_forward_foot():
    for app in APPS[:5]:
        j0 = build_person(app, Pose("walk", phase=0.0)).joints
        j5 = build_person(app, Pose("walk", phase=0.5)).joints
        assert j0["left_ankle"][0] - j0["right_ankle"][0] > 0.25 * app.height / 1.75
        assert j5["right_ankle"][0] - j5["left_ankle"][0] > 0.25 * app.height / 1.75
        # arms swing opposite to legs
        assert j0["right_wrist"][0] > j0["left_wrist"][0]
        assert j5["left_wrist"][0] > j5["right_wrist"][0]
        # stride 0 is (nearly) standing
        js = build_person(app, Pose("walk", phase=0.2, stride=0.0)).joints
        jst = build_person(app, Pose("stand")).joints
        for k in JOINT_NAMES:
            np.testing.assert_allclose(js[k], jst[k], atol=1e-9)


def test_walk_is_continuous_in_phase():
    app = APPS[0]
    prev = None
    for phase in np.linspace(0.0, 1.0, 41):
        j = build_person(app, Pose("walk", phase=float(phase))).joints
        cur = np.array([j[k] for k in JOINT_NAMES])
        if prev is not None:
            assert np.abs(cur - prev).max() < 0.12  # the swinging foot is fast
        prev = cur
    j0 = np.array([build_person(app, Pose("walk", phase=0.0)).joints[k] for k in JOINT_NAMES])
    np.testing.assert_allclose(prev, j0, atol=1e-9)


def test_arms_raised():
    app = Appearance(height=1.8)
    stand = build_person(app, Pose("stand")).joints
    both = build_person(app, Pose("arms_raised")).joints
    left = build_person(app, Pose("arms_raised", arms="left")).joints
    assert both["left_wrist"][2] > both["head_top"][2]
    assert both["right_wrist"][2] > both["head_top"][2]
    assert left["left_wrist"][2] > left["head_top"][2]
    assert left["right_wrist"][2] < left["right_elbow"][2] < left["right_shoulder"][2]
    half = build_person(app, Pose("arms_raised", arm_raise=0.5)).joints
    assert stand["left_wrist"][2] < half["left_wrist"][2] < both["left_wrist"][2]


def test_limbs_keep_their_length():
    app = APPS[1]
    for pose in POSES:
        j = build_person(app, pose).joints
        ref = build_person(app, Pose("stand")).joints
        for a, b in (("left_shoulder", "left_elbow"), ("right_elbow", "right_wrist"), ("left_hip", "left_knee"),
                     ("right_knee", "right_ankle"), ("left_ankle", "left_toe")):
            assert math.isclose(np.linalg.norm(j[a] - j[b]), np.linalg.norm(ref[a] - ref[b]), rel_tol=1e-9)


def test_person_to_world():
    app = APPS[2]
    local = build_person(app, Pose("walk", phase=0.3))
    heading = 0.7
    world = person_to_world(local, (3.0, -2.0), heading)
    c, s = math.cos(heading), math.sin(heading)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    for name, p in local.joints.items():
        np.testing.assert_allclose(world.joints[name], rot @ p + np.array([3.0, -2.0, 0.0]), atol=1e-12)
    for a, b in zip(local.parts, world.parts):
        np.testing.assert_allclose(np.asarray(b.mesh.vertices), np.asarray(a.mesh.vertices) @ rot.T + [3.0, -2.0, 0.0])
        np.testing.assert_array_equal(np.asarray(a.mesh.faces), np.asarray(b.mesh.faces))
        np.testing.assert_array_equal(vertex_colors(a.mesh), vertex_colors(b.mesh))
        assert (a.semantic, a.material) == (b.semantic, b.material)
    # heading 0 faces +x: the toes are in front of the ankles; heading pi/2 faces +y
    w90 = person_to_world(build_person(app, Pose("stand")), (0.0, 0.0), math.pi / 2)
    assert w90.joints["left_toe"][1] > w90.joints["left_ankle"][1]
    assert w90.joints["left_hip"][0] < w90.joints["right_hip"][0]
    # the input is unchanged
    np.testing.assert_allclose(local.joints["pelvis"], build_person(app, Pose("walk", phase=0.3)).joints["pelvis"])
    # footprint stays valid in world coordinates around the new position
    v = _all_vertices(world)
    d = np.hypot(v[:, 0] - 3.0, v[:, 1] + 2.0)
    assert d.max() <= world.footprint_radius + 1e-9


@pytest.mark.parametrize("pose", POSES)
def test_footprint_radius_bounds_vertices(pose):
    for app in APPS[:6]:
        person = build_person(app, pose)
        v = _all_vertices(person)
        r = np.hypot(v[:, 0], v[:, 1])
        assert r.max() <= person.footprint_radius + 1e-12
        assert r.max() >= person.footprint_radius - 1e-12
        assert 0.15 < person.footprint_radius < 0.55 * app.height  # an arm held out sideways reaches far


def test_round_trips():
    for app in APPS:
        d = app.to_dict()
        d2 = json.loads(json.dumps(d))
        assert Appearance.from_dict(d2) == app
        assert isinstance(d["skin"], list) and isinstance(d["accessories"], list)
    rng = np.random.default_rng(1)
    for _ in range(20):
        pose = sample_pose(rng)
        assert Pose.from_dict(json.loads(json.dumps(pose.to_dict()))) == pose
    with pytest.raises(KeyError):
        Appearance.from_dict({**APPS[0].to_dict(), "wings": 2})
    with pytest.raises(ValueError):
        Appearance(hair_style="mohawk")
    with pytest.raises(ValueError):
        Pose("dance")


def test_sampling_deterministic_and_plausible():
    a1 = [sample_appearance(np.random.default_rng(42)) for _ in range(2)]
    assert a1[0] == a1[1]
    rng = np.random.default_rng(0)
    apps = [sample_appearance(rng) for _ in range(600)]
    heights = np.array([a.height for a in apps])
    assert heights.min() >= 1.5 and heights.max() <= 2.0
    assert 1.62 < heights.mean() < 1.78 and heights.std() > 0.06
    frac = {acc: np.mean([acc in a.accessories for a in apps]) for acc in ("cap", "backpack", "bag")}
    assert 0.09 < frac["cap"] < 0.21 and 0.18 < frac["backpack"] < 0.32 and 0.09 < frac["bag"] < 0.21
    for field in ("hair_style", "top_pattern", "sleeves", "bottom_style"):
        assert len({getattr(a, field) for a in apps}) >= 2
    lum = np.array([np.mean(a.skin) for a in apps])
    assert lum.min() < 0.35 and lum.max() > 0.8  # light to dark skin tones
    poses = [sample_pose(rng) for _ in range(1000)]
    kinds = {k: np.mean([p.kind == k for p in poses]) for k in ("stand", "walk", "arms_raised")}
    assert 0.48 < kinds["stand"] < 0.62 and 0.28 < kinds["walk"] < 0.42 and 0.05 < kinds["arms_raised"] < 0.15
    p1 = [sample_pose(np.random.default_rng(5)) for _ in range(2)]
    assert p1[0] == p1[1]


def test_deterministic_build():
    app = APPS[4]
    a = build_person(app, Pose("walk", phase=0.37, stride=0.8))
    b = build_person(app, Pose("walk", phase=0.37, stride=0.8))
    for pa, pb in zip(a.parts, b.parts):
        np.testing.assert_array_equal(np.asarray(pa.mesh.vertices), np.asarray(pb.mesh.vertices))


def test_build_interpolation_matches_direct_loft():
    """Templates interpolate linearly in build; direct lofting at that build agrees closely."""
    app = Appearance(build=0.37, height=1.75, accessories=("cap", "backpack", "bag"), hair_style="long")
    rig = make_rig(app)
    tpl = _template(_Style.of(app))
    assert rig.n_vertices == tpl.sizes
    comps = []
    for st, comp in ((_Style("bald", app.top_pattern, app.sleeves, app.bottom_style, ()), "body"),
                     (_Style("long", "plain", "short", "trousers", ()), "hair"),
                     (_Style("bald", "plain", "short", "trousers", ("cap",)), "cap"),
                     (_Style("bald", "plain", "short", "trousers", ("backpack",)), "backpack"),
                     (_Style("bald", "plain", "short", "trousers", ("bag",)), "bag")):
        local, _, _, sizes, _ = _Builder(st, 0.37, comp).assemble()
        comps.append((local, sizes))
    direct = []
    for m in range(len(PART_MATERIALS)):
        for local, sizes in comps:
            start = sum(sizes[:m])
            direct.append(local[start:start + sizes[m]])
    direct = np.concatenate(direct) * rig.s
    assert direct.shape == rig._local.shape
    err = np.linalg.norm(direct - rig._local, axis=1)
    assert err.max() < 8e-3  # straps lie on a ray-cast surface: nearly, not exactly, linear
    assert np.median(err) < 1e-9


def test_parts_do_not_explode():
    """All vertices stay close to the skeleton: no absurd deformation in any pose."""
    for app in APPS[:6]:
        for pose in POSES:
            person = build_person(app, pose)
            v = _all_vertices(person)
            assert v[:, 2].max() < app.height * 1.35
            assert np.hypot(v[:, 0], v[:, 1]).max() < 0.55 * app.height
            ext = v.max(axis=0) - v.min(axis=0)
            assert ext[1] > 0.25 and ext[0] > 0.15
