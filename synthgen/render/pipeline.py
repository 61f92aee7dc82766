"""``render_dataset``: from a :class:`RenderConfig` to a dataset folder.

Order of work, so that bad input never writes anything and a crash never
corrupts what was written:

1. :func:`plan_render`: validate the config and the preset, cap the derived totals,
   check the output folder, and sample the first scene (a crowd that cannot fit fails
   here); nothing is written, and a folder this run creates is removed again if the run
   stops before its header;
2. take the dataset's writer lock (a second writer gets :class:`BusyError`),
   and re-check the folder under it;
3. write an empty ``manifest.jsonl`` and ``dataset.json`` (a valid, empty dataset);
4. hand the sequences to an executor (:mod:`.local`, :mod:`.processes` or
   :mod:`.ray_cluster`): per sequence, save ``scene.json``, build the scene in
   the backend once, then per frame render, write every pass atomically and
   only then append the frame to ``manifest.jsonl``.

A write that fails (full disk, folder made unwritable) stops the run with an
:class:`OutputError` saying how many frames are complete and that ``--resume``
continues; what was complete stays valid.

Ctrl-C (SIGINT) or SIGTERM stops it the same way with :class:`Interrupted` (exit 130 or
143): the frame in flight is finished or dropped, the lock released
(:mod:`synthgen.core.interrupts`; a second signal stops it at once, still valid).
"""

from __future__ import annotations

import dataclasses
import os
import shutil
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from synthgen.core import interrupts
from synthgen.dataset import format as fmt
from synthgen.dataset.lock import DatasetLock
from synthgen.errors import Interrupted, OutputError, UsageError
from synthgen.render.config import RenderConfig, check_totals
from synthgen.render.job import RenderJob
from synthgen.scene.presets import load_scene, preset_crowd


@dataclass
class RenderSummary:
    """What a render did.

    Attributes
    ----------
    out : Path
        Dataset folder.
    rendered, skipped : int
        Frames rendered now, and frames already complete (resume).
    seconds : float
        Wall time.
    people_visible : float
        Mean visible people per rendered frame.
    """

    out: Path
    rendered: int
    skipped: int
    seconds: float
    people_visible: float

    def __str__(self) -> str:
        per = self.seconds / self.rendered if self.rendered else 0.0
        return (f"rendered {self.rendered} frames ({self.skipped} already done) in {self.seconds:.1f} s "
                f"({per:.2f} s/frame, {self.people_visible:.1f} visible people/frame) -> {self.out}")


def prepare_output(config: RenderConfig, header: dict) -> set[str]:
    """Check ``config.out`` against an existing dataset; return the frame keys already done.

    Raises :class:`UsageError` (writing nothing) when the folder holds a
    different dataset, or unrelated files, and neither ``--overwrite`` nor
    ``--resume`` allows it.
    """
    out = Path(config.out)
    existing = out / fmt.DATASET_FILE
    # a killed run may leave its (released) lock file, and the empty manifest written before the header
    if not out.exists() or not any(p.name != fmt.LOCK_FILE and not _empty_manifest(p) for p in out.iterdir()):
        return set()
    if config.overwrite:
        return set()
    if not existing.exists():
        raise UsageError(f"--out {out}: folder is not empty and holds no synthgen dataset "
                         f"(use --overwrite to write into it anyway)")
    try:
        old = fmt.read_header(out)
    except fmt.FormatError as exc:
        raise UsageError(f"--out {out}: {exc} (use --overwrite to replace it)") from None
    if old.get("config") != header["config"] or old.get("format_version") != header["format_version"]:
        if config.resume:
            raise UsageError(f"--out {out}: holds a dataset rendered with different settings; "
                             f"--resume needs the same settings (use --overwrite to replace it)")
        raise UsageError(f"--out {out}: already holds a different dataset (use --overwrite or another --out)")
    return {fmt.frame_key(s, f) for s, f in fmt.iter_frame_keys(out)}


def _empty_manifest(path: Path) -> bool:
    return path.name == fmt.MANIFEST_FILE and path.is_file() and path.stat().st_size == 0


def _clear_dataset(out: Path) -> None:
    """Remove synthgen's own files from ``out`` (for ``--overwrite``)."""
    shutil.rmtree(out / "sequences", ignore_errors=True)
    for name in (fmt.MANIFEST_FILE, fmt.DATASET_FILE):
        (out / name).unlink(missing_ok=True)


