"""``--views``: issue 22's Done command writes one sequence per view from its builds, and the
output is byte-identical for --workers 1 and 2 and after a kill -9 and --resume."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from synthgen import open_dataset
from synthgen.dataset import format as fmt
from synthgen.dataset.verify import verify_dataset
from synthgen.scene.views import near_duplicate
from synthgen.core.camera import Camera

ARGS = ["--views", "4", "--crowd", "30", "--sequences", "2", "--frames", "1", "--resolution", "160x120",
        "--quality", "draft", "--seed", "3", "--people", "primitive", "--quiet"]


def _render(out: Path, *extra: str) -> None:
    subprocess.run([sys.executable, "-m", "synthgen", "render", *ARGS, "--out", str(out), *extra], check=True,
                   stdout=subprocess.DEVNULL)


def _bytes(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.glob("sequences/**/*")) if p.is_file()}


@pytest.fixture(scope="module")
def dataset(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("views") / "ds"
    _render(out)
    return out


def test_views_of_builds(dataset):
    ds = open_dataset(dataset)
    assert ds.sequences == list(range(8)) and len(ds) == 8
    metas = {f.sequence: f.meta for f in ds.frames()}
    assert {s: (m["build"], m["view"]) for s, m in metas.items()} == {s: (s // 4, s % 4) for s in range(8)}
    for build in range(2):
        cams = [Camera.from_dict(metas[4 * build + v]["camera"]) for v in range(4)]
        for i in range(4):
            for j in range(i):
                assert not near_duplicate(cams[i], cams[j]), (build, i, j)
        assert len({metas[4 * build + v]["time_of_day"] for v in range(4)}) == 1
    assert verify_dataset(dataset, workers=1, progress=False).ok


def test_two_workers_give_the_same_bytes(dataset, tmp_path):
    two = tmp_path / "two"
    _render(two, "--workers", "2")
    assert _bytes(two) == _bytes(dataset)


def test_kill_9_then_resume_gives_the_same_bytes(dataset, tmp_path):
    out = tmp_path / "killed"
    proc = subprocess.Popen([sys.executable, "-m", "synthgen", "render", *ARGS, "--out", str(out)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    manifest = out / fmt.MANIFEST_FILE
    deadline = time.time() + 300
    while time.time() < deadline and proc.poll() is None:
        if manifest.exists() and len(manifest.read_text().splitlines()) >= 2:
            break
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert 0 < len(fmt.read_manifest(out)) < 8, "the kill landed mid-render"
    _render(out, "--resume")   # the build resumes at a later view: built with that view's camera
    got, want = _bytes(out), _bytes(dataset)
    assert sorted(got) == sorted(want)
    # labels, meta and scene.json are byte-identical; the Cycles RGB of a frame rendered first after
    # a rebuild may differ by one level in a few pixels, as it does without --views (a frame resumed
    # mid-sequence), which is why tests/blender/test_resume_and_workers.py compares labels only
    assert {k: v for k, v in got.items() if "/rgb/" not in k} == {k: v for k, v in want.items() if "/rgb/" not in k}
    for key in (k for k in want if "/rgb/" in k):
        a, b = (fmt.read_png(root / key, "uint8").astype(int) for root in (out, dataset))
        assert np.abs(a - b).max() <= 1, key


def test_the_normal_pass_follows_each_views_camera(tmp_path):
    """Later views only move the camera: the normal pass (world normals rotated into the camera)
    must use the view's own rotation, so the ground's normal is the view's ``up`` everywhere."""
    out = tmp_path / "normals"
    subprocess.run([sys.executable, "-m", "synthgen", "render", "--views", "2", "--crowd", "5", "--sequences", "1",
                    "--frames", "1", "--resolution", "80x60", "--quality", "draft", "--seed", "3",
                    "--people", "primitive", "--passes", "normal", "--quiet", "--out", str(out)],
                   check=True, stdout=subprocess.DEVNULL)
    ds = open_dataset(out)
    views = {}
    for frame in ds.frames():
        ground = frame.semantic == 1
        up = np.asarray(frame.world_to_camera)[:3, :3] @ np.array([0.0, 0.0, 1.0])
        angle = np.degrees(np.arccos(np.clip(frame.normal[ground] @ up, -1.0, 1.0)))
        views[frame.meta["view"]] = float(np.median(angle))
    assert sorted(views) == [0, 1]
    assert all(a < 0.5 for a in views.values()), views
