"""One error path: every bad input is one line naming the flag, file or key, exit 2, nothing written."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from synthgen.cli import main
from synthgen.dataset import format as fmt
from synthgen.dataset.lock import DatasetLock
from synthgen.errors import BusyError, DataError, OutputError, SynthgenError, UsageError
from synthgen.render.config import RenderConfig
from synthgen.core.timeofday import Site

REPO = Path(__file__).resolve().parents[2]
PLAZA = (REPO / "scenes" / "plaza.toml").read_text()


def run(capsys, *args):
    code = main(list(args))
    err = capsys.readouterr().err.strip().splitlines()
    return code, err


def test_hierarchy():
    for cls in (UsageError, DataError, BusyError, OutputError):
        assert issubclass(cls, SynthgenError)
    assert UsageError.exit_code == DataError.exit_code == BusyError.exit_code == 2
    assert OutputError.exit_code == 1
    from synthgen.backends import BackendError
    from synthgen.core.timeofday import HoursError
    from synthgen.dataset.format import FormatError
    from synthgen.scene.crowd import PlacementError
    from synthgen.tools.exports import ExportError
    from synthgen.tools.preview import PreviewError
    for cls in (BackendError, HoursError, PlacementError, ExportError, PreviewError):
        assert issubclass(cls, UsageError), cls
    assert issubclass(FormatError, DataError)


def test_library_code_never_raises_system_exit():
    offenders = [str(p.relative_to(REPO)) for p in (REPO / "synthgen").rglob("*.py")
                 if "SystemExit" in p.read_text() and p.name != "cli.py"]
    offenders += [str(p.relative_to(REPO)) for p in (REPO / "training").rglob("*.py") if "SystemExit" in p.read_text()]
    assert not offenders


@pytest.mark.parametrize("config,needle", [
    (RenderConfig(seed=-5), "--seed -5"),
    (RenderConfig(site=Site(date="april")), "--date 'april'"),
    (RenderConfig(site=Site(timezone="Mars/Olympus")), "--timezone"),
    (RenderConfig(site=Site(latitude=95.0)), "--latitude"),
    (RenderConfig(hours="teatime"), "--hours"),
])
def test_validate_checks_what_the_cli_checks(config, needle):
    with pytest.raises(UsageError, match=needle.replace("(", r"\(")):
        config.validate()


def _preset(tmp_path, text: str) -> Path:
    path = tmp_path / "custom.toml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("edit,needles", [
    (lambda t: "colour = 'red'\n" + t, ["unknown key 'colour'"]),
    (lambda t: t.replace("[ground]\n", "[ground]\nbumpiness = 2\n", 1), ["ground: unknown key 'bumpiness'"]),
    (lambda t: t.replace("[crowd]\ndefault = 150\n", "[crowd]\ndefault = 'many'\n", 1),
     ["crowd.default must be an integer", "'many'"]),
    (lambda t: t.replace('kind = "tree"', 'kind = "tree"\ncolour = "red"', 1), ["props[", "colour"]),
    (lambda t: t.replace('kind = "tree"', 'kind = "spaceship"', 1), ["props[", "spaceship"]),
    (lambda t: t.replace("[camera]\n", "[camera]\nzoom = 3\n", 1), ["camera: unknown key 'zoom'"]),
])
def test_bad_preset_is_one_line_exit_2_nothing_written(tmp_path, capsys, edit, needles):
    preset = _preset(tmp_path, edit(PLAZA))
    out = tmp_path / "out"
    code, err = run(capsys, "render", "--scene", str(preset), "--out", str(out))
    assert code == 2, err
    assert len(err) == 1 and str(preset) in err[0], err
    for needle in needles:
        assert needle in err[0], err
    assert not out.exists()


def test_prop_with_a_wrong_type(tmp_path, capsys):
    text = PLAZA + textwrap.dedent("""
        [[props]]
        kind = "tent"
        position = [0.0, 0.0]
        size = "big"
        """)
    preset = _preset(tmp_path, text)
    code, err = run(capsys, "render", "--scene", str(preset), "--out", str(tmp_path / "out"))
    assert code == 2 and len(err) == 1 and "size" in err[0] and "big" in err[0], err
    assert not (tmp_path / "out").exists()


def test_seed_minus_5(tmp_path, capsys):
    code, err = run(capsys, "render", "--seed", "-5", "--out", str(tmp_path / "out"))
    assert code == 2 and len(err) == 1 and "--seed -5" in err[0]
    assert not (tmp_path / "out").exists()


def test_shipped_presets_pass_the_schema():
    from synthgen.scene.presets import available_presets, load_preset, parse_preset

    for name in available_presets():
        typed = parse_preset(load_preset(name).to_dict(), name)
        assert typed.name == name and typed.walkable and typed.camera.target


# --------------------------------------------------------------------------- one writer per dataset

_HOLD = "import sys, time; from synthgen.dataset.lock import DatasetLock; l = DatasetLock(sys.argv[1]).acquire(); " \
        "print('locked', flush=True); time.sleep(60)"


def _hold_lock(path: Path) -> subprocess.Popen:
    proc = subprocess.Popen([sys.executable, "-c", _HOLD, str(path)], stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "locked"
    return proc


def test_lock_of_a_killed_process_never_blocks(tmp_path):
    out = tmp_path / "ds"
    out.mkdir()
    holder = _hold_lock(out)
    os.kill(holder.pid, signal.SIGKILL)
    holder.wait()
    assert (out / fmt.LOCK_FILE).exists()      # the file stays, the lock does not
    with DatasetLock(out):
        assert (out / fmt.LOCK_FILE).read_text().strip() == str(os.getpid())
