"""``render_dataset``: from a :class:`RenderConfig` to a dataset folder.

Order of work, so that bad input never writes anything and a crash never
corrupts what was written:

1. validate the config and the preset, and check the output folder;
2. write ``dataset.json``;
3. per sequence: sample the scene, save ``scene.json``, build it in the
   backend once, then per frame render, write every pass atomically and only
   then append the frame to ``manifest.jsonl``.
"""

from __future__ import annotations

import shutil
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from synthgen.dataset import format as fmt
from synthgen.render.annotate import frame_metadata, people_annotations
from synthgen.render.config import ConfigError, RenderConfig
from synthgen.scene.presets import load_preset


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

    Raises :class:`ConfigError` (writing nothing) when the folder holds a
    different dataset, or unrelated files, and neither ``--overwrite`` nor
    ``--resume`` allows it.
    """
    out = Path(config.out)
    existing = out / fmt.DATASET_FILE
    if not out.exists() or not any(out.iterdir()):
        return set()
    if config.overwrite:
        return set()
    if not existing.exists():
        raise ConfigError(f"--out {out}: folder is not empty and holds no synthgen dataset "
                          f"(use --overwrite to write into it anyway)")
    try:
        old = fmt.read_header(out)
    except fmt.FormatError as exc:
        raise ConfigError(f"--out {out}: {exc} (use --overwrite to replace it)") from None
    if old.get("config") != header["config"] or old.get("format_version") != header["format_version"]:
        if config.resume:
            raise ConfigError(f"--out {out}: holds a dataset rendered with different settings; "
                              f"--resume needs the same settings (use --overwrite to replace it)")
        raise ConfigError(f"--out {out}: already holds a different dataset (use --overwrite or another --out)")
    return {fmt.frame_key(s, f) for s, f in fmt.iter_frame_keys(out)}


def _clear_dataset(out: Path) -> None:
    """Remove synthgen's own files from ``out`` (for ``--overwrite``)."""
    shutil.rmtree(out / "sequences", ignore_errors=True)
    for name in (fmt.MANIFEST_FILE, fmt.DATASET_FILE):
        (out / name).unlink(missing_ok=True)


@dataclass
class _Job:
    """Everything a worker needs to render sequences of one dataset (picklable)."""

    out: Path
    config: RenderConfig
    preset: dict
    crowd: int
    hours: tuple[float, float]
    done: frozenset[str]

    def scene(self, seq: int):
        from synthgen.scene.crowd import PlacementError
        from synthgen.scene.model import sample_scene, sequence_seed

        width, height = self.config.resolution
        try:
            return sample_scene(self.preset, seed=sequence_seed(self.config.seed, seq), crowd=self.crowd,
                                hours=self.hours, width=width, height=height, frames=self.config.frames,
                                fps=self.config.fps, site=self.config.site)
        except PlacementError as exc:
            raise ConfigError(f"--crowd {self.crowd}: {exc} in preset {self.preset['name']}") from None

    def refreshed(self) -> "_Job":
        """This job with ``done`` re-read from the manifest (what other workers finished since)."""
        from dataclasses import replace

        return replace(self, done=frozenset(fmt.frame_key(s, f) for s, f in fmt.iter_frame_keys(self.out)))

    def todo(self, seq: int) -> list[int]:
        return [f for f in range(self.config.frames) if fmt.frame_key(seq, f) not in self.done]


def render_sequence(job: _Job, seq: int, backend, scene=None,
                    report: Callable[[int, int, int], None] | None = None) -> tuple[int, int]:
    """Render the missing frames of one sequence (a work unit) with ``backend``.

    The scene is built in the backend once; later frames only move the people.
    ``report(seq, frame, visible_people)`` is called after each completed frame.
    Returns (frames rendered, visible people summed over them).
    """
    from synthgen.scene.model import person_geometry

    frames = job.todo(seq)
    if not frames:
        return 0, 0
    saved = fmt.sequence_dir(job.out, seq) / fmt.SCENE_FILE
    if len(frames) < job.config.frames and saved.exists():
        # finishing a sequence: continue the saved scene, so new frames match the finished ones
        # even if the sampling code changed in between
        from synthgen.scene.model import Scene

        scene = Scene.from_dict(fmt.read_json(saved))
    else:
        scene = scene if scene is not None else job.scene(seq)
        fmt.write_json(saved, scene.to_dict())
    geometry = [person_geometry(p, s) for p, s in zip(scene.people, scene.frames[frames[0]])]
    backend.build(scene, scene.geometry(), geometry)
    rendered = visible_sum = 0
    for f in frames:
        if f != frames[0]:
            geometry = [person_geometry(p, s) for p, s in zip(scene.people, scene.frames[f])]
        result = backend.render(geometry)
        visible = write_frame(job.out, scene, seq, f, result, job.config.roi_max_depth, geometry)
        rendered += 1
        visible_sum += visible
        if report is not None:
            report(seq, f, visible)
    return rendered, visible_sum


