"""Per-person annotations without a renderer: joint flags and amodal boxes on hand-made passes."""

import numpy as np
import pytest

from synthgen.core.camera import Camera, pixel_index, project, to_camera
from synthgen.render.annotate import JOINT_DEPTH_TOLERANCE, amodal_boxes, joint_annotations


def _reference_joints(joints, person_id, K, T, instance, depth, self_tolerance=None):
    """The rules of :func:`joint_annotations`, one joint at a time."""
    j3, j2 = {}, {}
    h, w = instance.shape
    for name, p in joints.items():
        (u, v), z = (a[0] for a in project(np.asarray(p, float)[None], K, T))
        j3[name] = [round(float(c), 5) for c in p]
        col, row = pixel_index([u, v]) if np.isfinite([u, v]).all() else (-1, -1)
        if z <= 0 or not (0 <= col < w and 0 <= row < h):
            flag = "outside"
        elif self_tolerance is not None and instance[row, col] == person_id:
            flag = "visible" if depth[row, col] >= z - self_tolerance else "self_occluded"
        elif instance[row, col] == person_id and depth[row, col] >= z - JOINT_DEPTH_TOLERANCE:
            flag = "visible"
        else:
            flag = "occluded"
        j2[name] = [float(u), float(v), flag]
    return j3, j2


@pytest.mark.parametrize("self_tolerance", [None, 0.15])
def test_joint_flags_follow_the_rules_joint_by_joint(self_tolerance):
    cam = Camera(40, 30, 60.0, np.array([0.0, 0.0, 1.5]), yaw_deg=0.0, pitch_deg=10.0)
    K, T = cam.K, cam.world_to_camera
    rng = np.random.default_rng(2)
    instance = rng.choice(np.array([0, 3, 7], np.uint16), size=(30, 40), p=[0.3, 0.5, 0.2])
    depth = rng.uniform(2.0, 9.0, (30, 40)).astype(np.float32)
    depth[:4] = np.inf
    # joints in front (in and out of the image) and behind the camera
    pts = np.column_stack([rng.uniform(-3.0, 10.0, 300), rng.uniform(-6, 6, 300), rng.uniform(-2, 4, 300)])
    joints = {f"j{i}": p for i, p in enumerate(pts)}
    [got] = joint_annotations([joints], [3], K, T, instance, depth, self_tolerances=[self_tolerance])
    assert got == _reference_joints(joints, 3, K, T, instance, depth, self_tolerance)
    flags = {v[2] for v in got[1].values()}
    assert {"outside", "occluded", "visible"} <= flags
    assert ("self_occluded" in flags) == (self_tolerance is not None)
    assert joint_annotations([{}], [3], K, T, instance, depth) == [({}, {})]


def test_joints_of_several_people_at_once_are_each_persons_own():
    cam = Camera(40, 30, 60.0, np.array([0.0, 0.0, 1.5]), yaw_deg=0.0, pitch_deg=10.0)
    K, T = cam.K, cam.world_to_camera
    rng = np.random.default_rng(3)
    instance = rng.choice(np.array([0, 3, 7], np.uint16), size=(30, 40), p=[0.3, 0.4, 0.3])
    depth = rng.uniform(2.0, 9.0, (30, 40)).astype(np.float32)
    people = [{f"j{i}": p for i, p in enumerate(rng.uniform([1, -3, 0], [8, 3, 2], (n, 3)))} for n in (40, 0, 25)]
    ids, tolerances = [3, 5, 7], [0.15, None, None]
    got = joint_annotations(people, ids, K, T, instance, depth, self_tolerances=tolerances)
    assert got == [_reference_joints(j, i, K, T, instance, depth, t) for j, i, t in zip(people, ids, tolerances)]


def test_amodal_box_is_the_extent_of_the_projected_vertices_in_front():
    cam = Camera(40, 30, 60.0, np.array([0.0, 0.0, 1.5]), yaw_deg=0.0, pitch_deg=0.0)
    K, T = cam.K, cam.world_to_camera
    rng = np.random.default_rng(4)
    verts = np.column_stack([rng.uniform(4, 6, 50), rng.uniform(-0.5, 0.5, 50), rng.uniform(0, 1.8, 50)])
    uv = project(verts, K, T)[0]
    [box] = amodal_boxes([to_camera(verts, T)], K, (30, 40))
    assert box == [max(int(np.ceil(uv[:, 0].min())), 0), max(int(np.ceil(uv[:, 1].min())), 0),
                   min(int(np.floor(uv[:, 0].max())) + 1, 40), min(int(np.floor(uv[:, 1].max())) + 1, 30)]
    behind = verts.copy()
    behind[:, 0] *= -1
    assert amodal_boxes([to_camera(behind, T)], K, (30, 40)) == [None]
    # vertices behind are left out, and each mesh gets its own box
    both = to_camera(np.vstack([verts, behind]), T)
    assert amodal_boxes([both, to_camera(behind, T), both], K, (30, 40)) == [box, None, box]
