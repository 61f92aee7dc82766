"""Distributed rendering on a Ray cluster (``synthgen render ... --ray ADDRESS``).

Optional: ``pip install .[ray]``.  Work units are sequences, seeded from
(dataset seed, sequence), so the cluster's size and scheduling never change
the output.  Workers write to the shared output path themselves; a task first
re-reads the manifest, so a retried task renders only the frames that are
still missing and the manifest never holds a frame twice.

With a GPU ``--device`` each task asks Ray for one GPU (``num_gpus=1``): Ray runs
it on a node with a free GPU and sets ``CUDA_VISIBLE_DEVICES`` (AMD:
``ROCR_VISIBLE_DEVICES``) to it, so the task's Blender sees that GPU alone.

Ctrl-C (:mod:`synthgen.core.interrupts`): the driver cancels every unfinished task with
``ray.cancel(force=True)``, which kills its worker; a frame in flight there is dropped (its
files are atomic and it never reached the manifest), so the dataset stays valid.
"""

from __future__ import annotations

from synthgen.backends import CYCLES_BACKENDS
from synthgen.core import interrupts
from synthgen.errors import UsageError
from synthgen.render.job import RenderJob, Report, render_build, worker_backend


def _render_sequence_task(job: RenderJob, seq: int) -> tuple[int, int, int]:
    rendered, visible = render_build(job.refreshed(), seq, worker_backend(job.config))
    return seq, rendered, visible


def render_ray(job: RenderJob, tasks: list[int], report: Report, address: str, retries: int = 2) -> None:
    """Submit one Ray task per sequence to the cluster at ``address``.

    ``auto`` joins the running cluster; ``local`` starts a private one on this
    machine (what the tests use; Ray no longer has a single-process mode).
    """
    try:
        import ray
    except ImportError:
        raise UsageError("--ray needs Ray: pip install -e .[ray]") from None
    started_here = not ray.is_initialized()
    if started_here:
        ray.init(address=None if address == "local" else address, ignore_reinit_error=True,
                 log_to_driver=False, include_dashboard=False)
    options = {"max_retries": retries, "retry_exceptions": True}
    if job.config.backend in CYCLES_BACKENDS and job.config.device not in ("auto", "cpu"):
        if not ray.cluster_resources().get("GPU"):
            if started_here:
                ray.shutdown()
            raise UsageError(f"--device {job.config.device}: the Ray cluster at {address} has no GPUs")
        options["num_gpus"] = 1   # one GPU per task; Ray picks the node and hides the other GPUs
    # one CPU-wide task per worker node slot: Cycles itself uses every thread it gets
    remote = ray.remote(**options)(_render_sequence_task)
    pending = []
    try:
        pending = [remote.remote(job, seq) for seq in tasks]
        while pending:
            interrupts.check()
            finished, pending = ray.wait(pending, num_returns=1, timeout=0.2)
            if not finished:
                continue
            seq, rendered, visible = ray.get(finished[0])
            for _ in range(rendered):
                report(seq, -1, visible // max(rendered, 1))
    except BaseException:
        for ref in pending:
            try:
                ray.cancel(ref, force=True)
            except Exception:   # finished meanwhile, or the cluster is gone
                pass
        raise
    finally:
        if started_here:
            ray.shutdown()
