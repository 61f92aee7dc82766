"""``--quality`` and ``--device`` with real Cycles renders: labels never change, only RGB.

Tiny scenes (a few people, 48x36) so the ``final`` quality's 256 samples stay cheap.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from synthgen.backends import RenderSettings, get_backend
from synthgen.backends.cycles import available_devices
from synthgen.backends.devices import AUTO_ORDER, DEVICE_TYPES
from synthgen.backends.truth_process import GroundTruthProcess
from synthgen.cli import main
from synthgen.render.config import RenderConfig
from synthgen.render.pipeline import render_dataset
from synthgen.testing import box_person, ground, wall

BASE = dict(crowd=6, hours="day", sequences=1, frames=2, resolution=(48, 36), seed=11)
LABELS = ("depth", "instance", "semantic", "meta")


def _label_bytes(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.glob("sequences/*/*/*"))
            if p.parent.name in LABELS}


def _render(out: Path, **kw) -> Path:
    render_dataset(RenderConfig(out=str(out), **{**BASE, **kw}), progress=False)
    return out


def test_labels_are_byte_identical_for_draft_and_final(tmp_path):
    draft = _render(tmp_path / "draft", quality="draft", device="cpu")
    final = _render(tmp_path / "final", quality="final", device="cpu")
    a, b = _label_bytes(draft), _label_bytes(final)
    assert len(a) == 2 * len(LABELS) and a == b
    rgb = [(root / "sequences/0000/rgb/000000.png").read_bytes() for root in (draft, final)]
    assert rgb[0] != rgb[1]   # RGB is what the quality changes
    for root, quality, samples in ((draft, "draft", 1), (final, "final", 256)):
        config = json.loads((root / "dataset.json").read_text())["config"]
        assert (config["quality"], config["samples"], config["device"]) == (quality, samples, "cpu")


def test_auto_records_what_it_resolved_to_and_resume_matches(tmp_path, capsys):
    args = ["render", "--crowd", "4", "--resolution", "48x36", "--sequences", "1", "--frames", "2",
            "--quality", "draft", "--out", str(tmp_path / "ds")]
    assert main(args) == 0
    lines = [line for line in capsys.readouterr().err.splitlines() if "device: " in line]
    assert len(lines) == 1 and lines[0].startswith("synthgen render: device: ")
    config = json.loads((tmp_path / "ds" / "dataset.json").read_text())["config"]
    found = {d.type for d in available_devices()}
    expected = next((k for k in AUTO_ORDER if DEVICE_TYPES[k] in found), "cpu")
    assert config["device"] == expected and config["quality"] == "draft"
    assert main(args + ["--resume"]) == 0   # same command, same machine: same resolved config


def test_absent_gpu_kind_exits_2_before_writing(tmp_path, capsys):
    found = {d.type for d in available_devices()}
    absent = [k for k in AUTO_ORDER if DEVICE_TYPES[k] not in found]
    if not absent:
        pytest.skip("every GPU kind is present on this machine")
    out = tmp_path / "out"
    code = main(["render", "--device", absent[0], "--out", str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and f"--device {absent[0]}" in err[0], err
    assert not out.exists()


def _box_scene():
    from synthgen.core.camera import Camera
    from synthgen.scene.model import Environment
    from synthgen.testing import bare_scene

    camera = Camera(48, 36, 60.0, np.array([0.0, 0.0, 1.6]), yaw_deg=0.0, pitch_deg=8.0)
    people = [box_person(1, (6.0, -0.8, 0.9), (0.5, 0.4, 1.8)), box_person(2, (8.0, 0.9, 0.9), (0.5, 0.4, 1.8))]
    return bare_scene(camera), Environment([ground(), wall(20.0)], [], []), people


def test_cpu_ground_truth_process_gives_the_same_labels(tmp_path):
    """The child process a GPU device renders labels with, run here on the CPU."""
    scene, environment, people = _box_scene()
    settings = RenderSettings(48, 36, quality="draft")
    here = get_backend("cycles")(settings)
    here.build(scene, environment, people)
    expected = here.render_ground_truth(people)
    here.close()
    child = GroundTruthProcess(settings)
    try:
        child.build(scene, environment, people)
        child.submit(people)
        got = child.result()
    finally:
        child.close()
    for a, b in zip(expected[:3], got[:3]):
        assert a.dtype == b.dtype and np.array_equal(a, b)
    assert expected[3] == got[3] == {}
    assert set(np.unique(got[1])) == {0, 1, 2}


def test_labels_identical_across_devices(tmp_path):
    """Wherever Cycles finds a GPU: the same seed gives the same label bytes on it and on the CPU."""
    gpus = [d for d in available_devices() if d.type != "CPU"]
    if not gpus:
        pytest.skip("no GPU here (Cycles lists only the CPU): the cross-device label check needs one")
    kind = next(k for k in AUTO_ORDER if any(d.type == DEVICE_TYPES[k] for d in gpus))
    cpu = _render(tmp_path / "cpu", device="cpu", quality="draft")
    gpu = _render(tmp_path / "gpu", device=kind, quality="draft")
    assert _label_bytes(cpu) == _label_bytes(gpu)
