"""synthgen.core.interrupts without Blender: a stop is recorded, breakers are called from the
watchdog while the main thread is busy, check() raises Interrupted, and the process is stopped
at once on a second signal or after the grace period (exit 128 + the signal, one line)."""

from __future__ import annotations

import signal
import subprocess
import sys
import textwrap
import time

import pytest

from synthgen.errors import Interrupted

CHILD = textwrap.dedent("""
    import sys, time
    from synthgen.core import interrupts
    broken = []
    interrupts.add_breaker(lambda: broken.append(1) if not broken else None)
    with interrupts.stopping_on_signals(lambda s: f"stopped by {s}", grace_s=float(sys.argv[1])):
        print("ready", flush=True)
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline:
            time.sleep(float(sys.argv[2]))   # a long call: the stop waits for it, or for the watchdog
            try:
                interrupts.check()
            except interrupts.Interrupted as exc:
                print(f"clean {exc.exit_code} breakers={len(broken)}", flush=True)
                sys.exit(exc.exit_code)
""")


def _child(grace: float, step: float) -> subprocess.Popen:
    proc = subprocess.Popen([sys.executable, "-c", CHILD, str(grace), str(step)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "ready"
    return proc


def test_a_stop_is_clean_at_the_next_check():
    proc = _child(grace=10, step=0.5)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=20)
    assert proc.returncode == 130 and out.strip() == "clean 130 breakers=1", (out, err)


def test_a_busy_run_is_stopped_after_the_grace_period():
    proc = _child(grace=0.5, step=30)
    start = time.monotonic()
    proc.send_signal(signal.SIGTERM)
    out, err = proc.communicate(timeout=20)
    assert proc.returncode == 143 and err.strip() == f"stopped by {int(signal.SIGTERM)}", (out, err)
    assert time.monotonic() - start < 5


def test_a_second_signal_stops_at_once():
    proc = _child(grace=60, step=30)
    proc.send_signal(signal.SIGINT)
    time.sleep(0.2)
    start = time.monotonic()
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=20)
    assert proc.returncode == 130 and err.strip() == f"stopped by {int(signal.SIGINT)}", (out, err)
    assert time.monotonic() - start < 2


def test_interrupted_keeps_its_signal_across_processes():
    import pickle

    exc = pickle.loads(pickle.dumps(Interrupted(signal.SIGTERM, "message")))
    assert exc.exit_code == 143 and str(exc) == "message"
    with pytest.raises(Interrupted, match=r"interrupted \(SIGINT\)"):
        raise Interrupted(signal.SIGINT)
