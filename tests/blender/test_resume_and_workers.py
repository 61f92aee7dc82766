"""Scale: kill -9 in the middle of a render, resume, and parallel workers give the same bytes."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

from synthgen.dataset import format as fmt
from synthgen.render.config import RenderConfig
from synthgen.render.pipeline import render_dataset

ARGS = ["--crowd", "12", "--hours", "day", "--sequences", "3", "--frames", "2", "--resolution", "64x48",
        "--samples", "1", "--seed", "4", "--quiet"]


def _cli(*args):
    return [sys.executable, "-m", "synthgen", "render", *args]


def _ground_truth_bytes(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.glob("sequences/*/*/*"))
            if p.parent.name in ("depth", "instance", "semantic", "meta")}


def test_kill_9_then_resume_completes_without_duplicates(tmp_path):
    out = tmp_path / "ds"
    proc = subprocess.Popen(_cli(*ARGS, "--out", str(out)), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    manifest = out / fmt.MANIFEST_FILE
    deadline = time.time() + 300
    while time.time() < deadline:
        if manifest.exists() and len(manifest.read_text().splitlines()) >= 2:
            break
        if proc.poll() is not None:
            break
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    before = len(fmt.read_manifest(out))
    assert 0 < before < 6, "the kill landed mid-render"

    # a plain re-run without --resume/--overwrite of the same settings continues too; --resume is explicit
    subprocess.run(_cli(*ARGS, "--out", str(out), "--resume"), check=True, stdout=subprocess.DEVNULL)
    lines = manifest.read_text().splitlines()
    keys = [(json.loads(l)["sequence"], json.loads(l)["frame"]) for l in lines if l.strip()]
    assert sorted(set(keys)) == [(s, f) for s in range(3) for f in range(2)]
    assert len(keys) == len(set(keys)), "duplicate frames"
    assert not list(out.rglob(".*.tmp*"))
    for s, f in keys:
        for name in (*fmt.PASSES, "meta"):
            fmt.read_pass(out, s, f, name)     # every file decodes

    reference = tmp_path / "reference"
    subprocess.run(_cli(*ARGS, "--out", str(reference)), check=True, stdout=subprocess.DEVNULL)
    assert _ground_truth_bytes(out) == _ground_truth_bytes(reference)


def test_workers_give_byte_identical_output(tmp_path):
    base = dict(crowd=12, hours="day", sequences=4, frames=1, resolution=(64, 48), samples=1, seed=9)
    one = tmp_path / "one"
    four = tmp_path / "four"
    render_dataset(RenderConfig(out=str(one), **base), progress=False)
    render_dataset(RenderConfig(out=str(four), workers=4, **base), progress=False)
    assert _ground_truth_bytes(one) == _ground_truth_bytes(four)
    assert len(_ground_truth_bytes(one)) == 16
    assert sorted((e["sequence"], e["frame"]) for e in fmt.read_manifest(four)) == [(s, 0) for s in range(4)]
