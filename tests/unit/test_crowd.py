"""Crowd placement: up to 1000 people on walkable ground, never interpenetrating."""

from __future__ import annotations

import numpy as np
import pytest

from synthgen.scene.crowd import MARGIN, FreeSpace, PlacementError, place_crowd
from synthgen.core.polygons import points_in_polygon
from synthgen.scene.presets import load_preset
from synthgen.scene.model import build_environment
from synthgen.scene.sampling import expand_preset


@pytest.fixture(scope="module")
def festival():
    preset = expand_preset(load_preset("festival_entrance"), np.random.default_rng(0))
    environment = build_environment(preset, 0)
    walkable = [np.asarray(w.polygon, dtype=float) for w in preset.walkable]
    return preset, walkable, environment.footprints


def test_thousand_people_fit_without_overlap(festival):
    preset, walkable, footprints = festival
    rng = np.random.default_rng(1)
    radii = rng.uniform(0.25, 0.42, 1000)
    free = FreeSpace(walkable, footprints, tuple(preset.ground.size))
    slots = place_crowd(radii, free, preset.goals, rng)
    xy = np.array([s.position for s in slots])
    d = np.linalg.norm(xy[:, None] - xy[None], axis=2)
    need = radii[:, None] + radii[None] + MARGIN
    np.fill_diagonal(d, np.inf)
    assert (d >= need - 1e-9).all()
    inside = np.zeros(len(xy), dtype=bool)
    for poly in walkable:
        inside |= points_in_polygon(xy, poly)
    assert inside.all(), "every centre on walkable ground"
    for poly in footprints:
        assert not points_in_polygon(xy, poly).any(), "nobody inside a prop"
    groups = {g: sum(s.group == g for s in slots) for g in ("queue", "cluster", "sparse")}
    assert all(n > 50 for n in groups.values()), groups


def test_queues_face_the_gate(festival):
    preset, walkable, footprints = festival
    rng = np.random.default_rng(2)
    free = FreeSpace(walkable, footprints, tuple(preset.ground.size))
    slots = place_crowd(np.full(200, 0.3), free, preset.goals, rng)
    gate = next(g for g in preset.goals if g.kind == "gate")
    queue = [s for s in slots if s.group == "queue"]
    assert len(queue) >= 20
    facing = [np.array([np.cos(s.heading), np.sin(s.heading)]) @ (np.asarray(gate.position) - s.position)
              / np.linalg.norm(np.asarray(gate.position) - s.position) for s in queue]
    assert np.median(facing) > 0.8


def test_too_many_people_is_a_clear_error(festival):
    preset, walkable, footprints = festival
    free = FreeSpace([walkable[0]], footprints, tuple(preset.ground.size))
    with pytest.raises(PlacementError, match="too small"):
        place_crowd(np.full(3000, 0.4), free, [], np.random.default_rng(0))
