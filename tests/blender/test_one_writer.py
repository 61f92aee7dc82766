"""One writer per dataset, a full disk, and resuming after kill -9 (tiny Cycles renders)."""

from __future__ import annotations

import errno
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from synthgen.cli import main
from synthgen.dataset import format as fmt
from synthgen.dataset.verify import verify_dataset

ARGS = ["--crowd", "4", "--resolution", "48x36", "--samples", "1", "--sequences", "2", "--frames", "2", "--quiet"]
_HOLD = ("import sys, time; from synthgen.dataset.lock import DatasetLock; l = DatasetLock(sys.argv[1]).acquire(); "
         "print('locked', flush=True); time.sleep(120)")


def run(capsys, *args):
    """Exit code and the stderr lines, less the status line naming the render device."""
    code = main(list(args))
    lines = capsys.readouterr().err.strip().splitlines()
    return code, [line for line in lines if not line.startswith("synthgen render: device:")]


def _hold_lock(path: Path) -> subprocess.Popen:
    proc = subprocess.Popen([sys.executable, "-c", _HOLD, str(path)], stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "locked"
    return proc


def test_second_writer_gets_exit_2_naming_the_holder(tmp_path, capsys):
    out = tmp_path / "ds"
    out.mkdir()
    holder = _hold_lock(out)
    try:
        code, err = run(capsys, "render", "--out", str(out), *ARGS)
        assert code == 2 and len(err) == 1, err
        assert f"being written by process {holder.pid}" in err[0]
        assert sorted(p.name for p in out.iterdir()) == [fmt.LOCK_FILE]   # nothing written
    finally:
        holder.kill()
        holder.wait()


def test_two_concurrent_renders(tmp_path):
    out = tmp_path / "ds"
    cmd = [sys.executable, "-m", "synthgen", "render", "--out", str(out), *ARGS]
    first = subprocess.Popen(cmd, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while not (out / fmt.DATASET_FILE).exists():      # the first holds the lock once its header is written
        assert time.monotonic() < deadline and first.poll() is None
        time.sleep(0.05)
    # stopped, the first still holds its flock, so the second meets it however slowly it starts
    os.kill(first.pid, signal.SIGSTOP)
    try:
        second = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    finally:
        os.kill(first.pid, signal.SIGCONT)
    first_err = first.communicate(timeout=300)[1]
    assert first.returncode == 0, first_err
    assert second.returncode == 2, second.stderr
    errors = [line for line in second.stderr.splitlines() if "error" in line]
    assert "being written by process" in second.stderr and len(errors) == 1
    assert verify_dataset(out).ok
    assert len(fmt.read_manifest(out)) == 4 and len((out / fmt.MANIFEST_FILE).read_text().splitlines()) == 4


def test_resume_after_kill_9_of_a_locked_run(tmp_path):
    out = tmp_path / "ds"
    cmd = [sys.executable, "-m", "synthgen", "render", "--out", str(out), *ARGS]
    proc = subprocess.Popen(cmd, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while not (out / fmt.MANIFEST_FILE).exists() or not fmt.read_manifest(out):
        assert time.monotonic() < deadline and proc.poll() is None
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    resumed = subprocess.run(cmd + ["--resume"], capture_output=True, text=True, timeout=300)
    assert resumed.returncode == 0, resumed.stderr
    assert verify_dataset(out).ok and len(fmt.read_manifest(out)) == 4


def test_full_disk_is_one_line_and_resumable(tmp_path, capsys, monkeypatch):
    out = tmp_path / "ds"
    real_replace = os.replace
    calls = {"n": 0}

    def replace(src, dst):
        calls["n"] += 1
        if calls["n"] > 12:     # after the header, scene and one complete frame
            raise OSError(errno.ENOSPC, "No space left on device")
        return real_replace(src, dst)

    monkeypatch.setattr(fmt.os, "replace", replace)
    code, err = run(capsys, "render", "--out", str(out), *ARGS)
    assert code == 1 and len(err) == 1, err
    assert "No space left on device" in err[0] and "frames are complete" in err[0] and "--resume" in err[0]
    done = len(fmt.read_manifest(out))
    assert f"{done} of 4 frames are complete" in err[0]
    assert not list(out.glob("sequences/*/*/.*.tmp*")) and not list(out.glob("sequences/*/.*.tmp*"))
    assert verify_dataset(out).ok
    monkeypatch.setattr(fmt.os, "replace", real_replace)
    code, err = run(capsys, "render", "--out", str(out), "--resume", *ARGS)
    assert code == 0, err
    assert verify_dataset(out).ok and len(fmt.read_manifest(out)) == 4