def render_dataset(config: RenderConfig, progress: bool = True,
                   on_frame: Callable[[int, int], None] | None = None) -> RenderSummary:
    """Render the dataset described by ``config`` (see the module docstring).

    Parameters
    ----------
    progress : bool
        Show a tqdm progress bar with an ETA on stderr.
    on_frame : callable, optional
        Called as ``on_frame(sequence, frame)`` after each frame is complete.
    """
    from synthgen.backends import BackendError, get_backend

    config.validate()
    preset = load_preset(config.scene)
    crowd = int(config.crowd if config.crowd is not None else preset.get("crowd", {}).get("default", 200))
    resolved = config.to_dict()
    resolved["crowd"] = crowd
    resolved["scene"] = preset["name"]
    header = fmt.dataset_header(resolved, config.roi_max_depth)
    done = prepare_output(config, header)
    try:
        get_backend(config.backend)
    except BackendError as exc:
        raise ConfigError(str(exc)) from None
    job = _Job(Path(config.out), config, preset, crowd, config.hour_range(), frozenset(done))
    tasks = [seq for seq in range(config.sequences) if job.todo(seq)]
    # sample the first scene before writing anything: a crowd that cannot fit fails here
    first_scene = job.scene(tasks[0]) if tasks else None

    out = job.out
    if config.overwrite and out.exists():
        _clear_dataset(out)
    out.mkdir(parents=True, exist_ok=True)
    _remove_stale_temporaries(out)
    if not (out / fmt.DATASET_FILE).exists():
        fmt.write_json(out / fmt.DATASET_FILE, header)

    bar = _progress(config.sequences * config.frames, progress)
    bar.update(len(done))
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

            render_ray(job, tasks, config.ray, report)
        elif config.workers > 1 and len(tasks) > 1:
            from synthgen.render.processes import render_parallel

            render_parallel(job, tasks, config.workers, report)
        else:
            backend = _make_backend(config)
            try:
                for k, seq in enumerate(tasks):
                    render_sequence(job, seq, backend, first_scene if k == 0 else None, report)
            finally:
                backend.close()
    finally:
        bar.close()
    rendered = totals["rendered"]
    return RenderSummary(out, rendered, len(done), time.perf_counter() - start,
                         totals["visible"] / rendered if rendered else 0.0)


def _make_backend(config: RenderConfig, threads: int = 0):
    from synthgen.backends import RenderSettings, get_backend

    width, height = config.resolution
    return get_backend(config.backend)(RenderSettings(width, height, config.samples, threads))


_worker_backend = None


def worker_backend(config: RenderConfig, threads: int = 0):
    """The backend of a worker process (``--workers``, Ray): built on first use, then reused.

    Spawned and Ray worker processes may inherit the parent's ``sys.path``, which holds
    Blender's script folders once bpy was imported there; their internal ``bpy`` package
    would shadow the real module, so they are dropped before the import.
    """
    global _worker_backend
    if _worker_backend is None:
        import os

        sys.path[:] = [p for p in sys.path if "blender" not in p.lower() and f"{os.sep}bpy{os.sep}" not in p]
        _worker_backend = _make_backend(config, threads)
    return _worker_backend


def _remove_stale_temporaries(out: Path) -> None:
    """Delete half-written temporary files a killed run left behind (never a final file)."""
    for tmp in out.glob("sequences/*/*/.*.tmp*"):
        tmp.unlink(missing_ok=True)
    for tmp in out.glob("sequences/*/.*.tmp*"):
        tmp.unlink(missing_ok=True)


def write_frame(out: Path, scene, seq: int, frame: int, result, roi_max_depth: float,
                geometry: list | None = None) -> int:
    """Write all passes of one frame atomically, then append it to the manifest.

    ``geometry`` (the frame's posed people) adds joints, visible fractions and
    truncation to the annotations.  Returns the number of visible people.
    """
    people = people_annotations(scene, frame, result.instance, result.depth, geometry)
    meta = frame_metadata(scene, seq, frame, people)
    fmt.write_png(fmt.pass_path(out, seq, frame, "rgb"), result.rgb)
    fmt.write_depth_exr(fmt.pass_path(out, seq, frame, "depth"), result.depth)
    fmt.write_png(fmt.pass_path(out, seq, frame, "instance"), result.instance.astype(np.uint16))
    fmt.write_png(fmt.pass_path(out, seq, frame, "semantic"), result.semantic.astype(np.uint8))
    fmt.write_png(fmt.pass_path(out, seq, frame, "sky"), fmt.sky_mask(result.depth))
    fmt.write_png(fmt.pass_path(out, seq, frame, "roi"), fmt.roi_mask(result.depth, roi_max_depth))
    fmt.write_json(fmt.pass_path(out, seq, frame, "meta"), meta)
    visible = sum(1 for p in people if p["bbox"] is not None)
    fmt.append_manifest(out, {"sequence": seq, "frame": frame, "time_of_day": round(scene.hour, 4),
                              "period": scene.period, "people": len(people), "visible_people": visible})
    return visible


def _progress(total: int, enabled: bool):
    from tqdm import tqdm

    return tqdm(total=total, unit="frame", disable=not enabled, file=sys.stderr, dynamic_ncols=True,
                desc="rendering", smoothing=0.1)
