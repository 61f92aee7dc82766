"""Raster ground truth agrees with Cycles on one festival_entrance scene (needs bpy)."""

from __future__ import annotations

import numpy as np
import pytest

from synthgen.backends import RenderSettings, get_backend
from synthgen.scene.presets import load_preset
from synthgen.scene.model import person_geometry
from synthgen.scene.sampling import sample_scene, sequence_seed

pytest.importorskip("bpy", reason="the agreement test renders with Cycles (pip install bpy==5.0.1)")

W, H = 320, 240
CROWD = 60
SEED = sequence_seed(0, 8)     # a camera that sees the crowd (11 people >= 100 px) and the sky (10%)


def edge_mask(instance: np.ndarray, depth: np.ndarray, rel: float = 0.05) -> np.ndarray:
    """Pixels with a 4-neighbour of another instance or a depth more than ``rel`` (relative) away."""
    edge = np.zeros(instance.shape, dtype=bool)
    d = np.where(np.isfinite(depth), depth, 1e12)
    for axis in (0, 1):
        a = [slice(None)] * 2
        b = [slice(None)] * 2
        a[axis], b[axis] = slice(1, None), slice(None, -1)
        a, b = tuple(a), tuple(b)
        jump = (instance[a] != instance[b]) | (np.abs(d[a] - d[b]) > rel * np.minimum(d[a], d[b]))
        edge[a] |= jump
        edge[b] |= jump
    return edge


def agreement(cycles, raster) -> dict:
    """The agreement numbers between two :class:`RenderResult` (``cycles`` is the reference)."""
    dc, dr = cycles.depth.astype(np.float64), raster.depth.astype(np.float64)
    both = np.isfinite(dc) & np.isfinite(dr)
    with np.errstate(invalid="ignore"):
        diff = np.abs(dc - dr)
    edges = edge_mask(cycles.instance, cycles.depth) | edge_mask(raster.instance, raster.depth)
    interior = np.isfinite(dc) & ~edges
    with np.errstate(invalid="ignore"):
        close = np.isfinite(dr) & (diff <= 0.01 * dc)
    ious = {}
    for pid in np.unique(cycles.instance):
        if pid == 0:
            continue
        a, b = cycles.instance == pid, raster.instance == pid
        if a.sum() >= 100:
            ious[int(pid)] = float((a & b).sum() / (a | b).sum())
    return {
        "median_abs_depth_m": float(np.median(diff[both])),
        "interior_within_1pct": float(close[interior].mean()),
        "interior_pixels": int(interior.sum()),
        "all_finite_within_1pct": float(close[np.isfinite(dc)].mean()),
        "sky_agreement": float((np.isinf(dc) == np.isinf(dr)).mean()),
        "semantic_agreement": float((cycles.semantic == raster.semantic).mean()),
        "instance_agreement": float((cycles.instance == raster.instance).mean()),
        "people_iou_min": min(ious.values()) if ious else float("nan"),
        "people_iou_median": float(np.median(list(ious.values()))) if ious else float("nan"),
        "people_over_100px": len(ious),
        "ious": ious,
    }


def render_pair(width=W, height=H, crowd=CROWD, seed=SEED):
    """The same scene rendered by Cycles (1 spp RGB) and by the raster backend."""
    scene = sample_scene(load_preset("festival_entrance"), seed=seed, crowd=crowd, hours=(11.0, 13.0),
                         width=width, height=height)
    environment = scene.geometry()
    people = [person_geometry(p, s) for p, s in zip(scene.people, scene.frames[0])]
    results = {}
    for name in ("cycles", "raster"):
        backend = get_backend(name)(RenderSettings(width, height, samples=1))
        try:
            backend.build(scene, environment, people)
            results[name] = backend.render(people)
        finally:
            backend.close()
    return scene, environment, people, results


@pytest.fixture(scope="module")
def pair():
    return render_pair()


def test_depth_agrees(pair):
    m = agreement(pair[3]["cycles"], pair[3]["raster"])
    print({k: v for k, v in m.items() if k != "ious"})
    assert m["median_abs_depth_m"] < 0.01, m
    assert m["interior_pixels"] > 0.5 * W * H
    assert m["interior_within_1pct"] >= 0.99, m


def test_instances_agree(pair):
    m = agreement(pair[3]["cycles"], pair[3]["raster"])
    assert m["people_over_100px"] >= 3, "the scene should show several large people"
    bad = {pid: iou for pid, iou in m["ious"].items() if iou < 0.98}
    assert not bad, f"people with instance IoU < 0.98: {bad}"


def test_sky_and_semantics_agree(pair):
    cycles, raster = pair[3]["cycles"], pair[3]["raster"]
    m = agreement(cycles, raster)
    assert np.isinf(cycles.depth).mean() > 0.005, "the camera sees the sky"
    assert m["sky_agreement"] >= 0.995, m
    assert m["semantic_agreement"] >= 0.98, m
    people = set(np.unique(raster.instance)) - {0}
    assert people <= {p.id for p in pair[2]}, "raster instance values are person ids only"


def test_cycles_plus_raster_backend(pair):
    scene, environment, people, results = pair
    backend = get_backend("cycles+raster")(RenderSettings(W, H, samples=1))
    try:
        backend.build(scene, environment, people)
        hybrid = backend.render(people)
    finally:
        backend.close()
    np.testing.assert_array_equal(hybrid.depth, results["raster"].depth)
    np.testing.assert_array_equal(hybrid.instance, results["raster"].instance)
    np.testing.assert_array_equal(hybrid.semantic, results["raster"].semantic)
    np.testing.assert_array_equal(hybrid.rgb, results["cycles"].rgb)   # Cycles RGB, fixed seed
