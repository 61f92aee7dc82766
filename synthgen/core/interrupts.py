"""Stopping a render cleanly on Ctrl-C (SIGINT) or SIGTERM.

Python runs a signal handler only between bytecodes of the main thread.  While Blender
renders, the main thread sits in ``bpy.ops.render.render`` (C), and a ``KeyboardInterrupt``
raised later inside the Cycles add-on's Python callbacks is swallowed by Blender (it
printed ``Exception ignored in CyclesRender.__del__``), so the render ran on to the end.
Instead, inside :func:`stopping_on_signals`:

- the handlers only record the signal, never raise;
- :func:`signal.set_wakeup_fd` wakes a watchdog thread at once, even while the main thread
  is in C.  Every 0.1 s after the first signal the watchdog calls the registered *breakers*
  (:func:`add_breaker`): the Cycles backend asks Blender to cancel the render in flight, the
  process executor passes SIGTERM on to its workers;
- the render loop calls :func:`check` at safe points (before and after each render, after
  each completed frame), which raises :class:`~synthgen.errors.Interrupted`: the frame in
  flight is finished (its render completed) or dropped (cancelled), the writes already
  started complete, the writer lock is released and the CLI exits 128 + the signal;
- at a second signal, or when the run is still going :data:`GRACE_S` after the first, the
  watchdog stops the process at once (:func:`os._exit`) after killing the registered child
  processes (:func:`add_killer`).  Every file is written atomically and a frame enters the
  manifest only after all its files, so this too leaves a valid dataset (as ``kill -9`` does).

Worker processes (``--workers``) call :func:`install_worker`: they ignore SIGINT (a terminal's
Ctrl-C reaches the whole process group; the parent decides) and stop on the SIGTERM the parent
sends them.
"""

from __future__ import annotations

import contextlib
import os
import select
import signal
import socket
import threading
import time
from typing import Callable, Iterator

from synthgen.errors import Interrupted

#: Seconds the run may take to stop by itself after the first signal before it is stopped at once.
GRACE_S = 3.0

_SIGNALS = (signal.SIGINT, signal.SIGTERM)

_state = {"signum": None, "count": 0, "first": 0.0, "active": False, "describe": None}
_breakers: list[Callable[[], None]] = []
_killers: list[Callable[[], None]] = []


def requested() -> int | None:
    """The first signal received inside :func:`stopping_on_signals` (or a worker), else None."""
    return _state["signum"]


def check() -> None:
    """Raise :class:`~synthgen.errors.Interrupted` if a stop was requested (call at safe points)."""
    if _state["signum"] is not None:
        raise Interrupted(_state["signum"])


def add_breaker(breaker: Callable[[], None]) -> None:
    """Call ``breaker()`` (from the watchdog thread, repeatedly: it must be idempotent) once a stop
    is requested, to break a long native call (a Cycles render) or pass the stop on to workers."""
    if breaker not in _breakers:
        _breakers.append(breaker)


def remove_breaker(breaker: Callable[[], None]) -> None:
    """Undo :func:`add_breaker`."""
    if breaker in _breakers:
        _breakers.remove(breaker)


def add_killer(killer: Callable[[], None]) -> None:
    """Call ``killer()`` just before an immediate stop (to kill child processes)."""
    if killer not in _killers:
        _killers.append(killer)


def remove_killer(killer: Callable[[], None]) -> None:
    """Undo :func:`add_killer`."""
    if killer in _killers:
        _killers.remove(killer)


def _record(signum: int) -> None:
    if _state["signum"] is None:
        _state["signum"] = int(signum)
        _state["first"] = time.monotonic()


def _handler(signum, frame) -> None:
    _record(signum)   # the watchdog counts the signals (it sees them even while this thread is in C)


def _break() -> None:
    for breaker in list(_breakers):
        try:
            breaker()
        except Exception:   # a breaker that fails must not stop the others, nor the watchdog
            pass


