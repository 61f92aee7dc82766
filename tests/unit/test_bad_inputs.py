"""The last bad inputs that used to crash (issue 26): each gives exit 2, one line, nothing written.

Non-finite numbers, derived totals, preset sizes, a non-UTF-8 manifest, ``--out`` on or under a
file for every subcommand, preview frame rates; and the smaller faults: exports staged and
renamed, an empty dataset that verifies, the help's default, repair under the writer lock, the
anny cache's real cause.  No Blender: bad input is refused before any backend is made.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from synthgen.cli import build_parser, main
from synthgen.dataset import format as fmt
from synthgen.dataset.lock import DatasetLock
from synthgen.dataset.verify import repair, verify_dataset
from synthgen.render.config import RenderConfig
from synthgen.testing import write_fake_dataset

REPO = Path(__file__).resolve().parents[2]


def run(capsys, *args):
    code = main([str(a) for a in args])
    captured = capsys.readouterr()
    return code, captured.err.strip().splitlines(), captured.out


@pytest.fixture
def dataset(tmp_path):
    return write_fake_dataset(tmp_path / "ds", sequences=1, frames=3, width=32, height=24, people=2)


@pytest.mark.parametrize("args,needle", [
    (["--fps", "inf"], "--fps inf"),
    (["--fps", "nan"], "--fps nan"),
    (["--fps", "0"], "--fps"),
    (["--roi-max-depth", "inf"], "--roi-max-depth inf"),
    (["--roi-max-depth", "-1"], "--roi-max-depth"),
    (["--latitude", "nan"], "--latitude"),
    (["--samples", "100000000"], "--samples"),
    (["--seed", str(2**64)], "--seed"),
    (["--seed", "1" + "0" * 400], "(401 digits)"),
    (["--sequences", "100000", "--frames", "100000"], "--sequences 100000 x --frames 100000"),
    (["--sequences", "1000", "--frames", "2000"], "frames per dataset"),
    (["--crowd", "5000", "--frames", "1000"], "person-frames"),
    (["--frames", "20000"], "the preset's crowd 200 x --frames 20000"),
    (["--sequences", "100000", "--frames", "10", "--resolution", "4096x4096"], "pixels"),
])
def test_numbers_and_totals_refused_before_writing(tmp_path, capsys, args, needle):
    out = tmp_path / "out"
    code, err, _ = run(capsys, "render", "--out", out, "--people", "primitive", *args)
    assert code == 2 and len(err) == 1 and needle in err[0], err
    assert not out.exists()


@pytest.mark.parametrize("size,needle", [
    ("[-130.0, 130.0]", "ground.size must lie within"),
    ("[1e30, 1e30]", "ground.size must lie within"),
    ("[nan, 10.0]", "ground.size must be [x, y] numbers"),
])
def test_preset_ground_size(tmp_path, capsys, size, needle):
    text = (REPO / "scenes" / "festival_entrance.toml").read_text()
    assert "size = [160.0, 160.0]" in text
    preset = tmp_path / "p.toml"
    preset.write_text(text.replace("size = [160.0, 160.0]", f"size = {size}", 1))
    out = tmp_path / "out"
    code, err, _ = run(capsys, "render", "--out", out, "--scene", preset, "--people", "primitive")
    assert code == 2 and len(err) == 1 and needle in err[0], err
    assert not out.exists()


def test_preset_coordinates_are_bounded(tmp_path, capsys):
    text = (REPO / "scenes" / "plaza.toml").read_text()
    preset = tmp_path / "p.toml"
    preset.write_text(text + "\n[[goals]]\nkind = \"exit\"\nposition = [1e12, 0.0]\n")
    code, err, _ = run(capsys, "render", "--out", tmp_path / "out", "--scene", preset)
    assert code == 2 and len(err) == 1 and "position must lie within" in err[0], err


def _corrupt_manifest(root: Path) -> None:
    lines = (root / fmt.MANIFEST_FILE).read_bytes().splitlines(keepends=True)
    lines[1] = lines[1][:12] + b"\xff\xfe" + lines[1][14:]     # frame 1's line: not UTF-8
    (root / fmt.MANIFEST_FILE).write_bytes(b"".join(lines))


def test_non_utf8_manifest_is_a_corrupt_line_and_repair_relists_the_frame(dataset, tmp_path, capsys):
    _corrupt_manifest(dataset)
    assert [e["frame"] for e in fmt.read_manifest(dataset)] == [0, 2]
    report = verify_dataset(dataset, workers=1)
    assert not report.ok
    assert [p.message for p in report.problems] == ["line 2 is not UTF-8 text"]
    code, err, out = run(capsys, "inspect", dataset, "--out", tmp_path / "inspect", "--quiet")
    assert code == 0, err
    code, err, out = run(capsys, "export", "mot", dataset, "--out", tmp_path / "mot", "--quiet")
    assert code == 0, err
    code, err, out = run(capsys, "verify", dataset, "--repair", "--quiet")
    assert code == 1 and "with 1 complete frames it had lost" in out, out
    assert sorted(e["frame"] for e in fmt.read_manifest(dataset)) == [0, 1, 2]
    assert verify_dataset(dataset, workers=1).ok


def test_repair_takes_the_writer_lock(dataset, capsys):
    _corrupt_manifest(dataset)
    before = (dataset / fmt.MANIFEST_FILE).read_bytes()
    with DatasetLock(dataset):   # as a live render holds it
        code, err, _ = run(capsys, "verify", dataset, "--repair", "--quiet")
    assert code == 2 and len(err) == 1 and "being written" in err[0], err
    assert (dataset / fmt.MANIFEST_FILE).read_bytes() == before
    assert repair(verify_dataset(dataset, workers=1)) == []   # free again: repaired


@pytest.mark.parametrize("command", [
    ["inspect", "{ds}", "--out", "{file}"],
    ["inspect", "{ds}", "--out", "{file}/below"],
    ["export", "coco", "{ds}", "--out", "{file}"],
    ["export", "kitti-depth", "{ds}", "--out", "{file}/below"],
    ["preview", "{ds}", "--out", "{file}/x.gif"],
    ["preview", "{ds}", "--out", "{ds}"],
])
def test_out_on_or_under_a_file(dataset, tmp_path, capsys, command):
    target = tmp_path / "file.txt"
    target.write_text("keep me")
    before = sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*"))
    code, err, _ = run(capsys, *[c.format(ds=dataset, file=target) for c in command])
    assert code == 2 and len(err) == 1 and "--out" in err[0], err
    assert sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*")) == before
    assert target.read_text() == "keep me"


@pytest.mark.parametrize("fps", ["0", "-1", "nan", "inf"])
def test_preview_fps(dataset, tmp_path, capsys, fps):
    out = tmp_path / "p.gif"
    code, err, _ = run(capsys, "preview", dataset, "--fps", fps, "--out", out)
    assert code == 2 and len(err) == 1 and "--fps" in err[0], err
    assert not out.exists()


def test_export_stopped_by_a_corrupt_frame_leaves_no_partial_out(dataset, tmp_path, capsys):
    fmt.pass_path(dataset, 0, 2, "rgb").unlink()
    out = tmp_path / "kitti"
    code, err, _ = run(capsys, "export", "mot", dataset, "--out", out, "--quiet")
    assert code == 2 and len(err) == 1, err
    assert not out.exists() and not list(tmp_path.glob(".kitti.*"))
    write_fake_dataset(dataset, sequences=1, frames=3, width=32, height=24, people=2)   # mended
    code, err, printed = run(capsys, "export", "mot", dataset, "--out", out, "--quiet")   # no --overwrite
    assert code == 0 and "exported 3 frames" in printed, err
    assert (out / "synthgen-0000" / "gt" / "gt.txt").exists()


def test_a_dataset_with_no_frames_yet_verifies_as_empty(tmp_path):
    from synthgen.render.pipeline import _write_header

    out = tmp_path / "ds"
    out.mkdir()
    _write_header(out, fmt.dataset_header(RenderConfig().to_dict(), 200.0))
    report = verify_dataset(out, workers=1)
    assert report.ok and report.frames_checked == 0, report.format()


def test_render_help_names_the_real_people_default(capsys):
    from synthgen.assets.bodies import DEFAULT_BODY_MODEL

    with pytest.raises(SystemExit):
        build_parser().parse_args(["render", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert f"default: {DEFAULT_BODY_MODEL} " in text and "primitive (rigid lofted parts, default)" not in text


def test_anny_cache_error_names_the_real_cause(tmp_path, monkeypatch):
    from synthgen.assets.bodies import anny_model
    from synthgen.errors import UsageError

    monkeypatch.setenv("ANNY_CACHE_DIR", str(tmp_path / "absent"))
    with pytest.raises(UsageError, match="cache is missing"):
        anny_model.check_cache()
    (tmp_path / "cache" / anny_model._CACHE_MARKER).mkdir(parents=True)   # not a readable file
    monkeypatch.setenv("ANNY_CACHE_DIR", str(tmp_path / "cache"))
    with pytest.raises(UsageError, match="cannot be read .*Is a directory"):
        anny_model.check_cache()

    def denied(*args, **kwargs):   # what a non-root user meets in an unreadable cache (root reads anything)
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(anny_model, "open", denied, raising=False)
    with pytest.raises(UsageError, match="Permission denied"):
        anny_model.check_cache()


def test_export_overwrite_replaces_only_what_it_writes(dataset, tmp_path, capsys):
    out = tmp_path / "mot"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    code, err, _ = run(capsys, "export", "mot", dataset, "--out", out, "--quiet")
    assert code == 2 and "not empty" in err[0], err
    for _ in range(2):
        code, err, printed = run(capsys, "export", "mot", dataset, "--out", out, "--overwrite", "--quiet")
        assert code == 0 and f"-> {out}" in printed, err
    assert (out / "notes.txt").read_text() == "mine" and (out / "synthgen-0000" / "gt" / "gt.txt").exists()
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []   # no staging folder left
