"""--passes normal,flow end to end: the warp check, zero flow where nothing moves, the same bytes
for the default passes, for any --workers and after kill -9 + --resume."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from synthgen.cli import main
from synthgen.dataset import format as fmt
from synthgen.dataset import open_dataset
from synthgen.dataset.verify import verify_dataset
from synthgen.render.config import RenderConfig
from synthgen.render.pipeline import render_dataset

pytest.importorskip("bpy", reason="renders with Cycles (pip install bpy==5.0.1)")

ISSUE = dict(crowd=40, sequences=1, frames=3, fps=10.0, resolution=(160, 120), samples=2, seed=7, people="primitive")
NEW = ("normal", "flow_fw", "flow_fw_valid", "flow_bw", "flow_bw_valid")


def _files(root: Path, folders) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.glob("sequences/*/*/*"))
            if p.parent.name in folders}


def _warp_errors(ds, t: int) -> np.ndarray:
    """Frame t+1's depth back-projected and moved back to frame t by the known poses (the static
    world: not at all; each person: its root's move, position and heading), projected with frame
    t's camera: ``pixel_{t+1} - pixel_t`` against the stored ``flow_fw`` of frame t."""
    a, b = ds.frames(0)[t], ds.frames(0)[t + 1]
    K, T = a.K, a.world_to_camera
    d1, i1 = b.depth, b.instance
    h, w = d1.shape
    v, u = np.mgrid[0:h, 0:w]
    hit = np.isfinite(d1).ravel()
    pix = np.stack([u.ravel(), v.ravel()], 1)[hit].astype(float)
    cam = np.hstack([pix, np.ones((len(pix), 1))]) @ np.linalg.inv(b.K).T * d1.ravel()[hit, None]
    world = (cam - T[:3, 3]) @ T[:3, :3]
    ids = i1.ravel()[hit]
    before = {p["id"]: p for p in a.meta["people"]}
    for p in b.meta["people"]:
        sel = ids == p["id"]
        turn = before[p["id"]]["heading"] - p["heading"]
        c, s = np.cos(turn), np.sin(turn)
        rz = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
        world[sel] = (world[sel] - p["position"]) @ rz.T + before[p["id"]]["position"]
    uvw = (world @ T[:3, :3].T + T[:3, 3]) @ K.T
    uv = uvw[:, :2] / uvw[:, 2:]
    src = np.floor(uv + 0.5).astype(int)
    inside = (src[:, 0] >= 0) & (src[:, 0] < w) & (src[:, 1] >= 0) & (src[:, 1] < h)
    src, uv, pix, ids = src[inside], uv[inside], pix[inside], ids[inside]
    keep = a.flow_fw_valid[src[:, 1], src[:, 0]] & (a.instance[src[:, 1], src[:, 0]] == ids)
    stored = a.flow_fw[src[keep, 1], src[keep, 0]]
    return np.linalg.norm(stored - (pix[keep] - uv[keep]), axis=1), ids[keep] > 0


def test_flow_and_normals_render_and_check(tmp_path):
    with_passes, plain = tmp_path / "passes", tmp_path / "plain"
    render_dataset(RenderConfig(out=str(with_passes), passes=("normal", "flow"), **ISSUE), progress=False)
    ds = open_dataset(with_passes)
    assert ds.header["config"]["passes"] == ["normal", "flow"]
    report = verify_dataset(with_passes, workers=1)
    assert report.ok, report.problems
    frames = ds.frames(0)
    assert len(frames) == 3
    for t, frame in enumerate(frames):
        for name in NEW:
            assert frame.path(name).is_file()
        assert frame.flow_fw.shape == (120, 160, 2) and frame.flow_fw.dtype == np.float32
        static = frame.instance == 0
        assert np.all(frame.flow_fw[static] == 0) and np.all(frame.flow_bw[static] == 0)   # a static camera
        assert frame.flow_fw_valid.any() == (t < 2) and frame.flow_bw_valid.any() == (t > 0)
        assert np.abs(frame.flow_fw[frame.instance > 0]).max() > 0.3 or t == 2   # people walk
    for t in range(2):
        err, people = _warp_errors(ds, t)
        assert np.median(err) <= 0.1 and people.sum() > 50 and np.median(err[people]) <= 0.1, \
            (np.median(err), np.median(err[people]))
    # any two frames: flow_between(i, i + 1) is the stored flow_fw, and (0, 2) the chained adjacent flows
    import synthgen

    flow, valid = synthgen.flow_between(ds, 0, 0, 1)
    assert np.abs(flow - frames[0].flow_fw).max() < 0.01 and np.mean(valid == frames[0].flow_fw_valid) > 0.999
    flow, valid = synthgen.flow_between(ds, 0, 0, 2)
    h, w = valid.shape
    v, u = np.mgrid[0:h, 0:w]
    q = np.clip(np.floor(np.stack([u, v], -1) + frames[0].flow_fw + 0.5).astype(int), 0, [w - 1, h - 1])
    chain = frames[0].flow_fw + frames[1].flow_fw[q[..., 1], q[..., 0]]
    both = valid & frames[0].flow_fw_valid & frames[1].flow_fw_valid[q[..., 1], q[..., 0]]
    err = np.linalg.norm(flow - chain, axis=-1)[both]
    moving = (frames[0].instance > 0)[both]
    assert moving.sum() > 20 and np.median(err[moving]) < 0.05 and np.all(err[~moving] == 0)
    out = tmp_path / "f.exr"
    assert main(["flow", str(with_passes), "--from", "0", "--to", "2", "--out", str(out)]) == 0
    np.testing.assert_array_equal(fmt.read_exr(out, ("u", "v")), flow)
    # the passes rendered without --passes are the same bytes
    render_dataset(RenderConfig(out=str(plain), **ISSUE), progress=False)
    old = ("rgb", "depth", "instance", "semantic", "sky", "roi", "meta")
    assert _files(with_passes, old) == _files(plain, old)
    assert not _files(plain, NEW) and "passes" not in open_dataset(plain).header["config"]