def render_dataset(config: RenderConfig, progress: bool = True,
                   on_frame: Callable[[int, int], None] | None = None) -> RenderSummary:
    """Render the dataset described by ``config`` (see the module docstring).

    Parameters
    ----------
    progress : bool
        Show a tqdm progress bar with an ETA on stderr.
    on_frame : callable, optional
        Called as ``on_frame(sequence, frame)`` after each frame is complete.

    Raises
    ------
    UsageError
        Bad input, before anything is written.
    BusyError
        Another process is writing ``config.out``.
    OutputError
        A write failed; completed frames stay listed and ``--resume`` continues.
    """
    with interrupts.stopping_on_signals(lambda signum: "synthgen render: " + _stopped(config, signum)):
        try:
            interrupts.check()   # a Ctrl-C before this call (during the caller's imports)
            return _render_dataset(config, progress, on_frame)
        except Interrupted as exc:   # the frames complete now, and how to continue
            raise Interrupted(exc.signum, _stopped(config, exc.signum)) from None


def _stopped(config: RenderConfig, signum: int) -> str:
    """The one line of an interrupted render: frames complete, and how to continue."""
    out = Path(config.out)
    complete = len(fmt.read_manifest(out)) if (out / fmt.DATASET_FILE).exists() else 0
    total = config.sequences * config.views * config.frames
    if not complete and not (out / fmt.DATASET_FILE).exists():
        return f"{Interrupted(signum)} before anything was written"
    return (f"{Interrupted(signum)}; {complete} of {total} frames are complete in {out}; "
            f"run the same command with --resume to continue")


@dataclass
class RenderPlan:
    """Everything :func:`render_dataset` checks and resolves before it writes anything.

    Attributes
    ----------
    config : RenderConfig
        Validated, with ``device`` resolved to a kind.
    device : DeviceChoice or None
        The Cycles device here (None for other backends, and under Ray).
    header : dict
        The ``dataset.json`` content.
    job : RenderJob
        The work, with the frames already complete in ``config.out``.
    first : tuple
        (sequence, its sampled scene) of the first sequence to render, or (None, None).
    """

    config: RenderConfig
    device: object
    header: dict
    job: RenderJob
    first: tuple


def plan_render(config: RenderConfig) -> RenderPlan:
    """Check ``config`` against the flags, the preset, the derived totals and the output folder,
    and sample the first scene, writing nothing.  Raises :class:`UsageError` (exit 2)."""
    from synthgen.backends import CYCLES_BACKENDS, get_backend, resolve_device

    config.validate()
    if config.ray:
        # the GPUs are on the cluster's nodes: each task resolves --device where it runs
        device = None
        if config.backend not in CYCLES_BACKENDS:
            config = dataclasses.replace(config, device=None)
    else:
        device = resolve_device(config.backend, config.device)
        # record (and hand the workers) the kind auto resolved to, None where no Cycles renders:
        # resuming the same command on the same machine resolves the same way, so the configs match
        config = dataclasses.replace(config, device=device.kind if device is not None else None)
    presets, weights = load_scene(config.scene)
    preset = next(iter(presets.values()))
    resolved = config.to_dict()
    if weights is None:
        crowd = preset_crowd(preset, config.crowd)
        resolved["crowd"] = crowd
        resolved["scene"] = preset.name
        check_totals(config, crowd)
    else:
        # a mix: the presets and weights drawn from; without --crowd each preset's default
        crowd = None if config.crowd is None else int(config.crowd)
        resolved["crowd"] = crowd if crowd is not None else {n: preset_crowd(p) for n, p in presets.items()}
        resolved["scene"] = "mix"
        resolved["scene_weights"] = dict(weights)
        check_totals(config, max(preset_crowd(p, crowd) for p in presets.values()))
    header = fmt.dataset_header(resolved, config.roi_max_depth)
    done = prepare_output(config, header)
    if config.people == "anny":   # after every flag and preset check: a bad input is named before a missing install
        from synthgen.assets.bodies.anny_model import check_cache

        check_cache()
    get_backend(config.backend)
    job = RenderJob(Path(config.out), config, preset, crowd, config.hour_range(), frozenset(done),
                    presets if weights else None, weights)
    tasks = [build for build in range(job.builds) if job.build_todo(build)]   # builds, with their views
    # sample the first scene before writing anything: a crowd that cannot fit fails here
    first = (tasks[0], job.scene(tasks[0])) if tasks else (None, None)
    return RenderPlan(config, device, header, job, first)


