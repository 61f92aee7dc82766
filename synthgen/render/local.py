"""The in-process executor: one backend, the sequences one after another."""

from __future__ import annotations

from synthgen.core import interrupts
from synthgen.render.job import RenderJob, Report, make_backend, render_build
from synthgen.scene.model import Scene


def render_local(job: RenderJob, tasks: list[int], report: Report, first_scene: Scene | None = None) -> None:
    """Render ``tasks`` (sequence numbers) here; ``first_scene`` is ``tasks[0]``'s, already sampled."""
    def reported(seq: int, frame: int, visible: int) -> None:
        report(seq, frame, visible)
        interrupts.check()   # a frame is complete: the place to stop after Ctrl-C

    backend = make_backend(job.config)
    try:
        for k, seq in enumerate(tasks):
            interrupts.check()
            render_build(job, seq, backend, first_scene if k == 0 else None, reported)
    finally:
        backend.close()
