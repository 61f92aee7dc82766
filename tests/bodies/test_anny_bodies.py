"""anny bodies: parameters round-trip, a walk without limbs through the torso, clothing, LOD."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import Delaunay

from synthgen.assets.humans import Pose, sample_appearance


@pytest.fixture(scope="module")
def crowd(anny_ready):
    from synthgen.assets.bodies.anny_crowd import AnnyCrowd

    rng = np.random.default_rng(3)
    bodies = anny_ready.sample_bodies(rng, 24)
    return AnnyCrowd(bodies, [sample_appearance(rng) for _ in bodies])


def test_rebuild_from_metadata_gives_the_same_vertices(crowd):
    from synthgen.assets.bodies.anny_crowd import AnnyCrowd

    i = 5
    body = dict(crowd.bodies[i])
    again = AnnyCrowd([body], [sample_appearance(np.random.default_rng(0))])
    pose = [Pose("walk", phase=0.3, stride=0.8)]
    a = crowd.pose([pose[0]] * crowd.n, np.zeros((crowd.n, 2)), np.zeros(crowd.n))[i][0]
    seeds_again = AnnyCrowd([body], [sample_appearance(np.random.default_rng(0))], seeds=[i])
    b = seeds_again.pose(pose, np.zeros((1, 2)), np.zeros(1))[0][0]
    assert np.allclose(a, b, atol=1e-5)
    assert again.heights[0] == pytest.approx(crowd.heights[i])


def test_population_spans_children_to_tall_adults(anny_ready):
    bodies = anny_ready.sample_bodies(np.random.default_rng(11), 60)
    heights, _ = anny_ready.measure(bodies)
    assert heights.min() < 1.3 and heights.max() > 1.85
    assert {b["gender"] > 0.5 for b in bodies} == {True, False}


def _torso_hull(crowd, i, verts):
    m = crowd.people[i]
    model = __import__("synthgen.assets.bodies.anny_model", fromlist=["_model"])._model(m.topology)
    labels = np.array(model.model.bone_labels, dtype=object)[model.dominant]
    torso = np.array([str(n).startswith("spine") for n in labels])
    arm = np.array([str(n).startswith(("lowerarm", "wrist", "finger", "metacarpal")) for n in labels])
    return Delaunay(verts[torso]), arm


@pytest.mark.parametrize("phase", [0.0, 0.25, 0.5, 0.75])
def test_walk_keeps_hands_and_forearms_outside_the_torso(crowd, phase):
    poses = [Pose("walk", phase=phase, stride=1.0)] * crowd.n
    posed = crowd.pose(poses, np.zeros((crowd.n, 2)), np.zeros(crowd.n))
    for i, (verts, joints) in enumerate(posed):
        hull, arm = _torso_hull(crowd, i, verts)
        inside = hull.find_simplex(verts[arm]) >= 0
        assert inside.mean() < 0.01, f"person {i} phase {phase}: {inside.mean():.1%} of forearm/hand in the torso"
        assert verts[:, 2].min() == pytest.approx(0.0, abs=1e-9)


def test_faces_heading_and_left_side(crowd):
    verts, joints = crowd.pose([Pose("stand")] * crowd.n, np.zeros((crowd.n, 2)), np.full(crowd.n, np.pi / 2))[0]
    assert joints["nose"][1] > joints["neck"][1]                 # heading +y: the nose points +y
    assert joints["left_shoulder"][0] < joints["right_shoulder"][0]   # facing +y, left is -x


def test_torso_and_pelvis_always_clothed(crowd, anny_ready):
    from synthgen.assets.bodies.anny_clothing import REGIONS, clothed_torso

    for p in crowd.people:
        model = anny_ready._model(p.topology)
        assert clothed_torso(p.region, model.dominant, list(model.model.bone_labels))
        assert (p.region == REGIONS.index("skin")).any()   # hands and face stay skin


def test_level_of_detail(anny_ready):
    assert anny_ready.select_topology(400) == "anny"
    assert anny_ready.select_topology(100) == "notoes_collapse10pc"
    assert anny_ready.select_topology(30) == "notoes_collapse5pc"
    assert anny_ready.select_topology(5) == "notoes_collapse3pc"


def test_clothing_masks_per_bone_equal_the_per_vertex_names(anny_ready):
    from synthgen.assets.bodies.anny_clothing import TORSO_PREFIXES, _bone_prefix_mask

    model = anny_ready._model("anny")
    labels = list(model.model.bone_labels)
    names = np.array(labels, dtype=object)[model.dominant]
    for prefixes in (TORSO_PREFIXES, ("upperarm01.L", "upperarm02.L"), ("foot.R", "toe"), ("head",), ("eye",)):
        expected = np.array([str(n).startswith(prefixes) for n in names])
        np.testing.assert_array_equal(_bone_prefix_mask(model.dominant, labels, prefixes), expected)


def test_one_full_mesh_pass_gives_the_same_rest_models_cached_or_not(anny_ready):
    from synthgen.assets.bodies.anny_crowd import AnnyCrowd

    rng = np.random.default_rng(8)
    bodies = anny_ready.sample_bodies(rng, 9)
    for i, b in enumerate(bodies):
        b["topology"] = anny_ready.TOPOLOGIES[0] if i % 3 else anny_ready.TOPOLOGIES[1]
    apps = [sample_appearance(np.random.default_rng(i)) for i in range(9)]
    anny_ready._MEASURED.clear()
    fresh = AnnyCrowd(bodies, apps)                       # measures and keeps the full-mesh group's rows
    assert anny_ready.measured(bodies)
    cached = AnnyCrowd(bodies, apps)                      # measurements from the cache, rest models rebuilt
    idx = fresh.groups[anny_ready.TOPOLOGIES[0]]
    with anny_ready.one_thread():   # as AnnyCrowd computes them: float sums differ across thread counts
        chunks = list(anny_ready._rest_chunks(anny_ready.TOPOLOGIES[0], [bodies[i] for i in idx]))
    for crowd in (fresh, cached):
        v, p = crowd._rest[anny_ready.TOPOLOGIES[0]]
        assert np.array_equal(v.numpy(), np.concatenate([c[0].numpy() for c in chunks]))
        assert np.array_equal(p.numpy(), np.concatenate([c[1].numpy() for c in chunks]))
    np.testing.assert_array_equal(fresh.heights, cached.heights)
    np.testing.assert_array_equal(fresh._kp_rest.numpy(), cached._kp_rest.numpy())
    for a, b in zip(fresh.people, cached.people):
        np.testing.assert_array_equal(a.colors, b.colors)
        np.testing.assert_array_equal(a.face_materials, b.face_materials)
