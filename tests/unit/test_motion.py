"""Walking crowds: the simulated tracks obey the sequence contract (no rendering)."""

from __future__ import annotations

import numpy as np
import pytest

from synthgen.scene.presets import load_preset
from synthgen.scene.sampling import sample_scene

FPS = 10.0


@pytest.fixture(scope="module")
def scene():
    return sample_scene(load_preset("festival_entrance"), seed=5, crowd=50, hours=(12, 12), width=160,
                        height=120, frames=30, fps=FPS)


def _positions(scene):
    return np.array([[s.position for s in states] for states in scene.frames])   # (F, N, 2)


def test_ids_and_people_are_stable(scene):
    assert len(scene.frames) == 30
    assert all(len(states) == 50 for states in scene.frames)
    assert [p.id for p in scene.people] == list(range(1, 51))


def test_speed_limit(scene):
    pos = _positions(scene)
    step = np.linalg.norm(np.diff(pos, axis=0), axis=2)
    assert step.max() <= 2.5 / FPS + 1e-9
    assert step.max() > 0.05, "somebody walks"


def test_no_two_people_closer_than_30cm(scene):
    pos = _positions(scene)
    for frame in pos:
        d = np.linalg.norm(frame[:, None] - frame[None], axis=2)
        d[np.diag_indices(len(frame))] = np.inf
        assert d.min() >= 0.3


def test_walkers_face_their_velocity_and_gait_follows_distance(scene):
    moving = 0
    for f in range(5, 30):
        for state in scene.frames[f]:
            speed = np.linalg.norm(state.velocity)
            if speed > 0.5:
                moving += 1
                facing = np.array([np.cos(state.heading), np.sin(state.heading)])
                assert facing @ (state.velocity / speed) > 0.5
                assert state.pose.kind == "walk"
    assert moving > 10


def test_some_people_stand_and_queue(scene):
    groups = {p.group for p in scene.people}
    assert {"queue", "cluster", "sparse"} <= groups
    pos = _positions(scene)
    still = np.linalg.norm(pos[-1] - pos[0], axis=1) < 0.05
    assert still.sum() >= 5


def test_deterministic(scene):
    again = sample_scene(load_preset("festival_entrance"), seed=5, crowd=50, hours=(12, 12), width=160,
                         height=120, frames=30, fps=FPS)
    np.testing.assert_array_equal(_positions(scene), _positions(again))
