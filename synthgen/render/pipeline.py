"""``render_dataset``: from a :class:`RenderConfig` to a dataset folder.

Order of work, so that bad input never writes anything and a crash never
corrupts what was written:

1. validate the config and the preset, check the output folder, and sample
   the first scene (a crowd that cannot fit fails here);
2. take the dataset's writer lock (a second writer gets :class:`BusyError`),
   and re-check the folder under it;
3. write ``dataset.json``;
4. hand the sequences to an executor (:mod:`.local`, :mod:`.processes` or
   :mod:`.ray_cluster`): per sequence, save ``scene.json``, build the scene in
   the backend once, then per frame render, write every pass atomically and
   only then append the frame to ``manifest.jsonl``.

A write that fails (full disk, folder made unwritable) stops the run with an
:class:`OutputError` saying how many frames are complete and that ``--resume``
continues; what was complete stays valid.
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

from synthgen.dataset import format as fmt
from synthgen.dataset.lock import DatasetLock
from synthgen.errors import OutputError, UsageError
from synthgen.render.config import RenderConfig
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
    # a killed run may leave its (released) lock file and nothing else
    if not out.exists() or not any(p.name != fmt.LOCK_FILE for p in out.iterdir()):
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
    else:
        # a mix: the presets and weights drawn from; without --crowd each preset's default
        crowd = None if config.crowd is None else int(config.crowd)
        resolved["crowd"] = crowd if crowd is not None else {n: preset_crowd(p) for n, p in presets.items()}
        resolved["scene"] = "mix"
        resolved["scene_weights"] = dict(weights)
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

    out = job.out
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"--out {out}: cannot create the folder ({exc.strerror})") from exc
    with DatasetLock(out):
        done = prepare_output(config, header)   # again, now that no other writer can change it
        if config.overwrite:
            _clear_dataset(out)
        _remove_stale_temporaries(out)
        if not (out / fmt.DATASET_FILE).exists():
            fmt.write_json(out / fmt.DATASET_FILE, header)
        job = RenderJob(out, config, preset, crowd, job.hours, frozenset(done), job.presets, job.weights)
        tasks = [build for build in range(job.builds) if job.build_todo(build)]
        first_scene = first[1] if tasks and tasks[0] == first[0] else None
        if device is not None and tasks and progress:   # --quiet: errors only
            print(f"synthgen render: device: {device.describe()}"
                  + (f", {os.cpu_count()} CPU threads" if not device.is_gpu else ""), file=sys.stderr, flush=True)
        return _execute(job, tasks, first_scene, len(done), progress, on_frame)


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