ARGS = ["--crowd", "6", "--hours", "day", "--sequences", "2", "--frames", "2", "--resolution", "48x36",
        "--samples", "1", "--seed", "4", "--passes", "flow,normal", "--people", "primitive", "--quiet"]


def _cli(*args):
    return [sys.executable, "-m", "synthgen", "render", *args]


def test_new_passes_identical_for_workers_and_after_kill_9_resume(tmp_path):
    reference, two, killed = tmp_path / "ref", tmp_path / "two", tmp_path / "killed"
    subprocess.run(_cli(*ARGS, "--out", str(reference)), check=True, stdout=subprocess.DEVNULL)
    subprocess.run(_cli(*ARGS, "--workers", "2", "--out", str(two)), check=True, stdout=subprocess.DEVNULL)
    want = _files(reference, NEW)
    assert len(want) == 2 * 2 * len(NEW)
    assert _files(two, NEW) == want
    proc = subprocess.Popen(_cli(*ARGS, "--out", str(killed)), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    manifest = killed / fmt.MANIFEST_FILE
    deadline = time.time() + 300
    while time.time() < deadline and proc.poll() is None:
        if manifest.exists() and len(manifest.read_text().splitlines()) >= 1:
            break
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert 0 < len(fmt.read_manifest(killed)) < 4, "the kill landed mid-render"
    subprocess.run(_cli(*ARGS, "--out", str(killed), "--resume"), check=True, stdout=subprocess.DEVNULL)
    assert _files(killed, NEW) == want


def test_ground_truth_process_renders_the_new_passes_alike():
    """The CPU label process a GPU device uses gets the motion and returns the same extra passes."""
    from synthgen.backends import RenderSettings, get_backend
    from synthgen.backends.truth_process import GroundTruthProcess
    from synthgen.core.camera import Camera
    from synthgen.scene.model import Environment
    from synthgen.testing import bare_scene, box_person, ground, wall

    camera = Camera(48, 36, 60.0, np.array([0.0, 0.0, 1.6]), yaw_deg=0.0, pitch_deg=8.0)
    people = [box_person(1, (6.0, -0.8, 0.9), (0.5, 0.4, 1.8))]
    motion = [(np.full(people[0].vertices.shape, 0.1), np.full(people[0].vertices.shape, -0.2))]
    settings = RenderSettings(48, 36, quality="draft", passes=frozenset({"normal", "motion"}))
    scene, environment = bare_scene(camera), Environment([ground(), wall(20.0)], [], [])
    here = get_backend("cycles")(settings)
    here.build(scene, environment, people)
    expected = here.render_ground_truth(people, motion)
    here.close()
    child = GroundTruthProcess(settings)
    try:
        child.build(scene, environment, people)
        child.submit(people, motion)
        got = child.result()
    finally:
        child.close()
    assert set(got[3]) == {"normal", "motion"}
    for name in ("normal", "motion"):
        np.testing.assert_array_equal(expected[3][name], got[3][name])
    box = got[1] == 1
    np.testing.assert_allclose(got[3]["motion"][box], np.tile([0.1] * 3 + [-0.2] * 3, (box.sum(), 1)), atol=1e-6)


def test_cctv_flow_refers_to_the_distorted_images(tmp_path):
    import synthgen

    out = tmp_path / "cctv"
    render_dataset(RenderConfig(out=str(out), camera="cctv", passes=("flow",), crowd=20, sequences=1, frames=2,
                                resolution=(96, 72), samples=1, seed=7, people="primitive"), progress=False)
    assert verify_dataset(out, workers=1).ok
    ds = open_dataset(out)
    first = ds.frames(0)[0]
    assert "dist" in first.meta and not first.path("normal").exists()
    flow, valid = synthgen.flow_between(ds, 0, 0, 1)   # rebuilds the lens from meta, projects through dist
    np.testing.assert_allclose(flow, first.flow_fw, atol=0.01)
    assert np.mean(valid == first.flow_fw_valid) > 0.999
    assert np.all(first.flow_fw[first.instance == 0] == 0)