def _render_dataset(config: RenderConfig, progress: bool,
                    on_frame: Callable[[int, int], None] | None) -> RenderSummary:
    plan = plan_render(config)
    interrupts.check()   # a Ctrl-C while planning: stop before anything is written
    config, device, header, job, first = plan.config, plan.device, plan.header, plan.job, plan.first
    out = job.out
    created = not out.exists()
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"--out {out}: cannot create the folder ({exc.strerror})") from exc
    try:
        with DatasetLock(out):
            done = prepare_output(config, header)   # again, now that no other writer can change it
            if config.overwrite:
                _clear_dataset(out)
            _remove_stale_temporaries(out)
            if not (out / fmt.DATASET_FILE).exists():
                _write_header(out, header)
            job = RenderJob(out, config, job.preset, job.crowd, job.hours, frozenset(done), job.presets,
                            job.weights)
            tasks = [build for build in range(job.builds) if job.build_todo(build)]   # builds, with their views
            first_scene = first[1] if tasks and tasks[0] == first[0] else None
            if device is not None and tasks and progress:   # --quiet: errors only
                print(f"synthgen render: device: {device.describe()}"
                      + (f", {os.cpu_count()} CPU threads" if not device.is_gpu else ""), file=sys.stderr,
                      flush=True)
            return _execute(job, tasks, first_scene, len(done), progress, on_frame)
    except BaseException:
        if created:
            _remove_if_empty(out)
        raise


def _write_header(out: Path, header: dict) -> None:
    """``dataset.json`` with an empty manifest: a dataset with no frames yet is a valid, empty one.

    The manifest comes first: a run killed between the two leaves an empty manifest and no
    header, which :func:`prepare_output` takes for an empty folder."""
    if not (out / fmt.MANIFEST_FILE).exists():
        fmt.rewrite_manifest(out, [])
    fmt.write_json(out / fmt.DATASET_FILE, header)


def _remove_if_empty(out: Path) -> None:
    """Remove the folder this run created when it holds nothing but the lock file (and an
    empty manifest): a run stopped before its first frame leaves nothing behind."""
    try:
        if all(p.name == fmt.LOCK_FILE or _empty_manifest(p) for p in out.iterdir()):
            shutil.rmtree(out)
    except OSError:
        pass


def _execute(job: RenderJob, tasks: list[int], first_scene, skipped: int, progress: bool,
             on_frame: Callable[[int, int], None] | None) -> RenderSummary:
    config = job.config
    bar = _progress(job.sequences * config.frames, progress)
    bar.update(skipped)
    totals = {"rendered": 0, "visible": 0}

    def report(seq: int, frame: int, visible: int) -> None:
        totals["rendered"] += 1
        totals["visible"] += visible
        bar.update(1)
        bar.set_postfix_str(f"seq {seq}" + (f" frame {frame}" if frame >= 0 else ""))
        if on_frame is not None:
            on_frame(seq, frame)

    start = time.perf_counter()
    try:
        if config.ray:
            from synthgen.render.ray_cluster import render_ray

            render_ray(job, tasks, report, config.ray)
        elif config.workers > 1 and len(tasks) > 1:
            from synthgen.render.processes import render_parallel

            render_parallel(job, tasks, report, config.workers)
        else:
            from synthgen.render.local import render_local

            render_local(job, tasks, report, first_scene)
    except OutputError as exc:
        complete = len(job.refreshed().done)
        total = job.sequences * config.frames
        raise OutputError(f"{exc}; {complete} of {total} frames are complete in {job.out}; "
                          f"fix this, then run the same command with --resume to continue") from exc
    finally:
        bar.close()
    rendered = totals["rendered"]
    return RenderSummary(job.out, rendered, skipped, time.perf_counter() - start,
                         totals["visible"] / rendered if rendered else 0.0)


def _remove_stale_temporaries(out: Path) -> None:
    """Delete half-written temporary files a killed run left behind (never a final file)."""
    for tmp in out.glob("sequences/*/*/.*.tmp*"):
        tmp.unlink(missing_ok=True)
    for tmp in out.glob("sequences/*/.*.tmp*"):
        tmp.unlink(missing_ok=True)


def _progress(total: int, enabled: bool):
    from tqdm import tqdm

    return tqdm(total=total, unit="frame", disable=not enabled, file=sys.stderr, dynamic_ncols=True,
                desc="rendering", smoothing=0.1)
