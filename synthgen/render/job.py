"""A render job and the work unit every executor runs: one sequence.

:class:`RenderJob` is everything a worker needs to render sequences of one
dataset, and it pickles, so the local, process and Ray executors all receive
the same object and call the same :func:`render_sequence`.  Executors import
this module, never the pipeline that chooses between them.
"""

from __future__ import annotations

import os
import sys
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable

from synthgen.dataset import format as fmt
from synthgen.errors import UsageError
from synthgen.render.annotate import frame_metadata, people_annotations
from synthgen.render.config import RenderConfig
from synthgen.scene.crowd import PlacementError
from synthgen.scene.model import Scene, person_geometry
from synthgen.scene.sampling import sample_scene, sequence_seed

#: ``report(sequence, frame, visible_people)``, called after each completed frame
#: (frame is -1 where an executor only learns of whole sequences).
Report = Callable[[int, int, int], None]


@dataclass(frozen=True)
class RenderJob:
    """The resolved work of one ``render_dataset`` call (picklable).

    Attributes
    ----------
    out : Path
        Dataset folder.
    config : RenderConfig
        The validated configuration.
    preset : dict
        The loaded preset (see :mod:`synthgen.scene.presets`).
    crowd : int
        People per sequence.
    hours : tuple of float
        Local hour range sampled per sequence.
    done : frozenset of str
        Manifest keys (``SSSS/FFFFFF``) already complete.
    """

    out: Path
    config: RenderConfig
    preset: dict
    crowd: int
    hours: tuple[float, float]
    done: frozenset[str]

    def scene(self, seq: int) -> Scene:
        """Sample sequence ``seq``'s scene; a crowd that cannot fit is a :class:`UsageError`."""
        width, height = self.config.resolution
        try:
            return sample_scene(self.preset, seed=sequence_seed(self.config.seed, seq), crowd=self.crowd,
                                hours=self.hours, width=width, height=height, frames=self.config.frames,
                                fps=self.config.fps, site=self.config.site)
        except PlacementError as exc:
            raise UsageError(f"--crowd {self.crowd}: {exc} in preset {self.preset['name']}") from None

    def refreshed(self) -> "RenderJob":
        """This job with ``done`` re-read from the manifest (what other workers finished since)."""
        return replace(self, done=frozenset(fmt.frame_key(s, f) for s, f in fmt.iter_frame_keys(self.out)))

    def todo(self, seq: int) -> list[int]:
        """Frames of sequence ``seq`` that the manifest lacks."""
        return [f for f in range(self.config.frames) if fmt.frame_key(seq, f) not in self.done]


def render_sequence(job: RenderJob, seq: int, backend, scene: Scene | None = None,
                    report: Report | None = None) -> tuple[int, int]:
    """Render the missing frames of one sequence with ``backend``.

    The scene is built in the backend once; later frames only move the people.
    Returns (frames rendered, visible people summed over them).
    """
    frames = job.todo(seq)
    if not frames:
        return 0, 0
    saved = fmt.sequence_dir(job.out, seq) / fmt.SCENE_FILE
    if len(frames) < job.config.frames and saved.exists():
        # finishing a sequence: continue the saved scene, so new frames match the finished ones
        # even if the sampling code changed in between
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


def write_frame(out: Path, scene: Scene, seq: int, frame: int, result, roi_max_depth: float,
                geometry: list | None = None) -> int:
    """Annotate one rendered frame and write it (see :func:`synthgen.dataset.format.write_frame_files`).

    ``geometry`` (the frame's posed people) adds joints, visible fractions and
    truncation to the annotations.  Returns the number of visible people.
    """
    people = people_annotations(scene, frame, result.instance, result.depth, geometry)
    meta = frame_metadata(scene, seq, frame, people)
    fmt.write_frame_files(out, seq, frame, rgb=result.rgb, depth=result.depth, instance=result.instance,
                          semantic=result.semantic, meta=meta, roi_max_depth=roi_max_depth)
    return sum(1 for p in people if p["bbox"] is not None)


def make_backend(config: RenderConfig, threads: int = 0):
    """A new backend of ``config.backend`` at the configured size and samples."""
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
        sys.path[:] = [p for p in sys.path if "blender" not in p.lower() and f"{os.sep}bpy{os.sep}" not in p]
        _worker_backend = make_backend(config, threads)
    return _worker_backend
