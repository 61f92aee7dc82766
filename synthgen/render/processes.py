"""Local parallel rendering: N worker processes, each with its own Blender.

With a GPU device and several GPUs, worker ``k`` renders on GPU ``k mod G``
alone (:meth:`synthgen.backends.devices.DeviceChoice.pinned`), so N workers on
N GPUs use one GPU each.

Work units are sequences.  Scenes are seeded from (dataset seed, sequence),
so the output is the same whatever the number of workers or the order in
which they finish.  Workers append to the manifest themselves (each append is
one locked ``write``); the parent only aggregates progress.

Ctrl-C (:mod:`synthgen.core.interrupts`): the workers ignore SIGINT; the parent sends each
one SIGTERM, which cancels its render in flight; a worker that has not stopped when the
parent has to stop at once is killed.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import queue
import signal
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

from synthgen.core import interrupts
from synthgen.render.job import RenderJob, Report, render_build, worker_backend

_reports = None


def _init_worker(config, threads: int, reports, slots) -> None:
    global _reports
    interrupts.install_worker()
    # each worker takes one slot number, which pins it to one GPU when there are several
    worker_backend(config, threads, slots.get())
    _reports = reports


def _render_task(job: RenderJob, seq: int) -> tuple[int, int]:
    def reported(s: int, f: int, v: int) -> None:
        _reports.put((s, f, v))
        interrupts.check()   # after SIGTERM from the parent: stop after the completed frame

    interrupts.check()
    # re-read the manifest: a retried sequence renders only the frames still missing
    return render_build(job.refreshed(), seq, worker_backend(job.config), report=reported)


class _Signaller:
    """Passes a stop on to the pool's worker processes: SIGTERM once each (a breaker), SIGKILL
    when the parent stops at once (a killer)."""

    def __init__(self, pool: ProcessPoolExecutor) -> None:
        self._pool = pool
        self._told: set[int] = set()

    def _pids(self) -> list[int]:
        return list(getattr(self._pool, "_processes", None) or {})

    def terminate(self) -> None:
        for pid in self._pids():
            if pid not in self._told:
                self._told.add(pid)
                _signal(pid, signal.SIGTERM)

    def kill(self) -> None:
        for pid in self._pids():
            _signal(pid, signal.SIGKILL)


def _signal(pid: int, signum: int) -> None:
    try:
        os.kill(pid, signum)
    except OSError:   # already gone
        pass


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
            workers_signal = _Signaller(pool)
            # until the pool has shut down (it waits for the workers' tasks): a Ctrl-C stops them
            interrupts.add_breaker(workers_signal.terminate)
            interrupts.add_killer(workers_signal.kill)
            try:
                _run(pool, job, tasks, report, reports, retries)
            finally:
                pool.shutdown(wait=True, cancel_futures=True)
                interrupts.remove_breaker(workers_signal.terminate)
                interrupts.remove_killer(workers_signal.kill)


def _run(pool: ProcessPoolExecutor, job: RenderJob, tasks: list[int], report: Report, reports,
         retries: int) -> None:
    attempts = {seq: 0 for seq in tasks}
    pending = {pool.submit(_render_task, job, seq): seq for seq in tasks}
    try:
        while pending:
            finished, _ = wait(pending, timeout=0.2, return_when=FIRST_COMPLETED)
            _drain(reports, report)
            interrupts.check()   # before a retry: a worker stopped by Ctrl-C is not retried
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
