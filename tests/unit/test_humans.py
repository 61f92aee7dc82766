"""Tests for synthgen.assets.humans: public behaviour only (pure numpy + trimesh, fast)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from synthgen.assets.humans import (
    ACCESSORIES,
    BOTTOM_STYLES,
    HAIR_STYLES,
    JOINT_NAMES,
    PART_MATERIALS,
    POSE_KINDS,
    SLEEVES,
    TOP_PATTERNS,
    Appearance,
    Pose,
    build_person,
    make_rig,
    person_to_world,
    posed_vertices,
    sample_appearance,
    sample_pose,
)
from synthgen.core import labels
from synthgen.core.geometry import vertex_colors
from synthgen.errors import UsageError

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


def _part(person, material: str):
    return person.parts[PART_MATERIALS.index(material)]


def _rgb255(rgb) -> np.ndarray:
    return np.round(np.asarray(rgb) * 255.0).astype(np.uint8)


def _coloured(part, rgb) -> np.ndarray:
    """Vertices of ``part`` whose colour is ``rgb`` (floats in [0, 1])."""
    col = vertex_colors(part.mesh)[:, :3]
    return np.asarray(part.mesh.vertices)[np.all(col == _rgb255(rgb), axis=1)]


def _near(vertices: np.ndarray, point, radius: float) -> int:
    return int((np.linalg.norm(vertices - np.asarray(point), axis=1) < radius).sum())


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
# distinct colours per slot so that colours identify garments
COLOURED = dict(skin=(0.6, 0.4, 0.3), hair_color=(0.1, 0.9, 0.1), top_color=(0.9, 0.1, 0.1),
                top_pattern_color=(0.1, 0.1, 0.9), bottom_color=(0.9, 0.9, 0.1), shoe_color=(0.1, 0.9, 0.9),
                accessory_color=(0.9, 0.1, 0.9))


# ------------------------------------------------------------------------------------ format


def test_joint_names_order_and_home():
    assert JOINT_NAMES is labels.JOINT_NAMES
    assert JOINT_NAMES[: len(REQUIRED_JOINTS)] == REQUIRED_JOINTS
    assert len(set(JOINT_NAMES)) == len(JOINT_NAMES)
    # "self_occluded" (skinned --people anny bodies only) is appended so the others keep their place
    assert labels.JOINT_VISIBILITY == ("visible", "occluded", "outside", "self_occluded")


def test_option_constants():
    assert PART_MATERIALS == ("skin", "fabric", "matte")
    assert POSE_KINDS == ("stand", "walk", "arms_raised")
    assert "bald" in HAIR_STYLES and "stripes" in TOP_PATTERNS and SLEEVES == ("short", "long")
    assert set(BOTTOM_STYLES) == {"trousers", "shorts", "skirt"} and set(ACCESSORIES) == {"cap", "backpack", "bag"}


# ------------------------------------------------------------------------------------ topology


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


def test_topology_independent_of_height_and_build():
    base = dict(hair_style="long", accessories=("cap", "backpack", "bag"), top_pattern="checks")
    rigs = [make_rig(Appearance(height=h, build=b, **base)) for h, b in ((1.75, 0.0), (1.5, 0.37), (2.0, 1.0))]
    for rig in rigs[1:]:
        assert rig.n_vertices == rigs[0].n_vertices and rig.n_triangles == rigs[0].n_triangles
        for f0, f in zip(rigs[0].faces, rig.faces):
            np.testing.assert_array_equal(f0, f)


def test_rig_matches_build_person():
    app = APPS[3]
    rig = make_rig(app)
    for pose in POSES[::4]:
        person = build_person(app, pose)
        assert rig.n_vertices == [len(p.mesh.vertices) for p in person.parts]
        assert rig.n_triangles == sum(len(p.mesh.faces) for p in person.parts)
        for part, v, f, c in zip(person.parts, rig.pose_vertices(pose), rig.faces, rig.colors):
            np.testing.assert_array_equal(np.asarray(part.mesh.vertices), v)
            np.testing.assert_array_equal(np.asarray(part.mesh.faces), f)
            np.testing.assert_array_equal(vertex_colors(part.mesh), c)
        R, t = rig.bone_transforms(pose)
        assert R.shape[1:] == (3, 3) and t.shape == (R.shape[0], 3)
        np.testing.assert_allclose(R @ R.transpose(0, 2, 1), np.broadcast_to(np.eye(3), R.shape), atol=1e-12)
        # joints from the transforms equal the build's, up to the ground shift (a z translation)
        joints = rig.joints(R, t)
        shift = person.joints["pelvis"] - joints["pelvis"]
        assert abs(shift[0]) < 1e-12 and abs(shift[1]) < 1e-12
        for name in JOINT_NAMES:
            np.testing.assert_allclose(joints[name] + shift, person.joints[name], atol=1e-12)


def test_build_does_not_modify_shared_faces():
    app = APPS[0]
    person = build_person(app, Pose("stand"))
    np.asarray(person.parts[0].mesh.faces)[:] = 0
    again = build_person(app, Pose("stand"))
    assert np.asarray(again.parts[0].mesh.faces).max() > 0


@pytest.mark.parametrize("pose", [Pose("stand"), Pose("walk", phase=0.6), Pose("arms_raised", arms="left")])
def test_plain_lofts_are_closed_and_face_outward(pose):
    # without patterns no vertices are duplicated, so every lofted piece of these parts is closed
    app = Appearance(hair_style="bald", top_pattern="plain", sleeves="long", bottom_style="trousers")
    person = build_person(app, pose)
    total = 0.0
    for part in person.parts:
        assert part.mesh.is_watertight, part.material
        assert part.mesh.is_winding_consistent, part.material
        assert part.mesh.volume > 0, part.material  # positive: faces point outward
        total += part.mesh.volume
    assert 0.04 < total < 0.15  # m^3 for a 1.75 m person (overlapping pieces count twice)


def test_volume_grows_with_build_and_height():
    def volume(**kw):
        app = Appearance(hair_style="bald", sleeves="long", bottom_style="trousers", **kw)
        return sum(p.mesh.volume for p in build_person(app, Pose("stand")).parts)

    assert volume(build=0.0) < volume(build=0.5) < volume(build=1.0)
    np.testing.assert_allclose(volume(height=2.0, build=0.3) / volume(height=1.6, build=0.3), (2.0 / 1.6) ** 3, rtol=1e-9)


def test_height_scales_uniformly():
    base = dict(build=0.6, accessories=("backpack",), hair_style="ponytail")
    small, tall = (build_person(Appearance(height=h, **base), Pose("walk", phase=0.4)) for h in (1.6, 1.92))
    np.testing.assert_allclose(_all_vertices(tall), _all_vertices(small) * (1.92 / 1.6), atol=1e-12)
    for name in JOINT_NAMES:
        np.testing.assert_allclose(tall.joints[name], small.joints[name] * (1.92 / 1.6), atol=1e-12)


# ------------------------------------------------------------------------------------ colours


def test_triangle_budget_and_colours():
    for app in APPS:
        rig = make_rig(app)
        assert 1500 <= rig.n_triangles <= 4600
        person = build_person(app, Pose("stand"))
        for part in person.parts:
            col = vertex_colors(part.mesh)
            assert col.shape == (len(part.mesh.vertices), 4) and col.dtype == np.uint8
            assert np.all(col[:, 3] == 255)
            faces = np.asarray(part.mesh.faces)
            assert faces.dtype == np.int64 and faces.min() >= 0 and faces.max() < len(part.mesh.vertices)
            assert np.asarray(part.mesh.vertices).dtype == np.float64
    # skin colour is on the skin part, top colour on the fabric part
    app = Appearance(skin=(0.3, 0.2, 0.1), top_color=(1.0, 0.0, 0.0))
    person = build_person(app, Pose("stand"))
    skin = vertex_colors(person.parts[0].mesh)[:, :3]
    fabric = vertex_colors(person.parts[1].mesh)[:, :3]
    assert (np.all(skin == [76, 51, 26], axis=1)).mean() > 0.8
    assert np.any(np.all(fabric == [255, 0, 0], axis=1))


def test_colours_per_material():
    app = Appearance(hair_style="short", bottom_style="trousers", accessories=("cap",), **COLOURED)
    person = build_person(app, Pose("stand"))
    skin, fabric, matte = (_part(person, m) for m in PART_MATERIALS)
    assert len(_coloured(skin, app.skin)) > 0.8 * len(skin.mesh.vertices)
    assert len(_coloured(fabric, app.top_color)) + len(_coloured(fabric, app.bottom_color)) == len(fabric.mesh.vertices)
    for rgb in (app.hair_color, app.shoe_color, app.accessory_color):
        assert len(_coloured(matte, rgb)) > 20
    # shoes are at the feet, hair and cap on the head
    assert _coloured(matte, app.shoe_color)[:, 2].max() < 0.12
    assert _coloured(matte, app.hair_color)[:, 2].min() > person.joints["neck"][2] - 0.05
    # darker eyes and lips on the front of the face
    face = np.asarray(skin.mesh.vertices)[np.any(vertex_colors(skin.mesh)[:, :3] != _rgb255(app.skin), axis=1)]
    assert len(face) > 0
    assert np.all(face[:, 0] > person.joints["head"][0] + 0.05)
    assert np.all(np.abs(face[:, 2] - person.joints["head"][2]) < 0.12)


def test_no_hair_or_accessory_colour_without_them():
    app = Appearance(hair_style="bald", accessories=(), **COLOURED)
    matte = _part(build_person(app, Pose("stand")), "matte")
    assert len(_coloured(matte, app.hair_color)) == 0 and len(_coloured(matte, app.accessory_color)) == 0
    assert len(_coloured(matte, app.shoe_color)) == len(matte.mesh.vertices)


def test_patterns_use_two_colours():
    for pattern in ("stripes", "checks"):
        app = Appearance(top_pattern=pattern, top_color=(1.0, 0.0, 0.0), top_pattern_color=(0.0, 0.0, 1.0))
        fabric = vertex_colors(build_person(app, Pose("stand")).parts[1].mesh)[:, :3]
        red = np.all(fabric == [255, 0, 0], axis=1).sum()
        blue = np.all(fabric == [0, 0, 255], axis=1).sum()
        assert red > 50 and blue > 50
    plain = build_person(Appearance(top_pattern="plain", top_pattern_color=(0.0, 0.0, 1.0)), Pose("stand"))
    assert not np.any(np.all(vertex_colors(plain.parts[1].mesh)[:, :3] == [0, 0, 255], axis=1))


# ------------------------------------------------------------------------------------ garments


def test_sleeves():
    pose = Pose("arms_raised")  # arms away from the torso
    for sleeves in SLEEVES:
        person = build_person(Appearance(sleeves=sleeves, **COLOURED), pose)
        j = person.joints
        top = _coloured(_part(person, "fabric"), COLOURED["top_color"])
        for side in ("left", "right"):
            forearm = 0.5 * (j[side + "_elbow"] + j[side + "_wrist"])
            upper = 0.5 * (j[side + "_shoulder"] + j[side + "_elbow"])
            assert _near(top, upper, 0.08) > 0  # every top covers the upper arm
            assert (_near(top, forearm, 0.06) > 0) == (sleeves == "long")
            skin = np.asarray(_part(person, "skin").mesh.vertices)
            assert (_near(skin, forearm, 0.06) > 0) == (sleeves == "short")


def test_bottom_styles():
    for style in BOTTOM_STYLES:
        person = build_person(Appearance(bottom_style=style, **COLOURED), Pose("stand"))
        j = person.joints
        bottom = _coloured(_part(person, "fabric"), COLOURED["bottom_color"])
        skin = np.asarray(_part(person, "skin").mesh.vertices)
        assert _near(bottom, j["pelvis"], 0.2) > 0
        for side in ("left", "right"):
            assert (_near(bottom, j[side + "_knee"], 0.07) > 0) == (style == "trousers")
            assert (_near(skin, j[side + "_knee"], 0.07) > 0) == (style != "trousers")
        # a skirt hangs wide below the hips
        low = bottom[(bottom[:, 2] < j["left_knee"][2] + 0.15) & (bottom[:, 2] > j["left_knee"][2] + 0.08)]
        if style == "skirt":
            assert np.hypot(low[:, 0], low[:, 1]).max() > 0.17
        elif style == "shorts":
            assert len(low) == 0


def test_hair_styles():
    def hair(style):
        person = build_person(Appearance(hair_style=style, **COLOURED), Pose("stand"))
        return person, _coloured(_part(person, "matte"), COLOURED["hair_color"])

    short, v_short = hair("short")
    _, v_long = hair("long")
    _, v_tail = hair("ponytail")
    _, v_bald = hair("bald")
    j = short.joints
    assert len(v_bald) == 0
    assert v_short[:, 2].min() > j["head"][2] - 0.01  # short hair stays on the skull
    assert v_long[:, 2].min() < j["neck"][2] + 0.02  # long hair falls to the neck
    assert v_tail[:, 0].min() < v_short[:, 0].min() - 0.04  # the tail sticks out at the back
    # hair sits on the skull: the standing mesh top is the hair / head top
    assert abs(_all_vertices(short)[:, 2].max() - short.joints["head_top"][2]) < 0.005


def test_accessories():
    def build(acc):
        return build_person(Appearance(accessories=acc, **COLOURED), Pose("stand"))

    none = build(())
    body = _all_vertices(none)
    for acc in ACCESSORIES:
        person = build((acc,))
        j = person.joints
        v = _coloured(_part(person, "matte"), COLOURED["accessory_color"])
        assert len(v) > 20, acc
        if acc == "backpack":  # on the back, at chest height
            assert v[:, 0].min() < body[:, 0].min() - 0.05
            assert j["pelvis"][2] < np.median(v[:, 2]) < j["neck"][2]
        elif acc == "bag":  # a bag on the right hip, its strap over the left shoulder
            box = v[v[:, 2] < j["pelvis"][2] + 0.1]
            assert len(box) > 0 and np.median(box[:, 1]) < -0.05 and np.all(box[:, 0] > 0)
            assert np.any((v[:, 1] > 0) & (v[:, 2] > j["left_shoulder"][2] - 0.05))
        else:  # a cap on the head with a visor in front
            assert v[:, 2].min() > j["neck"][2]
            assert v[:, 0].max() > none.joints["head"][0] + 0.12
            assert j["head_top"][2] > none.joints["head_top"][2]


# ------------------------------------------------------------------------------------ geometry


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
        assert list(person.joints) == list(JOINT_NAMES)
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
            assert z[side + "_shoulder"] > z[side + "_elbow"] > z[side + "_wrist"] > z[side + "_hand"]
            assert z[side + "_hip"] > z[side + "_knee"]
            assert j[side + "_toe"][0] > j[side + "_ankle"][0] > j[side + "_heel"][0]  # feet point forward (+x)
        for part in ("shoulder", "elbow", "wrist", "hip", "knee", "ankle", "toe"):
            assert j["left_" + part][1] > j["right_" + part][1], part
        # ankles near the ground, head centre ~ 0.93 of the height
        assert 0.03 < z["left_ankle"] / app.height < 0.07
        assert 0.88 < z["head"] / app.height < 0.96
        # shoulders wider than hips (skeleton), both plausible
        sw = j["left_shoulder"][1] - j["right_shoulder"][1]
        hw = j["left_hip"][1] - j["right_hip"][1]
        assert 0.17 < sw / app.height < 0.25 and sw > hw


def test_wider_build_is_wider():
    widths = []
    for build in (0.0, 0.5, 1.0):
        person = build_person(Appearance(build=build, hair_style="bald"), Pose("stand"))
        j = person.joints
        widths.append((j["left_shoulder"][1] - j["right_shoulder"][1], person.footprint_radius))
    assert widths[0][0] < widths[1][0] < widths[2][0]
    assert widths[0][1] < widths[1][1] < widths[2][1]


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


def test_walk_is_continuous_and_periodic_in_phase():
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


def test_walk_mirror_symmetry():
    """Half a gait cycle later the body is the left-right mirror image (up to the joint names)."""
    app = Appearance(hair_style="bald")
    a = build_person(app, Pose("walk", phase=0.1)).joints
    b = build_person(app, Pose("walk", phase=0.6)).joints
    mirror = np.array([1.0, -1.0, 1.0])
    for name in JOINT_NAMES:
        other = name.replace("left", "@").replace("right", "left").replace("@", "right")
        np.testing.assert_allclose(a[name] * mirror, b[other], atol=1e-9)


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
    # legs stay as when standing
    for name in ("left_knee", "right_ankle", "pelvis"):
        np.testing.assert_allclose(both[name], stand[name], atol=1e-12)


def test_limbs_keep_their_length():
    app = APPS[1]
    ref = build_person(app, Pose("stand")).joints
    for pose in POSES:
        j = build_person(app, pose).joints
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


def test_deterministic_build():
    app = APPS[4]
    a = build_person(app, Pose("walk", phase=0.37, stride=0.8))
    b = build_person(app, Pose("walk", phase=0.37, stride=0.8))
    for pa, pb in zip(a.parts, b.parts):
        np.testing.assert_array_equal(np.asarray(pa.mesh.vertices), np.asarray(pb.mesh.vertices))


def test_build_is_smooth_in_build():
    """Vertices move continuously with the build: no topology or ordering jumps between builds."""
    app = dict(height=1.75, accessories=("cap", "backpack", "bag"), hair_style="long")
    verts = [_all_vertices(build_person(Appearance(build=b, **app), Pose("stand"))) for b in np.linspace(0, 1, 11)]
    steps = [np.linalg.norm(v1 - v0, axis=1).max() for v0, v1 in zip(verts, verts[1:])]
    assert max(steps) < 0.02


# ------------------------------------------------------------------------------------ values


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
    with pytest.raises(KeyError):
        Pose.from_dict({"kind": "stand", "speed": 1.0})


@pytest.mark.parametrize("bad", [
    lambda: Appearance(hair_style="mohawk"),
    lambda: Appearance(top_pattern="paisley"),
    lambda: Appearance(sleeves="none"),
    lambda: Appearance(bottom_style="kilt"),
    lambda: Appearance(accessories=("umbrella",)),
    lambda: Appearance(height=2.6),
    lambda: Appearance(skin=(0.5, 0.5)),
    lambda: Pose("dance"),
    lambda: Pose("arms_raised", arms="middle"),
])
def test_bad_values_raise_usage_error(bad):
    with pytest.raises(UsageError) as info:
        bad()
    assert isinstance(info.value, ValueError)  # callers catching ValueError keep working


def test_values_are_normalised():
    app = Appearance(build=1.7, skin=(1.4, -0.2, 0.5, 1.0), accessories=("bag", "cap", "bag"))
    assert app.build == 1.0 and app.skin == (1.0, 0.0, 0.5) and app.accessories == ("cap", "bag")
    pose = Pose("walk", phase=1.25, stride=3.0, arm_raise=-1.0)
    assert pose.phase == 0.25 and pose.stride == 1.0 and pose.arm_raise == 0.0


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
    # patterns stay visible: the second colour differs from the main one
    for a in apps:
        if a.top_pattern != "plain":
            assert np.abs(np.subtract(a.top_pattern_color, a.top_color)).sum() >= 0.3
    poses = [sample_pose(rng) for _ in range(1000)]
    kinds = {k: np.mean([p.kind == k for p in poses]) for k in ("stand", "walk", "arms_raised")}
    assert 0.48 < kinds["stand"] < 0.62 and 0.28 < kinds["walk"] < 0.42 and 0.05 < kinds["arms_raised"] < 0.15
    assert all(0.55 <= p.stride <= 1.0 for p in poses if p.kind == "walk")
    p1 = [sample_pose(np.random.default_rng(5)) for _ in range(2)]
    assert p1[0] == p1[1]