def _stop_now(stderr: int) -> None:
    signum = _state["signum"] or signal.SIGINT
    describe = _state["describe"]
    for killer in list(_killers):
        try:
            killer()
        except Exception:
            pass
    if describe is not None:
        try:
            text = describe(signum)
        except Exception:
            text = str(Interrupted(signum))
        try:
            os.write(stderr, (text + "\n").encode())
        except OSError:
            pass
    os._exit(128 + signum)


def _watch(sock: socket.socket, done: threading.Event, grace_s: float | None, stderr: int) -> None:
    while not done.is_set():
        readable, _, _ = select.select([sock], [], [], 0.1)
        if readable:
            try:
                data = sock.recv(64)
            except (BlockingIOError, InterruptedError):
                data = b""
            for signum in data:
                if signum in _SIGNALS:
                    _record(signum)
                    _state["count"] += 1
        if _state["signum"] is None or done.is_set():
            continue
        _break()
        late = grace_s is not None and time.monotonic() - _state["first"] > grace_s
        if _state["count"] >= 2 or late:
            _stop_now(stderr)


def _wakeup_pair() -> tuple[socket.socket, socket.socket]:
    """(reader, writer): the C signal handler writes each signal's number to ``writer``."""
    reader, writer = socket.socketpair()
    reader.setblocking(False)
    writer.setblocking(False)
    return reader, writer


def _reset() -> None:
    _state.update(signum=None, count=0, first=0.0, active=False, describe=None)


@contextlib.contextmanager
def stopping_on_signals(describe: Callable[[int], str] | None = None,
                        grace_s: float | None = GRACE_S) -> Iterator[None]:
    """Inside the block, SIGINT and SIGTERM request a clean stop (see the module docstring).

    Parameters
    ----------
    describe : callable, optional
        ``describe(signum)`` -> the one line printed on stderr when the process has to be
        stopped at once (a second signal, or ``grace_s`` passed).
    grace_s : float or None
        Seconds after the first signal before the process is stopped at once; None waits
        for the run (a second signal still stops it at once).

    Outside the main thread (where Python cannot install signal handlers) this does nothing.
    Nested in another (the CLI's, around its imports), it only puts its ``describe`` in place.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    if _state["active"]:
        outer = _state["describe"]
        _state["describe"] = describe or outer
        try:
            yield
        finally:
            _state["describe"] = outer
        return
    _reset()
    _state.update(active=True, describe=describe)
    reader, writer = _wakeup_pair()
    stderr = os.dup(2)   # the real stderr, even while a native library's output is silenced
    previous = {s: signal.signal(s, _handler) for s in _SIGNALS}
    old_fd = signal.set_wakeup_fd(writer.fileno(), warn_on_full_buffer=False)
    done = threading.Event()
    watchdog = threading.Thread(target=_watch, args=(reader, done, grace_s, stderr),
                                name="synthgen-interrupts", daemon=True)
    watchdog.start()
    try:
        yield
    finally:
        done.set()
        watchdog.join(timeout=1.0)
        signal.set_wakeup_fd(old_fd)
        for s, handler in previous.items():
            signal.signal(s, handler)
        for closing in (reader, writer):
            closing.close()
        os.close(stderr)
        _reset()


def install_worker() -> None:
    """In a worker process: ignore SIGINT, and stop cleanly on SIGTERM (at once on a second one).

    The parent, which received the Ctrl-C, sends each worker one SIGTERM; the worker's
    render stops at its next :func:`check` (its Cycles render is cancelled by the breakers).
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    reader, writer = _wakeup_pair()
    signal.signal(signal.SIGTERM, _handler)
    signal.set_wakeup_fd(writer.fileno(), warn_on_full_buffer=False)
    # the process lives as long as the pool: the socket pair and the thread stay for good
    threading.Thread(target=_watch, args=(reader, threading.Event(), None, 2),
                     name="synthgen-interrupts", daemon=True).start()
    _keep.extend((reader, writer))


_keep: list[socket.socket] = []
