"""Local parallel rendering: N worker processes, each with its own Blender.

With a GPU device and several GPUs, worker ``k`` renders on GPU ``k mod G``
alone (:meth:`synthgen.backends.devices.DeviceChoice.pinned`), so N workers on
N GPUs use one GPU each.

Work units are sequences.  Scenes are seeded from (dataset seed, sequence),
so the output is the same whatever the number of workers or the order in
which they finish.  Workers append to the manifest themselves (each append is
one locked ``write``); the parent only aggregates progress.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import queue
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

from synthgen.render.job import RenderJob, Report, render_build, worker_backend

_reports = None


def _init_worker(config, threads: int, reports, slots) -> None:
    global _reports
    # each worker takes one slot number, which pins it to one GPU when there are several
    worker_backend(config, threads, slots.get())
    _reports = reports


def _render_task(job: RenderJob, seq: int) -> tuple[int, int]:
    # re-read the manifest: a retried sequence renders only the frames still missing
    return render_build(job.refreshed(), seq, worker_backend(job.config),
                        report=lambda s, f, v: _reports.put((s, f, v)))


def render_parallel(job: RenderJob, tasks: list[int], report: Report, workers: int, retries: int = 1) -> None:
    """Render ``tasks`` (sequence numbers) on ``workers`` processes.

    A sequence whose worker raised is retried ``retries`` times (its
    completed frames are kept: a retry renders only what the manifest lacks).
    """
    workers = min(workers, len(tasks))
    threads = max(1, (os.cpu_count() or 1) // workers)
    ctx = mp.get_context("spawn")   # a fresh interpreter per worker: bpy is not fork-safe
    with ctx.Manager() as manager:
        reports = manager.Queue()
        slots = manager.Queue()
        for slot in range(workers):
            slots.put(slot)
        with ProcessPoolExecutor(workers, mp_context=ctx, initializer=_init_worker,
                                 initargs=(job.config, threads, reports, slots)) as pool:
            attempts = {seq: 0 for seq in tasks}
            pending = {pool.submit(_render_task, job, seq): seq for seq in tasks}
            try:
                while pending:
                    finished, _ = wait(pending, timeout=0.2, return_when=FIRST_COMPLETED)
                    _drain(reports, report)
                    for future in finished:
                        seq = pending.pop(future)
                        error = future.exception()
                        if error is None:
                            continue
                        attempts[seq] += 1
                        if attempts[seq] > retries:
                            raise error
                        pending[pool.submit(_render_task, job, seq)] = seq
            except BaseException:
                for future in pending:
                    future.cancel()
                raise
            finally:
                _drain(reports, report)


def _drain(reports, report) -> None:
    while True:
        try:
            seq, frame, visible = reports.get_nowait()
        except queue.Empty:
            return
        report(seq, frame, visible)
