"""Cycles ground truth on the CPU in a child process, while the parent renders RGB on a GPU.

GPU and CPU intersectors round differently, so depth rendered on a GPU would
differ from the CPU's in the last bits, and an instance pixel on a triangle edge
could flip.  With a GPU device the Cycles backend therefore renders only RGB
itself and leaves the labels to a child process with its own Blender on the CPU
(one Blender process cannot keep a GPU and a CPU Cycles session alive at once:
rendering a second scene frees the first one's persistent data).  The child
renders frame ``f``'s ground truth while the GPU renders frame ``f``'s RGB, so it
costs wall time only where it is the slower of the two.  It gets only the frame's
vertices, never the velocities of motion blur: its labels are the sharp frame instant.

This module does not import ``bpy`` at import time: the child first drops
Blender's script folders that a parent's ``sys.path`` may carry (see
:func:`synthgen.render.job.worker_backend`), then imports the Cycles backend.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import sys
from dataclasses import replace
from types import SimpleNamespace

from synthgen.backends import BackendError, RenderSettings, get_backend
from synthgen.scene.weather import Weather


def drop_blender_script_paths() -> None:
    """Remove Blender's script folders from ``sys.path``.

    A process spawned after ``import bpy`` (a ``--workers`` or Ray worker, the label child)
    inherits them, and their internal ``bpy`` package would shadow the real module.
    """
    sys.path[:] = [p for p in sys.path if "blender" not in p.lower() and f"{os.sep}bpy{os.sep}" not in p]


def _serve(conn, settings: RenderSettings) -> None:
    """The child: build and render ground truth on request until told to stop."""
    import signal

    # a terminal's Ctrl-C reaches the whole process group: the parent stops this child
    # (closing the pipe, or killing it), so a Ctrl-C must not break a render half way here
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    drop_blender_script_paths()
    try:
        backend = get_backend("cycles")(settings)   # by name: the Cycles backend imports this module
    except BaseException as exc:  # pragma: no cover - reported to the parent
        conn.send(("error", f"{type(exc).__name__}: {exc}"))
        return
    conn.send(("ready", None))
    try:
        while True:
            message = conn.recv()
            kind = message[0]
            try:
                if kind == "build":
                    backend.build(*message[1:])
                    conn.send(("ok", None))
                elif kind == "camera":
                    backend.set_camera(message[1])
                    conn.send(("ok", None))
                elif kind == "render":
                    conn.send(("ok", backend.render_ground_truth(*message[1:])))
                else:
                    break
            except Exception as exc:
                conn.send(("error", f"{type(exc).__name__}: {exc}"))
    finally:
        backend.close()
        conn.close()


class GroundTruthProcess:
    """A child process rendering Cycles ground truth on the CPU (see the module docstring).

    Parameters
    ----------
    settings : RenderSettings
        The parent's settings; the child uses them with the CPU as device.
    """

    def __init__(self, settings: RenderSettings) -> None:
        ctx = mp.get_context("spawn")   # a fresh interpreter: bpy is not fork-safe
        self._conn, child = ctx.Pipe()
        self._process = ctx.Process(target=_serve, args=(child, replace(settings, device=None)),
                                    name="synthgen-ground-truth", daemon=True)
        saved = sys.path[:]
        drop_blender_script_paths()   # the child starts with this path: without Blender's folders shadowing bpy
        try:
            self._process.start()
        finally:
            sys.path[:] = saved
        child.close()
        self._pending = False
        self._reply()

    def _reply(self):
        try:
            kind, value = self._conn.recv()
        except EOFError:
            raise BackendError("the CPU ground-truth process of the Cycles backend died") from None
        if kind == "error":
            raise BackendError(f"CPU ground-truth process: {value}")
        return value

    def build(self, scene, environment, people) -> None:
        """Build the same scene in the child (people: frame 0's geometry).

        The child renders labels only, so it gets the scene without its weather: no weather
        state can reach a label pass (and its build skips the wet shading).
        """
        if getattr(scene, "weather", None) is not None:
            scene = replace(scene, weather=Weather())
        self._conn.send(("build", scene, environment, people))
        self._reply()

    def set_camera(self, scene) -> None:
        """Move the child's camera to ``scene.camera`` (another view of the built scene); only the
        camera and the sun's elevation travel (what the child's ``set_camera`` reads)."""
        self._conn.send(("camera", SimpleNamespace(camera=scene.camera, sun_elevation=scene.sun_elevation)))
        self._reply()

    def submit(self, people, motion=None) -> None:
        """Start rendering the ground truth of ``people`` (and their ``motion``, see
        :meth:`synthgen.backends.cycles.CyclesBackend.pose`; returns at once)."""
        self._conn.send(("render", people, motion))
        self._pending = True

    def result(self):
        """(depth, instance, semantic, extra passes) of the last :meth:`submit`."""
        self._pending = False
        return self._reply()

    def close(self) -> None:
        """Stop the child (it frees its Blender data first)."""
        try:
            if self._pending:
                self._reply()
            self._conn.send(("close",))
        except (OSError, EOFError, BrokenPipeError, BackendError):
            pass
        self._process.join(timeout=30)
        if self._process.is_alive():
            self._process.kill()
        self._conn.close()
