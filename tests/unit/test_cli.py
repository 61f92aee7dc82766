"""Bad input: a one-line error, exit code 2, and nothing written."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from synthgen.dataset import format as fmt
from synthgen.cli import main


def run(capsys, *args):
    code = main(list(args))
    err = capsys.readouterr().err.strip().splitlines()
    return code, err


@pytest.mark.parametrize("args,needle", [
    (["--crowd", "-5"], "--crowd"),
    (["--crowd", "100000"], "--crowd"),
    (["--hours", "teatime"], "--hours"),
    (["--hours", "25"], "--hours"),
    (["--resolution", "0x120"], "--resolution"),
    (["--resolution=-160x120"], "--resolution"),
    (["--resolution", "big"], "--resolution"),
    (["--scene", "moon_base"], "unknown preset"),
    (["--frames", "0"], "--frames"),
    (["--date", "april"], "--date"),
    (["--timezone", "Mars/Olympus"], "--timezone"),
    (["--backend", "povray"], "unknown backend"),
])
def test_bad_input_is_refused_before_writing(tmp_path, capsys, args, needle):
    out = tmp_path / "out"
    code, err = run(capsys, "render", "--out", str(out), *args)
    assert code == 2
    assert len(err) == 1 and "error" in err[0] and needle in err[0], err
    assert not out.exists()


def test_output_path_that_is_a_file(tmp_path, capsys):
    target = tmp_path / "file.txt"
    target.write_text("keep me")
    code, err = run(capsys, "render", "--out", str(target))
    assert code == 2 and "not a directory" in err[0]
    code, err = run(capsys, "render", "--out", str(target / "below"))
    assert code == 2 and len(err) == 1
    assert target.read_text() == "keep me"


def _fake_dataset(path, config):
    path.mkdir(parents=True)
    fmt.write_json(path / fmt.DATASET_FILE, fmt.dataset_header(config, 200.0))
    fmt.append_manifest(path, {"sequence": 0, "frame": 0, "time_of_day": 12.0})


def test_output_holding_a_different_dataset(tmp_path, capsys):
    out = tmp_path / "ds"
    _fake_dataset(out, {"crowd": 5, "scene": "plaza"})
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    code, err = run(capsys, "render", "--out", str(out), "--crowd", "10")
    assert code == 2 and "different dataset" in err[0] and "--overwrite" in err[0]
    code, err = run(capsys, "render", "--out", str(out), "--crowd", "10", "--resume")
    assert code == 2 and "different settings" in err[0]
    assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file()} == before


def test_output_holding_unrelated_files(tmp_path, capsys):
    out = tmp_path / "photos"
    out.mkdir()
    (out / "holiday.jpg").write_bytes(b"jpeg")
    code, err = run(capsys, "render", "--out", str(out))
    assert code == 2 and "not empty" in err[0]
    assert (out / "holiday.jpg").read_bytes() == b"jpeg"


def test_unknown_argument_exits_2(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["render", "--crowdd", "3"])
    assert exc.value.code == 2


def test_import_is_light():
    code = ("import sys, synthgen, synthgen.cli, synthgen.scene.model, synthgen.render.pipeline; "
            "heavy = [m for m in ('bpy', 'torch', 'pyrender', 'OpenGL') if m in sys.modules]; "
            "print(json.dumps(heavy))")
    out = subprocess.run([sys.executable, "-c", "import json; " + code], capture_output=True, text=True, check=True)
    assert json.loads(out.stdout) == []


def test_training_hand_off_resolves():
    """Every ``module:function`` of the hand-off to training/ exists and is that command's in training.cli."""
    pytest.importorskip("training.cli")
    from synthgen.cli import TRAINING_COMMANDS, entry_point
    from training.cli import COMMANDS

    assert set(TRAINING_COMMANDS) <= set(COMMANDS)
    for name, (_, add, run) in TRAINING_COMMANDS.items():
        assert (entry_point(add), entry_point(run)) == COMMANDS[name][:2], name
