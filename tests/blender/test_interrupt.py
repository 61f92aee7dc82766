"""Ctrl-C (SIGINT) and SIGTERM during a Cycles render: a clean stop, a valid dataset, an identical resume.

Each render is a subprocess (the signal goes to it, as a terminal's Ctrl-C would); the signal is
sent once the render is under way (its first frame is in the manifest), so it lands inside Cycles.
"""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from synthgen.dataset import format as fmt
from synthgen.dataset.verify import verify_dataset

# 6 frames (2 sequences x 3), tiny and quick; --people primitive needs no anny cache
ARGS = ["--people", "primitive", "--crowd", "4", "--resolution", "48x36", "--samples", "1",
        "--sequences", "2", "--frames", "3", "--quiet"]
TOTAL = 6


def _render(out: Path, *extra: str, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "synthgen", "render", "--out", str(out), *ARGS, *extra],
                          capture_output=True, text=True, timeout=timeout)


def _interrupt(out: Path, signals: list[int], *extra: str, gap: float = 0.3) -> tuple[int, float, list[str]]:
    """Start a render, send ``signals`` (``gap`` s apart) once its first frame is complete;
    return (exit code, seconds from the first signal to the exit, stderr lines)."""
    proc = subprocess.Popen([sys.executable, "-m", "synthgen", "render", "--out", str(out), *ARGS, *extra],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    manifest = out / fmt.MANIFEST_FILE
    deadline = time.monotonic() + 240
    while not (manifest.exists() and manifest.read_text().count("\n") >= 1):
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, "the render never completed a frame"
        time.sleep(0.02)
    sent = time.monotonic()
    for k, signum in enumerate(signals):
        if k:
            time.sleep(gap)
        proc.send_signal(signum)
    _, err = proc.communicate(timeout=60)
    return proc.returncode, time.monotonic() - sent, err.strip().splitlines()


def _labels(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes()
            for name in ("depth", "instance") for p in sorted(root.glob(f"sequences/*/{name}/*"))}


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> dict[str, bytes]:
    out = tmp_path_factory.mktemp("reference") / "ds"
    done = _render(out)
    assert done.returncode == 0, done.stderr
    return _labels(out)


def _check_stopped(out: Path, code: int, seconds: float, err: list[str], expected_code: int) -> int:
    assert code == expected_code, err
    assert seconds < 5.0, f"took {seconds:.1f} s to stop"
    assert len(err) == 1, err
    complete = len(fmt.read_manifest(out))
    assert f"{complete} of {TOTAL} frames are complete" in err[0] and "--resume" in err[0], err
    assert verify_dataset(out, workers=1).ok
    assert not (out / fmt.LOCK_FILE).exists() or _lock_free(out)
    return complete


def _lock_free(out: Path) -> bool:
    from synthgen.dataset.lock import DatasetLock

    with DatasetLock(out):
        return True


@pytest.mark.parametrize("workers", ["1", "2"])
def test_ctrl_c_stops_within_seconds_and_resume_is_identical(tmp_path, reference, workers):
    out = tmp_path / "ds"
    code, seconds, err = _interrupt(out, [signal.SIGINT], "--workers", workers)
    complete = _check_stopped(out, code, seconds, err, 130)
    assert complete < TOTAL or workers == "2"   # two workers may both have finished in the meantime
    resumed = _render(out, "--resume")
    assert resumed.returncode == 0, resumed.stderr
    assert f"({complete} already done)" in resumed.stdout
    assert verify_dataset(out, workers=1).ok
    assert _labels(out) == reference


def test_a_second_signal_stops_at_once_and_sigterm_exits_143(tmp_path):
    out = tmp_path / "ds"
    code, seconds, err = _interrupt(out, [signal.SIGTERM, signal.SIGTERM], gap=0.05)
    _check_stopped(out, code, seconds, err, 143)
    assert seconds < 2.0


def test_ctrl_c_while_starting_writes_nothing(tmp_path):
    """During the imports and the checks (some libraries swallow KeyboardInterrupt while they import)."""
    out = tmp_path / "ds"
    proc = subprocess.Popen([sys.executable, "-m", "synthgen", "render", "--out", str(out), *ARGS],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(1.0)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    lines = err.strip().splitlines()
    assert proc.returncode == 130 and len(lines) == 1, lines
    assert "before anything was written" in lines[0] or "0 of 6 frames are complete" in lines[0], lines
    assert not out.exists() or verify_dataset(out, workers=1).ok


def test_blenders_break_flag_is_found_and_verified():
    """The Cycles backend can cancel a render in flight (else a stop waits for the grace period)."""
    from synthgen.backends import cycles

    flag = cycles._break_flag()
    assert flag is not None and flag.value is False
