"""synthgen verify on fake datasets written with the format writers (no Blender)."""

import json

import numpy as np
import pytest

from synthgen.dataset import format as fmt
from synthgen.cli import main
from synthgen.testing import fake_frame_arrays, write_fake_dataset, write_frame
from synthgen.dataset.verify import mask_extents, repair, verify_dataset


@pytest.fixture
def dataset(tmp_path):
    """6 frames (2 sequences x 3) of 32x24, 2 visible people + 1 invisible each."""
    return write_fake_dataset(tmp_path / "ds", sequences=2, frames=3, width=32, height=24, people=2,
                              visible_fraction=True)


def keys_of(problems):
    return {p.frame_key for p in problems}


def manifest_keys(root):
    return [fmt.frame_key(e["sequence"], e["frame"]) for e in fmt.read_manifest(root)]


@pytest.mark.parametrize("workers", [1, 2])
def test_clean_dataset_passes(dataset, workers):
    report = verify_dataset(dataset, workers=workers)
    assert report.ok, report.format()
    assert report.frames_checked == 6 and not report.warnings and not report.bad_frames
    assert main(["verify", str(dataset), "--quiet", "--workers", str(workers)]) == 0


def test_three_broken_frames_are_named_and_repaired(dataset, capsys):
    truncated = fmt.pass_path(dataset, 0, 1, "depth")
    data = truncated.read_bytes()
    truncated.write_bytes(data[: len(data) // 2])
    fmt.pass_path(dataset, 1, 0, "semantic").unlink()
    nan_depth = fmt.read_pass(dataset, 1, 2, "depth")
    nan_depth[20, 5] = np.nan
    fmt.write_depth_exr(fmt.pass_path(dataset, 1, 2, "depth"), nan_depth)
    broken = {"0000/000001", "0001/000000", "0001/000002"}

    report = verify_dataset(dataset, workers=2)
    assert not report.ok
    assert keys_of(report.problems) == broken
    assert set(report.bad_frames) == broken
    by_key = {k: [p for p in report.problems if p.frame_key == k] for k in broken}
    assert any(p.path.endswith("depth/000001.exr") and "not a readable EXR" in p.message for p in by_key["0000/000001"])
    assert any(p.path.endswith("semantic/000000.png") and "missing" in p.message for p in by_key["0001/000000"])
    assert any("1 NaN pixels" in p.message for p in by_key["0001/000002"])

    assert main(["verify", str(dataset), "--repair", "--quiet", "--workers", "2"]) == 1
    out = capsys.readouterr().out
    for key in broken:
        assert key in out
    assert "FAILED" in out and "repaired" in out
    assert sorted(manifest_keys(dataset)) == ["0000/000000", "0000/000002", "0001/000001"]

    # after the repair the dataset verifies; the dropped frames whose meta is intact are "unlisted"
    again = verify_dataset(dataset, workers=1)
    assert again.ok and again.frames_checked == 3
    assert keys_of(again.warnings) == broken
    assert all("unlisted" in w.message for w in again.warnings)


def _edit_meta(root, seq, frame, edit):
    path = fmt.pass_path(root, seq, frame, "meta")
    meta = json.loads(path.read_text())
    edit(meta)
    fmt.write_json(path, meta)


@pytest.mark.parametrize("corrupt, expected", [
    (lambda m: m["people"][0].update(bbox=[0, 0, 1, 1]), "bbox differs from the mask extent"),
    (lambda m: m["people"][1].update(visible_pixels=3), "visible_pixels differs"),
    (lambda m: m["people"][2].update(bbox=[0, 0, 2, 2]), "bbox None iff absent"),
    (lambda m: m["people"].pop(0), "not people in the metadata"),
    (lambda m: m.update(width=31), "shape"),
    (lambda m: m["people"][0].update(visible_fraction=1.5), "visible_fraction outside"),
    (lambda m: m.update(dist=[-0.1, 0.0, 0.0]), "dist is not 5 finite numbers"),
    (lambda m: m.update(dist=[-0.1, 0.0, 0.0, "k3", 0.0]), "dist is not 5 finite numbers"),
    (lambda m: m.update(camera_effects="cctv"), "camera_effects is not an object"),
])
def test_metadata_violations(dataset, corrupt, expected):
    _edit_meta(dataset, 1, 1, corrupt)
    report = verify_dataset(dataset, workers=1)
    assert keys_of(report.problems) == {"0001/000001"}
    assert any(expected in p.message for p in report.problems), report.format()


def test_pass_violations(dataset):
    roi = fmt.read_pass(dataset, 0, 0, "roi")
    roi[0, 0] = 255                                     # a sky pixel marked as ROI
    fmt.write_png(fmt.pass_path(dataset, 0, 0, "roi"), roi)
    sem = fmt.read_pass(dataset, 0, 2, "semantic")
    inst = fmt.read_pass(dataset, 0, 2, "instance")
    sem[np.nonzero(inst)[0][0], np.nonzero(inst)[1][0]] = 1   # a person pixel labelled ground
    sem[-1, -1] = 77                                          # an unknown class
    fmt.write_png(fmt.pass_path(dataset, 0, 2, "semantic"), sem)
    sky = fmt.read_pass(dataset, 1, 1, "sky")
    fmt.write_png(fmt.pass_path(dataset, 1, 1, "sky"), np.dstack([sky] * 3))  # wrong shape
    report = verify_dataset(dataset, workers=1)
    assert keys_of(report.problems) == {"0000/000000", "0000/000002", "0001/000001"}
    text = report.format()
    assert "roi/000000.png: differs from finite depth <= roi_max_depth (200 m) at 1 pixels" in text
    assert "are not class 'person'" in text and "class ids [77] are not in the class map" in text
    assert "sky/000001.png: shape (24, 32, 3), expected (24, 32)" in text


def test_manifest_duplicates_torn_lines_and_unlisted(dataset):
    lines = (dataset / fmt.MANIFEST_FILE).read_text().splitlines()
    with open(dataset / fmt.MANIFEST_FILE, "a") as f:
        f.write(lines[0] + "\n" + '{"sequence": 1, "fra')
    depth, instance, semantic = fake_frame_arrays(32, 24, 1, 3)
    write_frame(dataset, 1, 3, depth, instance, semantic, manifest=False)   # on disk, not in the manifest
    report = verify_dataset(dataset, workers=1)
    assert not report.ok and report.bad_frames == []
    messages = [p.message for p in report.problems]
    assert any("duplicate manifest line 7 (first on line 1)" in m for m in messages)
    assert any("line 8 is not a valid manifest entry (a torn last line" in m for m in messages)
    assert [(w.frame_key, "unlisted" in w.message) for w in report.warnings] == [("0001/000003", True)]
    assert repair(report) == []
    assert len((dataset / fmt.MANIFEST_FILE).read_text().splitlines()) == 6
    assert verify_dataset(dataset, workers=1).ok


def test_mask_extents_are_exclusive():
    inst = np.zeros((5, 6), np.uint16)
    inst[1:3, 2:5] = 7
    inst[4, 0] = 2
    assert mask_extents(inst) == {7: ([2, 1, 5, 3], 6), 2: ([0, 4, 1, 5], 1)}
    assert mask_extents(np.zeros((2, 2), np.uint16)) == {}


def test_cli_errors(tmp_path, capsys):
    assert main(["verify", str(tmp_path / "nope"), "--quiet"]) == 2
    assert "not a directory" in capsys.readouterr().err
    assert main(["verify", str(tmp_path), "--quiet"]) == 2
    assert "dataset.json: missing" in capsys.readouterr().err
